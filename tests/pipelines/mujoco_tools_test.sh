#!/usr/bin/env bash
# mujoco_tools_test.sh EIGENGRASP GRASPS OUTDIR: the MJCF that `eigengrasp simulate --export-mjcf` writes
# opens in MuJoCo's own tools (Debian's libmujoco-samples: mujoco-simulate is the viewer; mujoco-compile
# and mujoco-testspeed load the same file headless). Skips (77) without them.
set -euo pipefail
cli="$1"; grasps="$2"; out="$3"
if ! command -v mujoco-compile > /dev/null || ! command -v mujoco-testspeed > /dev/null; then
  echo "skipped: needs mujoco-compile and mujoco-testspeed (apt-get install libmujoco-samples)"; exit 77
fi
mkdir -p "$out"
"$cli" simulate --grasps "$grasps" --out "$out/sim.json" --export-mjcf "$out/model.xml" > /dev/null 2>&1 || [ $? -eq 1 ]
rm -f "$out/model.mjb"
mujoco-compile "$out/model.xml" "$out/model.mjb" > "$out/compile.log" 2>&1 || { echo "mujoco-compile refused it:"; cat "$out/compile.log"; exit 1; }
[ -s "$out/model.mjb" ] || { echo "mujoco-compile wrote nothing"; exit 1; }
mujoco-testspeed "$out/model.xml" 200 1 > "$out/speed.log" 2>&1 || { echo "mujoco-testspeed failed:"; cat "$out/speed.log"; exit 1; }
grep -q "Time per step" "$out/speed.log" || { echo "mujoco-testspeed did not step it"; cat "$out/speed.log"; exit 1; }
echo "ok: MuJoCo's tools load and step the exported model ($(grep 'Time per step' "$out/speed.log" | tr -s ' '))"
