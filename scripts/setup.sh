#!/usr/bin/env bash
# Installs the Debian packages eigengrasp needs (only the missing ones), then configures and builds into build/.
# Idempotent: a second run installs nothing and rebuilds only what changed.
# scripts/setup.sh --packages-only: only the packages, with clang for the instrumented build
# (scripts/sanitize.sh, scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  cmake g++ ninja-build pkg-config ccache
  libembree-dev libtbb-dev libeigen3-dev libassimp-dev liburdfdom-dev libmujoco-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libgtest-dev libbenchmark-dev
  libqhull-dev libpng-dev gnuplot-nox libopencv-dev libapriltag-dev libpcl-dev
  libompl-dev libfcl-dev libtinyxml-dev libmeshoptimizer-dev libjpeg-dev
)

packages_only=false
if [ "${1:-}" = "--packages-only" ]; then
  packages_only=true
  PACKAGES+=(clang)  # libFuzzer and the sanitizer runtimes come with Debian's clang-14
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -q
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

$packages_only && exit 0

# ccache keys on absolute paths unless told the tree's root: a second clone then hits the cache too.
export CCACHE_BASEDIR="$PWD"
BUILD_TYPE="${BUILD_TYPE:-Release}"
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$BUILD_TYPE"
fi
cmake --build build -j "$(nproc)"
