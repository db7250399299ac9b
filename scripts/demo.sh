#!/usr/bin/env bash
# The main job on bundled data: the human hand closes on the YCB mug; prints the contacts and writes
# demo/grasp.png (four views) and demo/grasp.json.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh > /dev/null
mkdir -p demo
./build/eigengrasp autograsp --hand human20 --object mug --approach 0,1,0 --amplitudes=-2,0 \
  --out demo/grasp.png --json demo/grasp.json
./build/eigengrasp hand render human20 --amplitudes 2,0 --out demo/human20.png
echo "demo: open demo/grasp.png to see the grasp; demo/grasp.json holds the contacts (metres, world frame)"
