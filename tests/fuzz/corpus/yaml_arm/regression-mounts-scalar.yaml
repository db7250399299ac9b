# Franka Panda (moveit_resources panda_description, Apache-2.0) as eigengrasp's arm: docs/FORMATS.md.
name: panda
description: panda_arm.urdf        # the arm alone: links panda_link0..panda_link8
srdf: panda.srdf                   # disabled collision pairs and named states (MoveIt's panda config)
base_link: panda_link0             # the robot base frame: the world of a reach scene
flange_link: panda_link4           # where the hand is mounted
home: ready                        # an SRDF group_state, or 7 joint values (rad)
hand: panda_gripper                # default hand: a name under datasets/hands/ or a hand.yaml path
mounts:        "                   # T_flange_palm per hand; a hand not listed is mounted automatically
  panda_gripper:                   # (its approach direction along the flange's z, the palm's back on the flange)
    translation: [0, 0, 0]         # m
    rpy: [0, 0, -0.785398163397]   # rad, as panda.urdf's panda_hand_joint
