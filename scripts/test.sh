#!/usr/bin/env bash
# Sets up everything (scripts/setup.sh: Debian packages, configure, build) and runs the whole
# test suite headless: every test under one Xvfb, Qt on the offscreen platform unless a test
# asks for xcb. Extra arguments go to ctest (for example -R verifier).
#
#   scripts/test.sh                     the whole suite, built by GCC into build/
#   scripts/test.sh --sanitize address  the whole suite under AddressSanitizer and UBSan
#                                       (clang, build-asan/): any report fails its test
#   scripts/test.sh --sanitize thread   the threaded tests (ctest label "threaded") under
#                                       ThreadSanitizer (clang, build-tsan/; only they are built)
# The sanitizer jobs leave out the tests labelled "long" (trials repeated for their figures;
# tests/CMakeLists.txt says which and why): the plain suite runs them.
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
sanitize=""
if [ "${1:-}" = --sanitize ]; then
  sanitize=${2:-}
  shift 2 || { echo "test.sh: --sanitize takes address or thread" >&2; exit 2; }
fi

suppressions="$top/tests/sanitizers"
case "$sanitize" in
  "")
    build_dir=${EVLM_BUILD_DIR:-"$top/build"}
    "$top/scripts/setup.sh" ;;
  address)
    build_dir=${EVLM_BUILD_DIR:-"$top/build-asan"}
    EVLM_BUILD_DIR=$build_dir "$top/scripts/setup.sh" --sanitize address
    # Leaks are findings too; the suppressions name only libraries outside this project.
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:check_initialization_order=1"
    # Mesa unloads its driver at exit while the driver's own data still points at what it
    # allocated: LeakSanitizer then sees those blocks as leaked from an unknown module, which
    # no suppression can name. Loaded up front, the driver stays mapped and they stay reachable.
    mesa_driver=/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so
    [ -e "$mesa_driver" ] && export LD_PRELOAD="$mesa_driver"
    export LSAN_OPTIONS="suppressions=$suppressions/lsan.supp:print_suppressions=0"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$suppressions/ubsan.supp"
    set -- -LE long "$@" ;;
  thread)
    build_dir=${EVLM_BUILD_DIR:-"$top/build-tsan"}
    EVLM_BUILD_DIR=$build_dir "$top/scripts/setup.sh" --sanitize thread --target evlm_threaded_tests
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$suppressions/tsan.supp"
    set -- -L threaded -LE long "$@" ;;
  *) echo "test.sh: --sanitize takes address or thread, not '$sanitize'" >&2; exit 2 ;;
esac
export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
# An instrumented build runs several times slower: QtTest's own limit of 300 s per test
# function (the simulated arm's thousand-primitive failure-rate rows) is raised with ctest's.
if [ -n "$sanitize" ]; then
  export QTEST_FUNCTION_TIMEOUT=1500000
fi

# A private runtime directory keeps QStandardPaths quiet and tests out of the user's session.
XDG_RUNTIME_DIR=$(mktemp -d)
export XDG_RUNTIME_DIR
chmod 700 "$XDG_RUNTIME_DIR"
trap 'rm -rf "$XDG_RUNTIME_DIR"' EXIT

cd "$build_dir"
# One test more than there are cores: several tests mostly wait on an arm moving in real time.
xvfb-run -a -s "-screen 0 1280x1024x24 -nolisten tcp" \
  ctest --output-on-failure -j"${EVLM_JOBS:-$(($(nproc) + 1))}" "$@"
