#!/usr/bin/env bash
# Builds the fuzz targets with clang's libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer
# into build-asan/ (the build scripts/test.sh --sanitize address uses), and runs each for a
# bounded time from its seed corpus in tests/fuzz/corpus. New inputs the fuzzer finds go to a
# scratch folder, not into the tree; a crash leaves its input in build-asan/findings/ and fails
# the script.
#
#   scripts/fuzz.sh            every target, 60 s each
#   scripts/fuzz.sh 20 fuzz_goal fuzz_scene   20 s each, only these
#   EVLM_FUZZ_RUNS=100000 scripts/fuzz.sh     a fixed number of inputs from a fixed seed, the
#                                             same every time (what CI runs: it cannot turn red
#                                             by luck)
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${EVLM_FUZZ_BUILD_DIR:-"$top/build-asan"}
seconds=${1:-60}
shift || true
targets=("$@")
# Every target by default: one per tests/fuzz/fuzz_*.cpp, so a new parser's target cannot be
# left out of CI by a list nobody updated (fuzz_failure_profile was).
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$top"/tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi

# The AddressSanitizer build of scripts/test.sh --sanitize address is the fuzz build too: one
# configuration, so CI compiles the parsers once for both jobs.
EVLM_BUILD_DIR=$build_dir "$top/scripts/setup.sh" --sanitize address \
  $(printf -- '--target %s ' "${targets[@]}")

if [ -n "${EVLM_FUZZ_RUNS:-}" ]; then
  budget=(-runs="$EVLM_FUZZ_RUNS" -seed=1)
else
  budget=(-max_total_time="$seconds")
fi
mkdir -p "$build_dir/findings"
status=0
for t in "${targets[@]}"; do
  scratch=$(mktemp -d)
  run_budget=("${budget[@]}")
  # An import that succeeds places furniture with the arm's inverse kinematics, and the twin plays
  # every graph it accepts through it: a thousand times the work of a parse, so these two
  # targets run a fiftieth of the inputs.
  if { [ "$t" = fuzz_bddl ] || [ "$t" = fuzz_twin ]; } && [ -n "${EVLM_FUZZ_RUNS:-}" ]; then
    run_budget=(-runs=$((EVLM_FUZZ_RUNS / 50)) -seed=1 -max_total_time=120)
  fi
  echo "fuzz.sh: $t (${run_budget[*]})"
  if ! (cd "$build_dir/findings" &&
        "$build_dir/tests/fuzz/$t" "${run_budget[@]}" -timeout=10 -rss_limit_mb=2048 \
          -print_final_stats=1 "$scratch" "$top/tests/fuzz/corpus/$t" 2>"$build_dir/findings/$t.log"); then
    echo "fuzz.sh: $t found a crash; see $build_dir/findings/$t.log and the crash-* input there" >&2
    tail -40 "$build_dir/findings/$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::new_units_added" "$build_dir/findings/$t.log" |
      sed "s/^/  $t: /"
  fi
  rm -rf "$scratch"
done
exit $status
