# A reach scene (docs/FORMATS.md): the Panda at the origin of its base frame, a table whose top is 2 mm
# below the base, the YCB mug to grasp and two obstacles. Metres and radians, in the arm's base frame.
arm: panda                          # datasets/arms/panda/arm.yaml
# hand: human20                     # default: the hand the grasps were planned for
table:
  box: [1.6, 1.2, 0.04]             # full extents, m
  pose: {translation: [0.3, 0.0, -0.022]}
objects:
  - name: mug
    mesh: mug                       # datasets/objects/mug (its frame: the YCB model's, base near z = 0)
    pose: {translation: [0.5, 0.0, 0.001], rpy: [0, 0, 0]}
  - name: can
    mesh: soup_can
    pose: {translation: [0.45, 0.25, 0.0]}
  - name: carton
    box: [0.08, 0.16, 0.20]
    pose: {translation: [0.55, -0.25, 0.1]}
target: mug
start: home                         # or an SRDF state name, or 7 joint values (rad)
