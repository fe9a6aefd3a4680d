#!/usr/bin/env bash
# Builds the Debian package of ExploreVLM Console: scripts/setup.sh (Debian packages, configure,
# build into build/), then CPack lays out what `cmake --install` installs and writes
# explorevlm-console_<version>_<arch>.deb, its dependencies found by dpkg-shlibdeps.
#
#   scripts/package.sh          the package into dist/
#   scripts/package.sh DIR      the package into DIR
#
# Install it with: sudo apt install ./dist/explorevlm-console_*.deb
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
case "${1:-}" in
  -h|--help) sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
  -*) echo "package.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
esac
out=$(mkdir -p "${1:-$top/dist}" && cd "${1:-$top/dist}" && pwd)
build_dir=${EVLM_BUILD_DIR:-"$top/build"}

"$top/scripts/setup.sh"
cd "$build_dir"
cpack -G DEB -B "$out/.cpack" >"$out/.cpack.log" 2>&1 || {
  cat "$out/.cpack.log" >&2
  echo "package.sh: cpack failed (its log is above)" >&2
  exit 1
}
mv "$out"/.cpack/*.deb "$out"/
rm -rf "$out/.cpack" "$out/.cpack.log"
for deb in "$out"/*.deb; do
  echo "package.sh: $deb"
  dpkg-deb --field "$deb" Package Version Architecture Depends | sed 's/^/  /'
done
