# An eigengrasp run scene (docs/FORMATS.md): a rendered tabletop with two tagged YCB objects.
# Everything in the arm's base frame (the world), metres and radians. Written by make_tabletop_scene.
camera: camera.yaml
T_world_camera: {translation: [1.250000, 0.250000, 0.650000], quaternion_wxyz: [-0.267072992, 0.564041223, 0.706198682, -0.334384416]}
image: image.png
registry: tags.yaml
arm: panda
hand: human20
table: {box: [1.6, 1.2, 0.04], pose: {translation: [0.300000, 0.000000, -0.022000], quaternion_wxyz: [1.000000000, 0.000000000, 0.000000000, 0.000000000]}}
target: {name: mug}
plan: {budget: 1.0, max_grasps: 5, seed: 1}
reach: {count: 1, planner: RRTConnect, plan_time: 1.0}
