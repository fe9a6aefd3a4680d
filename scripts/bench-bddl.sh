#!/usr/bin/env bash
# Imports every BDDL problem of a folder and runs each scene it becomes in the closed loop:
# prints what imported, what was refused and why, each scene's success, and the totals.
#
#   scripts/bench-bddl.sh DIR [TRIALS] [--explore] [run flags...]
#   scripts/bench-bddl.sh tests/data/bddl/suite 10
#   scripts/bench-bddl.sh tests/data/bddl/suite 10 --explore --perception-noise d435
#
# EVLM_CLI names the explorevlm-cli binary (default build/app/explorevlm-cli).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cli=${EVLM_CLI:-"$top/build/app/explorevlm-cli"}
dir=${1:?give the folder of .bddl files}
trials=${2:-10}
shift $(( $# >= 2 ? 2 : 1 ))
import_flags=()
if [ "${1:-}" = --explore ]; then
  import_flags=(--explore)
  shift
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
files=("$dir"/*.bddl)
"$cli" import-bddl "${files[@]}" "${import_flags[@]}" --out "$out" --quiet >"$out/import.txt" 2>"$out/refused.txt" || true
grep -h "^explorevlm-cli import-bddl: refused" "$out/refused.txt" | sed 's/^explorevlm-cli import-bddl: /  /' || true
imported=$(ls "$out"/*.json 2>/dev/null | wc -l)
echo "imported $imported of ${#files[@]} files"
wins=0
runs=0
false_total=0
for scene in "$out"/*.json; do
  [ -e "$scene" ] || continue
  result=$("$cli" run --scene "$scene" --trials "$trials" --quiet "$@" 2>/dev/null || true)
  line=$(grep -E "^[^ ].*: success [0-9]+/[0-9]+" <<<"$result" | tail -1 || true)
  wrong=$(grep -E "false successes:" <<<"$result" | sed -E 's/.*false successes: ([^;]*);.*/\1/' | grep -o "[0-9]\+" | wc -l || true)
  ok=$(sed -E 's/.*success ([0-9]+)\/([0-9]+).*/\1/' <<<"$line")
  n=$(sed -E 's/.*success ([0-9]+)\/([0-9]+).*/\2/' <<<"$line")
  printf '  %-70s %s/%s%s\n' "$(basename "$scene" .json)" "$ok" "$n" \
    "$([ "$wrong" -gt 0 ] && echo "  ($wrong false successes)")"
  wins=$((wins + ok))
  false_total=$((false_total + wrong))
  runs=$((runs + n))
done
echo "success $wins of $runs trials on the $imported imported scenes ($trials each; run flags: ${*:-none}); false successes: $false_total"
