#!/usr/bin/env bash
# Runs every shipped scene in the closed loop and prints, per scene, its successes, false
# successes and the failed trials (seed, outcome), then the totals. The figures issue notes
# quote for "the shipped scenes".
#
#   scripts/sweep-scenes.sh [TRIALS] [run flags...]
#   scripts/sweep-scenes.sh 3
#   scripts/sweep-scenes.sh 3 --perception-noise d435 --failure-profile lab
#
# EVLM_CLI names the explorevlm-cli binary (default build/app/explorevlm-cli). A scene whose run
# writes no result (a refused flag) prints ERROR, never an earlier scene's figures.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cli=${EVLM_CLI:-"$top/build/app/explorevlm-cli"}
trials=${1:-3}
shift $(( $# >= 1 ? 1 : 0 ))
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for f in "$top"/resources/scenes/*.json; do
  scene=$(basename "$f" .json)
  rm -f "$work/run.json"
  "$cli" run --scene "$scene" --trials "$trials" --quiet --json "$work/run.json" "$@" \
    > "$work/out.txt" 2>&1 || true
  python3 - "$scene" "$work/run.json" "$work/out.txt" <<'PY'
import json, sys
scene, path, out = sys.argv[1:4]
try:
    d = json.load(open(path))
except Exception:
    print(scene, "ERROR", open(out).read().strip().splitlines()[-1:])
    sys.exit()
bad = [(t["seed"], t["outcome"]) for t in d["results"] if not t["success"]]
fs = d["false_successes"]
print(scene, d["successes"], "/", d["trials"], "false successes",
      len(fs) if isinstance(fs, list) else fs, bad if bad else "")
PY
done | tee "$work/all.txt"
awk '{ if ($2 == "ERROR") e++; else { s += $2; t += $4; fs += $7; if ($2 < $4) n++ } }
     END { printf "total %d/%d, false successes %d, scenes with a failure %d, errors %d\n",
           s, t, fs, n, e }' "$work/all.txt"
