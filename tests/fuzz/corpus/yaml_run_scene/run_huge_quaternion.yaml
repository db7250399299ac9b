camera: ../../../../datasets/scenes/tabletop/camera.yaml
T_world_camera: {translation: [1.250000, 0.250000, 0.650000], quaternion_wxyz: [1e300, 1e300, 0, 0]}
image: ../../../../datasets/scenes/tabletop/image.png
registry: ../../../../datasets/scenes/tabletop/tags.yaml
arm: panda
hand: human20
table: {box: [1.6, 1.2, 0.04], pose: {translation: [0.3, 0, -0.022]}}
target: {name: mug}
