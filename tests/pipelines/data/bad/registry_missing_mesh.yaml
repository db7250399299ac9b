family: tag36h11
objects:
  - {name: mug, mesh: no_such_mesh.obj, tag_size: 0.05, tags: [{id: 1}]}
