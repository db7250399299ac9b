#!/usr/bin/env bash
# Installs the build into a temporary prefix, moves the prefix (it must not depend on where it was
# installed), then from the moved install tree: builds a consumer of the pipeline (runScene on the
# installed tabletop scene), builds one of the planning component alone with the other components'
# dependencies made unfindable, and imports the installed Python module and plans with it.
set -euo pipefail
build_dir="$1"; source_dir="$2"; python="${3:-}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/installed" > /dev/null
mv "$work/installed" "$work/prefix"
for c in consumer consumer_planning; do
  cmake -S "$source_dir/tests/package/$c" -B "$work/$c" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/$c.log" 2>&1 \
    || { cat "$work/$c.log"; exit 1; }
  cmake --build "$work/$c" > "$work/$c.build.log" 2>&1 || { cat "$work/$c.build.log"; exit 1; }
done
env -u EIGENGRASP_DATASETS "$work/consumer/consumer" | tee "$work/out.txt"
grep -q "^datasets $work/prefix/share/eigengrasp/datasets" "$work/out.txt" || { echo "FAIL: the datasets were not found under the moved prefix"; exit 1; }
env -u EIGENGRASP_DATASETS "$work/consumer_planning/consumer_planning"
if [ -n "$python" ]; then
  env -u EIGENGRASP_DATASETS PYTHONPATH="$work/prefix/lib/python3/dist-packages" "$python" -c "
import eigengrasp as eg
assert eg.__file__.startswith('$work/prefix'), eg.__file__
assert str(eg.datasets_dir()).startswith('$work/prefix'), eg.datasets_dir()
r = eg.Planner(eg.load_hand('human20'), eg.load_mesh('mug'), threads=1, chains=1).plan(budget=60, max_steps=30000)
assert r.grasps, r.reason
print('python from the install tree:', r.status, len(r.grasps), 'grasps')
"
fi
