arm: panda
hand: panda_gripper
objects: [{name: box, box: [0.05, 0.05, 0.1], pose: {translation: [0.5, 0, 0.05], rpy: [0, 0, 0]}}]
target: box
strat: home
