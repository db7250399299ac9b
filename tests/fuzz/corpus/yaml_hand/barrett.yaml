# Barrett BH8-282 (barrett_hand_common, BSD). Eigengrasps after GraspIt!'s Barrett eigen file:
# EG1 = spread, EG2 = close (all three flexion joints together), origin (1.13, 0.79, 0.79, 0.79) rad.
name: barrett
description: bh282.urdf
palm_link: bh_base_link
approach:
  origin: [0.0, 0.0, 0.06]
  direction: [0, 0, 1]
posture_joints: [bh_j11_joint, bh_j12_joint, bh_j22_joint, bh_j32_joint]
eigengrasps:
  normalize: false
  origin: [1.13, 0.79, 0.79, 0.79]
  components:
    - name: spread
      eigenvalue: 0.51
      range: [-1.13, 2.0]
      values: [1, 0, 0, 0]
    - name: close
      eigenvalue: 0.25
      range: [-0.79, 1.65]
      values: [0, 1, 1, 1]
closing: [0, 1, 1, 1]
virtual_contacts:
  - {link: bh_finger_13_link, position: [-0.03, 0.012, 0], normal: [0, 1, 0], mu: 1.0}
  - {link: bh_finger_23_link, position: [-0.03, 0.012, 0], normal: [0, 1, 0], mu: 1.0}
  - {link: bh_finger_33_link, position: [-0.03, 0.012, 0], normal: [0, 1, 0], mu: 1.0}
  - {link: bh_base_link, position: [0, 0, 0.06], normal: [0, 0, 1], mu: 0.5}
