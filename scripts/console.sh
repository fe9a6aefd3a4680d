#!/usr/bin/env bash
# Sets up everything (scripts/setup.sh) and starts the console. Arguments go to the console
# (try --help).
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${EVLM_BUILD_DIR:-"$top/build"}
"$top/scripts/setup.sh"

if [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ] && [ -z "${QT_QPA_PLATFORM:-}" ]; then
  cat >&2 <<'MSG'
console.sh: no display found (neither DISPLAY nor WAYLAND_DISPLAY is set).
Run it from a desktop session, over ssh -X, or on a virtual display:
  xvfb-run -a -s "-screen 0 1600x1000x24" scripts/console.sh
MSG
  exit 1
fi
# Qt wants a private runtime directory; a desktop session has one, a bare shell may not.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  XDG_RUNTIME_DIR=$(mktemp -d)
  chmod 700 "$XDG_RUNTIME_DIR"
  export XDG_RUNTIME_DIR
fi
exec "$build_dir/app/explorevlm" "$@"
