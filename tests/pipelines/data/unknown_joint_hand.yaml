name: unknown_joint
description: ../../../datasets/hands/human20/human20.urdf
palm_link: palm
approach: {origin: [0, 0, 0], direction: [0, -1, 0]}
posture_joints: [index_mcp, index_pip]
eigengrasps:
  origin: [0, 0]
  components:
    - {name: EG1, range: [-1, 1], values: {index_mcp: 1, wrist_flex: 1}}
closing: [1, 1]
