<?xml version="1.0"?>
<!-- The hand of moveit_resources panda_description/urdf/panda.urdf (Apache-2.0), cut out by scripts/dev/generate_hands.py. -->
<robot name="panda_gripper">
<link name="panda_hand">
        
        <collision>
            <geometry>
                <mesh filename="meshes/hand.stl" />
            </geometry>
        </collision>
    </link>
<link name="panda_leftfinger">
        
        <collision>
            <geometry>
                <mesh filename="meshes/finger.stl" />
            </geometry>
        </collision>
    </link>
<link name="panda_rightfinger">
        
        <collision>
            <origin rpy="0 0 3.14159265359" xyz="0 0 0" />
            <geometry>
                <mesh filename="meshes/finger.stl" />
            </geometry>
        </collision>
    </link>
<joint name="panda_finger_joint1" type="prismatic">
        <parent link="panda_hand" />
        <child link="panda_leftfinger" />
        <origin rpy="0 0 0" xyz="0 0 0.0584" />
        <axis xyz="0 1 0" />
        <limit effort="20" lower="0.0" upper="0.04" velocity="0.2" />
    </joint>
<joint name="panda_finger_joint2" type="prismatic">
        <parent link="panda_hand" />
        <child link="panda_rightfinger" />
        <origin rpy="0 0 0" xyz="0 0 0.0584" />
        <axis xyz="0 -1 0" />
        <limit effort="20" lower="0.0" upper="0.04" velocity="0.2" />
        <mimic joint="panda_finger_joint1" />
    </joint>
</robot>
