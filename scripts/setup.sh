#!/usr/bin/env bash
# Installs every dependency of ExploreVLM Console from Debian 12 packages, then configures and
# builds the project into build/. Idempotent: packages already present are not fetched again and
# the build is incremental (ccache). Runs as root, or through sudo when started by a user.
#
#   scripts/setup.sh              install, configure, build
#   scripts/setup.sh --deps-only  install only
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${EVLM_BUILD_DIR:-"$top/build"}
deps_only=0
for arg in "$@"; do
  case "$arg" in
    --deps-only) deps_only=1 ;;
    -h|--help) sed -n '2,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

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
  xvfb xauth mesa-utils libgl1-mesa-dri libegl1 libegl-mesa0 libegl-dev fonts-dejavu-core
)
# What a script needs beyond the build (clang for the fuzzers and sanitizers): its own names.
# shellcheck disable=SC2206
packages+=(${EVLM_EXTRA_PACKAGES:-})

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
cmake -S "$top" -B "$build_dir" -DCMAKE_BUILD_TYPE="${EVLM_BUILD_TYPE:-RelWithDebInfo}" \
  -DEVLM_WERROR=ON -DCMAKE_CXX_COMPILER_LAUNCHER=ccache >/dev/null
cmake --build "$build_dir" -j"${EVLM_JOBS:-2}"
