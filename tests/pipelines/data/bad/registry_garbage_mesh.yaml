family: tag36h11
objects:
  - {name: mug, mesh: garbage.obj, tag_size: 0.05, tags: [{id: 1}]}
