#!/usr/bin/env bash
# The run's scene.gltf through the Khronos glTF-Validator: 0 errors (and none of the zero-length normals
# it once found). The validator is an npm test tool, installed by scripts/setup.sh into this folder;
# without it (no npm, no registry) the test skips with one line.
set -euo pipefail
cli="$1"; scene="$2"
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -d "$here/node_modules/gltf-validator" ] || ! command -v node > /dev/null; then
  echo "SKIP: the glTF validator is not installed (scripts/setup.sh installs it with npm)"; exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cli" run --scene "$scene" --out "$work/run" --no-render > "$work/run.log" 2>&1 || { cat "$work/run.log"; exit 1; }
node "$here/validate.js" "$work/run/scene.gltf"
