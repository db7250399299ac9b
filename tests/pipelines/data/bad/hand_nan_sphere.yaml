name: nan_sphere
description: nan_sphere.urdf
palm_link: palm
approach: {origin: [0, 0, 0.05], direction: [0, 0, 1]}
eigengrasps:
  origin: [0]
  components: [{range: [0, 1.5], values: [1]}]
closing: [1]
