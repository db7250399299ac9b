# Ground truth of the rendered scene, arm base frame (m). Written by make_tabletop_scene.
objects:
  mug: {translation: [0.500000, -0.020000, 0.000600], quaternion_wxyz: [0.980066578, 0.000000000, 0.000000000, 0.198669331]}
  soup_can: {translation: [0.480000, 0.220000, 0.000000], quaternion_wxyz: [0.988771078, 0.000000000, 0.000000000, -0.149438132]}
T_world_camera: {translation: [1.250000, 0.250000, 0.650000], quaternion_wxyz: [-0.267072992, 0.564041223, 0.706198682, -0.334384416]}
