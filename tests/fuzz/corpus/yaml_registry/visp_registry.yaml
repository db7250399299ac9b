# Two ViSP benchmark tags (ids 0 and 1, 0.2 m black squares) said to be on one "board" object
family: tag36h11
objects:
  - name: board
    mesh: ../../../datasets/objects/soup_can/mesh.obj
    tag_size: 0.2
    tags:
      - {id: 0, T_object_tag: {translation: [0, 0, 0], rpy: [0, 0, 0]}}
