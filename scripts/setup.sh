#!/usr/bin/env bash
# Installs every dependency of ExploreVLM Console from Debian 12 packages, then configures and
# builds the project into build/. Idempotent: packages already present are not fetched again and
# the build is incremental (ccache). Runs as root, or through sudo when started by a user.
#
#   scripts/setup.sh                    install, configure, build everything into build/
#   scripts/setup.sh --deps-only        install only
#   scripts/setup.sh --sanitize address build with clang's AddressSanitizer and UBSan into
#                                       build-asan/ (with libFuzzer's coverage: the fuzz
#                                       targets come from this build too)
#   scripts/setup.sh --sanitize thread  build with ThreadSanitizer into build-tsan/
#   scripts/setup.sh --target NAME      build only NAME (repeatable)
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
deps_only=0
sanitize=""
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --deps-only) deps_only=1 ;;
    --sanitize|--target)
      [ $# -ge 2 ] || { echo "setup.sh: $1 needs a value (try --help)" >&2; exit 2; }
      if [ "$1" = --target ]; then targets+=("$2"); else sanitize=$2; fi
      shift ;;
    -h|--help) sed -n '2,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done

# What a sanitizer build differs in: its folder, the compiler (clang: GCC has no libFuzzer) and
# the flags. -O1 and line tables only: what the sanitizers' authors advise, enough for symbolized
# reports, and far cheaper to compile on two cores than -O2 -g.
sanitizer_flags="-O1 -gline-tables-only -fno-omit-frame-pointer"
case "$sanitize" in
  "") build_dir=${EVLM_BUILD_DIR:-"$top/build"} ;;
  address)
    build_dir=${EVLM_BUILD_DIR:-"$top/build-asan"}
    sanitizer_flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined $sanitizer_flags" ;;
  thread)
    build_dir=${EVLM_BUILD_DIR:-"$top/build-tsan"}
    sanitizer_flags="-fsanitize=thread $sanitizer_flags" ;;
  *) echo "setup.sh: --sanitize takes address or thread, not '$sanitize'" >&2; exit 2 ;;
esac

# One list, shared by the check and the install. OpenCV comes as its split module packages:
# libopencv-dev alone pulls ~240 packages (VTK, Qt 5, GDAL); CMakeLists.txt finds the split
# modules without OpenCVConfig.cmake.
packages=(
  build-essential cmake pkg-config ccache python3 clang-format
  qt6-base-dev qt6-base-dev-tools qt6-tools-dev qt6-tools-dev-tools qt6-l10n-tools
  libqt6opengl6-dev qt6-svg-dev qt6-qpa-plugins
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  libopencv-calib3d-dev
  libeigen3-dev libopenscenegraph-dev libcurl4-openssl-dev nlohmann-json3-dev liburdfdom-dev
  file xvfb xauth mesa-utils libgl1-mesa-dri libegl1 libegl-mesa0 libegl-dev fonts-dejavu-core
  fonts-wqy-microhei
  dpkg-dev
)
# file and dpkg-dev: CPack's .deb (scripts/package.sh) finds the libraries the programs link with
# them (dpkg-shlibdeps); the suite builds and installs the package once.
# What a script needs beyond the build: its own names.
# shellcheck disable=SC2206
packages+=(${EVLM_EXTRA_PACKAGES:-})
# clang, its sanitizer runtimes and libFuzzer (llvm-symbolizer comes with them).
[ -n "$sanitize" ] && packages+=(clang libclang-rt-14-dev)

missing=()
for p in "${packages[@]}"; do
  if [ "$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null)" != installed ]; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup.sh: installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup.sh: run as root or install sudo" >&2; exit 1; }
    sudo=sudo
  fi
  $sudo apt-get update
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all ${#packages[@]} Debian packages are present"
fi

[ "$deps_only" -eq 1 ] && exit 0

# Warnings are errors here as in CI: everyone builds with the same compiler (Debian 12's GCC 12).
# The sanitizer builds use clang and keep its warnings advisory (its set differs from GCC's).
# RelWithDebInfo with line tables only (-g1): backtraces name every function and line, and
# a build compiles a quarter faster and links objects a fifth the size of -g's (for a debugger
# session, EVLM_BUILD_TYPE=Debug).
if [ -z "$sanitize" ]; then
  cmake -S "$top" -B "$build_dir" -DCMAKE_BUILD_TYPE="${EVLM_BUILD_TYPE:-RelWithDebInfo}" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
    -DEVLM_WERROR=ON -DCMAKE_CXX_COMPILER_LAUNCHER=ccache >/dev/null
else
  cmake -S "$top" -B "$build_dir" -DCMAKE_BUILD_TYPE= \
    -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
    -DCMAKE_CXX_FLAGS="$sanitizer_flags" -DCMAKE_EXE_LINKER_FLAGS="${sanitizer_flags/fuzzer-no-link,/}" \
    -DEVLM_FUZZ="$([ "$sanitize" = address ] && echo ON || echo OFF)" -DEVLM_TEST_TIMEOUT=1500 >/dev/null
fi
if [ ${#targets[@]} -gt 0 ]; then
  cmake --build "$build_dir" -j"${EVLM_JOBS:-2}" --target "${targets[@]}"
else
  cmake --build "$build_dir" -j"${EVLM_JOBS:-2}"
fi
