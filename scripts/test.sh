#!/usr/bin/env bash
# Sets up everything (scripts/setup.sh: Debian packages, configure, build) and runs the whole
# test suite headless: every test under one Xvfb, Qt on the offscreen platform unless a test
# asks for xcb. Extra arguments go to ctest (for example -R verifier).
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${EVLM_BUILD_DIR:-"$top/build"}
"$top/scripts/setup.sh"

# A private runtime directory keeps QStandardPaths quiet and tests out of the user's session.
XDG_RUNTIME_DIR=$(mktemp -d)
export XDG_RUNTIME_DIR
chmod 700 "$XDG_RUNTIME_DIR"
trap 'rm -rf "$XDG_RUNTIME_DIR"' EXIT

cd "$build_dir"
xvfb-run -a -s "-screen 0 1280x1024x24 -nolisten tcp" \
  ctest --output-on-failure -j"${EVLM_JOBS:-2}" "$@"
