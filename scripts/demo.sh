#!/usr/bin/env bash
# The main job on bundled data: the human hand closes on the YCB mug (demo/grasp.png, .json), then the
# eigengrasp planner finds form-closure grasps of the mug (demo/plan.png, demo/grasps.json).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh > /dev/null
mkdir -p demo
./build/eigengrasp autograsp --hand human20 --object mug --approach 0,1,0 --amplitudes=-2,0 \
  --out demo/grasp.png --json demo/grasp.json
./build/eigengrasp hand render human20 --amplitudes 2,0 --out demo/human20.png
./build/eigengrasp plan --hand human20 --object mug --budget 2s --max-grasps 5 --seed 1 \
  --out demo/grasps.json --render demo/plan.png
echo "demo: demo/grasp.png is the hand closed on the mug, demo/plan.png the best planned grasp;"
echo "      demo/grasp.json and demo/grasps.json hold contacts, poses and quality (metres, object frame)"
