<?xml version="1.0"?>
<robot name="negative_box">
  <link name="palm"><collision><geometry><box size="-0.1 0.1 0.1"/></geometry></collision></link>
  <link name="finger"><collision><geometry><box size="0.02 0.02 0.05"/></geometry></collision></link>
  <joint name="flex" type="revolute"><parent link="palm"/><child link="finger"/><origin xyz="0 0 0.06"/><axis xyz="1 0 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
</robot>
