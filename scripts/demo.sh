#!/usr/bin/env bash
# The main job on bundled data: `eigengrasp run` on the rendered tabletop (datasets/scenes/tabletop):
# the tags locate the mug and the soup can, the planner finds form-closure grasps of the mug for the
# human hand on the Panda, the first reachable one gets its reach planned (demo/run/). Then the hand
# alone closes on the mug (demo/grasp.png) and the planner's best grasps are drawn (demo/plan.png).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh > /dev/null
mkdir -p demo
./build/eigengrasp run --scene datasets/scenes/tabletop/run.yaml --out demo/run
./build/eigengrasp autograsp --hand human20 --object mug --approach 0,1,0 --amplitudes=-2,0 \
  --out demo/grasp.png --json demo/grasp.json
./build/eigengrasp plan --hand human20 --object mug --budget 2s --max-grasps 5 --seed 1 \
  --out demo/grasps.json --render demo/plan.png
echo "demo: demo/run/reach.png shows the arm at the pre-grasp, at the grasp and the grasp close up;"
echo "      demo/run/result.json holds the objects, the grasp, the trajectory and each stage's time;"
echo "      demo/run/trajectory.json is the arm's and the hand's JointTrajectory, demo/run/grasp.moveit.json the grasp for MoveIt;"
echo "      demo/run/scene.gltf opens in any glTF viewer or Blender (y up, the reach animated);"
echo "      demo/grasp.png is the hand closed on the mug, demo/plan.png the best planned grasp"
