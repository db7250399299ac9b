# Franka Panda (moveit_resources panda_description, Apache-2.0) as eigengrasp's arm: docs/FORMATS.md.
name: panda
description: panda_arm.urdf        # the arm alone: links panda_link0..panda_link8
srdf: panda.srdf                   # disabled collision pairs and named states (MoveIt's panda config)
base_link: panda_link0             # the robot base frame: the world of a reach scene
flange_link: panda_link8           # where the hand is mounted
home: ready                        # an SRDF group_state, or 7 joint values (rad)
# Franka's documented joint limits ("Robot and interface specifications", FCI docs), over the URDF's
# (moveit_resources gives 2.3925 rad/s for joint 1 ...): velocities rad/s, accelerations rad/s².
velocity_limits: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
acceleration_limits: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
hand: panda_gripper                # default hand: a name under datasets/hands/ or a hand.yaml path
mounts:                            # T_flange_palm per hand; a hand not listed is mounted automatically
  panda_gripper:                   # (its approach direction along the flange's z, the palm's back on the flange)
    translation: [0, 0, 0]         # m
    rpy: [0, 0, -0.785398163397]   # rad, as panda.urdf's panda_hand_joint
