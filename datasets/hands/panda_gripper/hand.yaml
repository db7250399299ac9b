# Franka Panda hand (moveit_resources panda_description, Apache-2.0): a parallel jaw with one eigengrasp.
# The finger joint is the half-opening, 0 (closed) to 0.04 m (open); finger 2 mimics finger 1.
name: panda_gripper
description: panda_gripper.urdf
palm_link: panda_hand
approach:
  origin: [0.0, 0.0, 0.1034]
  direction: [0, 0, 1]
posture_joints: [panda_finger_joint1]
eigengrasps:
  normalize: false
  origin: [0.04]
  components:
    - name: open
      eigenvalue: 1.0
      range: [-0.04, 0.0]
      values: [1]
closing: [-1]
virtual_contacts:
  - {link: panda_leftfinger, position: [0, 0.008, 0.045], normal: [0, -1, 0], mu: 0.8}
  - {link: panda_rightfinger, position: [0, -0.008, 0.045], normal: [0, 1, 0], mu: 0.8}
# The finger pads press patches, not points: soft-finger contacts resist a moment about the pad normal
# of up to γ × normal force. γ = (2/3)·μ·a for a uniformly pressed disc of radius a ≈ 1 cm at μ = 0.8.
soft_contacts:
  torsional_friction: 0.005
  links: [panda_leftfinger, panda_rightfinger]
