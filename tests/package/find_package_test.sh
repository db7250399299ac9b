#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds tests/package/consumer against it with
# find_package(eigengrasp), and runs it on an installed hand.
set -euo pipefail
build_dir="$1"; source_dir="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" > /dev/null
cmake -S "$source_dir/tests/package/consumer" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/build" > /dev/null
"$work/build/consumer" "$work/prefix/share/eigengrasp/datasets/hands/human20/hand.yaml"
