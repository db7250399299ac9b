# A reach scene for the CLI tests: the Panda with its gripper, a 5 × 5 × 10 cm box to grasp.
arm: panda
hand: panda_gripper
table: {box: [1.6, 1.2, 0.04], pose: {translation: [0.3, 0, -0.022]}}
objects:
  - {name: box, box: [0.05, 0.05, 0.10], pose: {translation: [0.5, 0.0, 0.05]}}
  - {name: carton, box: [0.08, 0.16, 0.2], pose: {translation: [0.55, -0.25, 0.1]}}
target: box
