name: urdf_broken
description: malformed.urdf
palm_link: a
approach: {origin: [0, 0, 0], direction: [0, 0, 1]}
eigengrasps: {origin: [], components: []}
closing: []
