#!/usr/bin/env bash
# Soak benchmark: many seeded trials of one scene in one runner process, its resident memory
# sampled every second. Prints the samples' first, middle and last values and the growth from
# the first trial's end to the last (a benchmark prints figures; nothing passes or fails).
#
#   scripts/bench-soak.sh [trials=1000] [scene=task5_fruit_drawer]
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cli=${EVLM_CLI:-"$top/build/app/explorevlm-cli"}
trials=${1:-1000}
scene=${2:-task5_fruit_drawer}
samples=$(mktemp)
trap 'rm -f "$samples"' EXIT

"$cli" run --scene "$scene" --trials "$trials" --seed 1 --quiet > /dev/null &
pid=$!
SECONDS=0
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [ -n "$rss" ] && echo "$SECONDS $rss" >> "$samples"
  sleep 1
done
wait "$pid"
n=$(wc -l < "$samples")
if [ "$n" -lt 3 ]; then
  echo "bench-soak: the run ended within $n samples; use more trials" >&2
  exit 1
fi
# Growth from a tenth of the way in (the first trials load the renderer and the arm model) to
# the end, per trial of the last nine tenths.
awk -v trials="$trials" -v scene="$scene" '
  { t[NR] = $1; r[NR] = $2 }
  END {
    a = int(NR / 10); if (a < 2) a = 2; m = int((a + NR) / 2);
    first = r[a]; last = r[NR];
    printf "%s: %d trials in %.0f s, %d samples of resident memory\n", scene, trials, t[NR], NR;
    printf "  RSS at %.0f s %.1f MB, at %.0f s %.1f MB, at %.0f s %.1f MB (peak of the start %.1f MB)\n",
           t[a], first / 1024, t[m], r[m] / 1024, t[NR], last / 1024, r[a] / 1024;
    printf "  growth %.2f %% over the last %d %% of the run (%.1f KiB per trial)\n",
           100 * (last - first) / first, 100 - int(100 * a / NR),
           (last - first) / (trials * (NR - a) / NR);
  }' "$samples"
