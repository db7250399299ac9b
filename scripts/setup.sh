#!/usr/bin/env bash
# Installs the Debian packages eigengrasp needs (only the missing ones), then configures and builds into build/.
# Idempotent: a second run installs nothing and rebuilds only what changed.
# scripts/setup.sh --packages-only: only the packages, with clang for the instrumented build
# (scripts/sanitize.sh, scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  cmake g++ ninja-build pkg-config ccache
  libembree-dev libtbb-dev libeigen3-dev libassimp-dev liburdfdom-dev libmujoco-dev libmujoco-samples
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libgtest-dev libbenchmark-dev
  libqhull-dev libpng-dev gnuplot-nox libopencv-dev libapriltag-dev libpcl-dev
  libompl-dev libfcl-dev libtinyxml-dev libmeshoptimizer-dev libjpeg-dev
  pybind11-dev python3-dev python3-pybind11 python3-numpy python3-pytest python3-distributed openmpi-bin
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

# Test tools from the npm registry (never part of the product): the Khronos glTF validator. Pinned in
# tests/tools/gltf/package-lock.json; without npm or the registry its test skips.
if command -v npm > /dev/null && [ ! -d tests/tools/gltf/node_modules/gltf-validator ]; then
  (cd tests/tools/gltf && npm ci --no-audit --no-fund --loglevel=error > /dev/null 2>&1) \
    || echo "setup: could not install the glTF validator with npm (its test will skip)"
fi

# ccache keys on absolute paths unless told the tree's root: a second clone then hits the cache too.
export CCACHE_BASEDIR="$PWD"
BUILD_TYPE="${BUILD_TYPE:-Release}"
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$BUILD_TYPE"
fi
cmake --build build -j "$(nproc)"
