#!/usr/bin/env bash
# The Debian package as a user gets it: CPack builds it from this build tree, dpkg -x unpacks it
# into a temporary root (no container, no root rights), and the programs run from there on the
# data they find relative to themselves.
#
#   package_test.sh BUILD_DIR
set -euo pipefail

build=${1:?package_test.sh: give the build folder}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "package_test: $*" >&2; exit 1; }

cd "$build"
cpack -G DEB -B "$work/cpack" >"$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; fail "cpack failed"; }
deb=$(ls "$work"/cpack/explorevlm-console_*.deb) || fail "cpack wrote no explorevlm-console_*.deb"

# Its dependencies: the libraries the programs link, and what they load at run time.
depends=$(dpkg-deb --field "$deb" Depends)
for needed in libqt6widgets6 libqt6gui6 libopenscenegraph161 libcurl4 libegl1 \
              liburdfdom-model qt6-qpa-plugins libgl1-mesa-dri fonts-wqy-microhei; do
  grep -q "$needed" <<<"$depends" || fail "Depends lacks $needed: $depends"
done

root=$work/root
dpkg -x "$deb" "$root"
for f in usr/bin/explorevlm usr/bin/explorevlm-cli usr/share/applications/explorevlm.desktop \
         usr/share/icons/hicolor/scalable/apps/explorevlm.svg \
         usr/share/man/man1/explorevlm-cli.1.gz usr/share/man/man1/explorevlm.1.gz \
         usr/share/explorevlm/resources/knowledge/categories.json \
         usr/share/explorevlm/resources/robots/ur5_robotiq.urdf \
         usr/share/explorevlm/resources/scenes/task5_fruit_drawer.json \
         usr/share/explorevlm/prompts/planner.txt \
         usr/share/explorevlm/translations/explorevlm_zh_CN.qm; do
  [ -e "$root/$f" ] || fail "the package lacks $f"
done
# The desktop entry names the installed program and icon.
grep -qx "Exec=explorevlm" "$root/usr/share/applications/explorevlm.desktop" || fail "desktop Exec"
grep -qx "Icon=explorevlm" "$root/usr/share/applications/explorevlm.desktop" || fail "desktop Icon"

# The man page holds every command and every flag of its --help.
cli=$root/usr/bin/explorevlm-cli
man=$(zcat "$root/usr/share/man/man1/explorevlm-cli.1.gz" | sed 's/\\-/-/g')
commands=$("$cli" --help | sed -n '/^Commands:/,/^$/p' | awk 'NR > 1 && NF { print $1 }')
[ -n "$commands" ] || fail "explorevlm-cli --help lists no commands"
for c in $commands; do
  grep -q "^\.SS $c\$" <<<"$man" || fail "the man page has no section for '$c'"
  for flag in $("$cli" "$c" --help | grep -o -- '--[a-z][a-z0-9-]*' | sort -u); do
    grep -q -- "$flag" <<<"$man" || fail "the man page lacks $c's $flag"
  done
done

# The installed programs read the installed data, not this build's source tree.
unset EVLM_RESOURCE_DIR EVLM_PROMPT_BUILTIN_DIR
"$cli" scenes --json >"$work/scenes.json" || fail "explorevlm-cli scenes exited with $?"
grep -q "\"file\": \"$root/usr/share/explorevlm/resources/scenes/task5_fruit_drawer.json\"" \
  "$work/scenes.json" || fail "scenes did not read the package's data: $(head -c 600 "$work/scenes.json")"

# A one-trial run from the package, judged by the simulator's true state.
"$cli" run --scene task5_fruit_drawer --trials 1 --json "$work/run.json" >"$work/run.txt" 2>&1 ||
  { cat "$work/run.txt"; fail "run exited with $?"; }
grep -q "success 1/1" "$work/run.txt" || { cat "$work/run.txt"; fail "the one trial did not succeed"; }

# The console opens (under the test's X server, or offscreen without one) and closes cleanly.
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$work}
export XDG_CONFIG_HOME=$work/config
platform=offscreen
[ -n "${DISPLAY:-}" ] && platform=xcb
QT_QPA_PLATFORM=$platform "$root/usr/bin/explorevlm" --exit-after 1500 >"$work/console.txt" 2>&1 ||
  { cat "$work/console.txt"; fail "the console exited with $?"; }
QT_QPA_PLATFORM=$platform "$root/usr/bin/explorevlm" --language zh_CN --exit-after 500 \
  >"$work/console_zh.txt" 2>&1 || { cat "$work/console_zh.txt"; fail "the Chinese console exited with $?"; }
echo "package_test: $(basename "$deb") installs and runs"
