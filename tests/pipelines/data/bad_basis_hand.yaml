# A basis of the wrong size for the hand it names.
name: bad
description: ../../../datasets/hands/human20/human20.urdf
palm_link: palm
approach: {origin: [0, 0, 0], direction: [0, -1, 0]}
eigengrasps:
  origin: [0, 0, 0]
  components:
    - {name: EG1, range: [-1, 1], values: [1, 0, 0]}
closing: {index_mcp: 1}
