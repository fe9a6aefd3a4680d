#!/usr/bin/env bash
# Reproduces the offline counterparts of the paper's tables on the simulated world and prints one
# summary line per run (success with its 95 % interval, mean steps, planner and validator calls):
#   Table I  (full system): the five paper tasks, 10 seeded trials, 50 % and 0 % failure injection
#   Table II (ablations):   task 5, 10 seeded trials, 50 % failure injection (explorevlm-cli
#                           bench tables writes both tables as Markdown, CSV, JSON and charts)
#   replanning policy:      task 5, every step (Algorithm 1) against on-change
# Then the engine's own cost per loop iteration, the simulator's render and primitive times, and
# the VLM modules' calls and prompt bytes per step on the hand-written replays.
# Needs a built tree (scripts/setup.sh). Trials: BENCH_TRIALS (default 10).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cli=${EVLM_BUILD_DIR:-"$top/build"}/app/explorevlm-cli
trials=${BENCH_TRIALS:-10}
tasks="task1_carton_towel task2_bread_plate task3_pepsi_fridge task4_refrigerate task5_fruit_drawer"

echo "== Table I: full system, 50 % failure injection"
for t in $tasks; do "$cli" run --scene "$t" --trials "$trials" --failure-rate 0.5 --quiet; done
echo "== Table I: full system, no failure injection"
for t in $tasks; do "$cli" run --scene "$t" --trials "$trials" --failure-rate 0 --quiet; done
echo "== Table II: ablations on task 5, 50 % failure injection"
for a in none no-graph no-dual-stage no-validator no-validator-replan; do
  "$cli" run --scene task5_fruit_drawer --trials "$trials" --ablation "$a" --quiet
done
echo "== Replanning policy on task 5, 50 % failure injection"
for r in every-step on-change; do
  "$cli" run --scene task5_fruit_drawer --trials "$trials" --replan "$r" --quiet
done
echo "== Engine work per loop iteration"
"$cli" bench-engine
echo "== Simulator"
"$cli" bench-sim
echo "== VLM modules on the hand-written replays of the five paper tasks"
"$cli" bench-vlm --replay "$top/tests/data/replay"
