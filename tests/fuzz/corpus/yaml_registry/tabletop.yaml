# Which tags are on which objects (docs/FORMATS.md, tag registry). Written by make_tabletop_scene.
family: tag36h11
objects:
  - name: mug
    mesh: ../../objects/mug/mesh.obj
    tag_size: 0.05
    tags:
      - {id: 1, T_object_tag: {translation: [0.082895, -0.035048, 0.000500], quaternion_wxyz: [0.000000000, 0.980066578, -0.198669331, -0.000000000]}}
  - name: soup_can
    mesh: ../../objects/soup_can/mesh.obj
    tag_size: 0.05
    tags:
      - {id: 2, T_object_tag: {translation: [0.085980, 0.026597, 0.000500], quaternion_wxyz: [0.000000000, 0.988771078, 0.149438132, 0.000000000]}}
