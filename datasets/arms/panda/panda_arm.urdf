<?xml version="1.0" encoding="utf-8"?>
<!-- The Franka Panda arm (links 0-8) of moveit/moveit_resources@ef5836d panda_description/urdf/panda.urdf,
     reduced for eigengrasp: the gripper links and joints and the visual meshes removed, collision mesh
     paths made relative. Apache-2.0 (LICENSE). A hand is mounted on panda_link8 by arm.yaml. -->
<robot name="panda">
    <link name="panda_link0">
        <collision>
            <geometry>
                <mesh filename="meshes/collision/link0.stl" />
            </geometry>
        </collision>
    </link>
    <link name="panda_link1">
        <collision>
            <geometry>
                <mesh filename="meshes/collision/link1.stl" />
            </geometry>
        </collision>
    </link>
    <link name="panda_link2">
        <collision>
            <geometry>
                <mesh filename="meshes/collision/link2.stl" />
            </geometry>
        </collision>
    </link>
    <link name="panda_link3">
        <collision>
            <geometry>
                <mesh filename="meshes/collision/link3.stl" />
            </geometry>
        </collision>
    </link>
    <link name="panda_link4">
        <collision>
            <geometry>
                <mesh filename="meshes/collision/link4.stl" />
            </geometry>
        </collision>
    </link>
    <link name="panda_link5">
        <collision>
            <geometry>
                <mesh filename="meshes/collision/link5.stl" />
            </geometry>
        </collision>
    </link>
    <link name="panda_link6">
        <collision>
            <geometry>
                <mesh filename="meshes/collision/link6.stl" />
            </geometry>
        </collision>
    </link>
    <link name="panda_link7">
        <collision>
            <geometry>
                <mesh filename="meshes/collision/link7.stl" />
            </geometry>
        </collision>
    </link>
    <link name="panda_link8" />
    <joint name="panda_joint1" type="revolute">
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-2.8973" soft_upper_limit="2.8973" />
        <origin rpy="0 0 0" xyz="0 0 0.333" />
        <parent link="panda_link0" />
        <child link="panda_link1" />
        <axis xyz="0 0 1" />
        <limit effort="87" lower="-2.9671" upper="2.9671" velocity="2.3925" />
    </joint>
    <joint name="panda_joint2" type="revolute">
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-1.7628" soft_upper_limit="1.7628" />
        <origin rpy="-1.57079632679 0 0" xyz="0 0 0" />
        <parent link="panda_link1" />
        <child link="panda_link2" />
        <axis xyz="0 0 1" />
        <limit effort="87" lower="-1.8326" upper="1.8326" velocity="2.3925" />
    </joint>
    <joint name="panda_joint3" type="revolute">
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-2.8973" soft_upper_limit="2.8973" />
        <origin rpy="1.57079632679 0 0" xyz="0 -0.316 0" />
        <parent link="panda_link2" />
        <child link="panda_link3" />
        <axis xyz="0 0 1" />
        <limit effort="87" lower="-2.9671" upper="2.9671" velocity="2.3925" />
    </joint>
    <joint name="panda_joint4" type="revolute">
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-3.0718" soft_upper_limit="0.0175" />
        <origin rpy="1.57079632679 0 0" xyz="0.0825 0 0" />
        <parent link="panda_link3" />
        <child link="panda_link4" />
        <axis xyz="0 0 1" />
        <limit effort="87" lower="-3.1416" upper="0.0873" velocity="2.3925" />
    </joint>
    <joint name="panda_joint5" type="revolute">
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-2.8973" soft_upper_limit="2.8973" />
        <origin rpy="-1.57079632679 0 0" xyz="-0.0825 0.384 0" />
        <parent link="panda_link4" />
        <child link="panda_link5" />
        <axis xyz="0 0 1" />
        <limit effort="12" lower="-2.9671" upper="2.9671" velocity="2.8710" />
    </joint>
    <joint name="panda_joint6" type="revolute">
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-0.0175" soft_upper_limit="3.7525" />
        <origin rpy="1.57079632679 0 0" xyz="0 0 0" />
        <parent link="panda_link5" />
        <child link="panda_link6" />
        <axis xyz="0 0 1" />
        <limit effort="12" lower="-0.0873" upper="3.8223" velocity="2.8710" />
    </joint>
    <joint name="panda_joint7" type="revolute">
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-2.8973" soft_upper_limit="2.8973" />
        <origin rpy="1.57079632679 0 0" xyz="0.088 0 0" />
        <parent link="panda_link6" />
        <child link="panda_link7" />
        <axis xyz="0 0 1" />
        <limit effort="12" lower="-2.9671" upper="2.9671" velocity="2.8710" />
    </joint>
    <joint name="panda_joint8" type="fixed">
        <origin rpy="0 0 0" xyz="0 0 0.107" />
        <parent link="panda_link7" />
        <child link="panda_link8" />
        <axis xyz="0 0 0" />
    </joint>
</robot>
