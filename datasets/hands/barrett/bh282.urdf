<?xml version="1.0"?>
<!-- Expanded from barrett_hand_description/urdf/bh282.urdf.xacro (BSD) by scripts/dev/generate_hands.py. -->
<robot name="bh282">
		
		  
		
		<!-- HAND BASE_LINK (RED) -->
		<link name="bh_base_link">
			<inertial>
			  <mass value="3.0" />
			  <origin xyz="0 0 0" />
			  <inertia  ixx="1.0" ixy="0.0"  ixz="0.0"  iyy="1.0"  iyz="0.0"  izz="1.0" />
			</inertial>
			<visual>
			   <origin xyz="0 0 0" rpy="0 0 0" />
			   <geometry>
				  <mesh filename="meshes/palm_282.dae"/>
			   </geometry>
			   <material name="Grey">
				  <color rgba="0.75 0.75 0.75 1.0"/>
			   </material>
			</visual>
			<collision>
			   <origin xyz="0 0 0" rpy="0 0 0 " />
			   <geometry>
				  <mesh filename="meshes/palm_282.dae"/>
			   </geometry>
			   <contact_coefficients kd="1.0" kp="1000.0" mu="0"/>
			</collision>     
		</link>

		
		<!-- finger 3 -->
		<!-- finger 31 link -->
		<link name="bh_finger_31_link">
		 <inertial>
		   <mass value="0.1"/>
		   <origin xyz="-0.046 0 0" rpy="0 0 0"/>
		   <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
		 </inertial>
		 <visual>
		   <origin xyz="-0.04 0 0" rpy="0 0 0" />
		   <geometry>
			  <mesh filename="meshes/knuckle_fixed.dae" />
		   </geometry>
		   <material name="Black"/>
		 </visual>		
		 <collision>
		   <origin xyz="-0.04 0 0" rpy="0 0 0" />
		   <geometry>
			  <mesh filename="meshes/knuckle_fixed.dae"/>
		   </geometry>
		   <contact_coefficients kd="1.0" kp="1000.0" mu="0"/>
		  </collision>
		</link>

		<!-- joint between BH_palm_link and BH_finger_31_link -->
		<!-- finger3 is the center finger and is fixed -->
		<joint name="bh_j31_joint" type="fixed">
			<parent link="bh_base_link"/>
			<child link="bh_finger_31_link"/>
			<origin xyz="0 0 0.0252" rpy="0 0 -1.570796327"/>
		</joint>
		
		<!-- finger 32 link -->
		<link name="bh_finger_32_link">
			 <inertial>
				<mass value="0.1"/>
				<origin xyz="0 0 0" rpy="0 0 0"/>
				<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
			 </inertial>
			 <visual>
				<origin xyz="0 0 0" rpy="0 0 0" />
				<geometry>
				  <mesh filename="meshes/finger.dae" />
				</geometry>
				<material name="Blue" />
			 </visual>		
			 <collision>
				<origin xyz="0 0 0" rpy="0 0 0" />
				<geometry>
				  <mesh filename="meshes/finger.dae" />
				</geometry>
				<contact_coefficients kd="1.0" kp="1000.0" mu="0"/>
			 </collision>
		</link>

		<!-- joint between BH_finger_31_link and BH_finger_32_link -->
		<joint name="bh_j32_joint" type="revolute">
			<parent link="bh_finger_31_link"/>
			<child link="bh_finger_32_link"/>
			<origin	xyz="-0.05 0 0.0339"
				rpy="1.5708 -8.8281E-17 0" />
			<axis xyz="0 0 -1"/>
			<limit effort="30.0" lower="0.0" upper="2.44" velocity="2.0"/>
			<dynamics damping="100.0" friction="1.0"/>
		</joint>

		
		
		<!-- finger 33 link -->
		<link name="bh_finger_33_link">
		 <inertial>
			<mass value="0.1"/>
			<origin xyz="0 0 0" rpy="0 0 0"/>
			<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
		 </inertial>
		 <visual>
			<origin xyz="0 0 0" rpy="0 0 0" />
			<geometry>
			  <mesh filename="meshes/finger_tip.dae" />
			</geometry>
			<material name="Blue" />
		 </visual>		
		 <collision>
			<origin xyz="0 0 0" rpy="0 0 0" />
			<geometry>
			  <mesh filename="meshes/finger_tip.dae" />
			</geometry>
			<contact_coefficients kd="1.0" kp="1000.0" mu="0"/>
		 </collision>
		</link>

		<!-- joint between BH_finger_32_link and BH_finger_33_link -->
		<joint name="bh_j33_joint" type="revolute">
			<parent link="bh_finger_32_link"/>
			<child link="bh_finger_33_link"/>
			<origin xyz="-0.069936 0.003 0" rpy="0 0 0" />
			<axis xyz="0 0 -1"/>
			<mimic joint="bh_j32_joint" multiplier="0.3442622950819672"/>
			<limit effort="30.0" lower="0.0" upper="0.84" velocity="2.0"/>
			<dynamics damping="100.0" friction="1.0"/>
		</joint>

		
		
		<!-- finger 1 -->
		<!-- finger 11 link -->
		<link name="bh_finger_11_link">
			<inertial>
			  <mass value="0.1"/>
			  <origin xyz="-0.046 0 0" rpy="0 0 0"/>
			  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
			</inertial>
			<visual>
			  <origin xyz="0 0 0" rpy="0 0 0" />
			  <geometry>
				 <mesh filename="meshes/knuckle.dae" />
			  </geometry>
			  <material name="Green" />
			</visual>
			<collision>
			  <origin xyz="0 0 0" rpy="0 0 0" />
			  <geometry>
				<mesh filename="meshes/knuckle.dae" />
			  </geometry>
			</collision>
		</link>

		<!-- joint between BH_palm_link and BH_finger_11_link -->
		<joint name="bh_j11_joint" type="revolute">
			<parent link="bh_base_link"/>
			<child link="bh_finger_11_link"/>
			<origin xyz="-0.025 0 0.0252" rpy="0 0 1.5708" />
			<axis xyz="0 0 -1"/>
			<limit effort="30.0" lower="0" upper="3.1416" velocity="2.0"/>
			<dynamics damping="100.0" friction="1.0"/>
		</joint>

		
		
		<!-- finger 12 link -->
		<link name="bh_finger_12_link">
			 <inertial>
				<mass value="0.1"/>
				<origin xyz="0 0 0" rpy="0 0 0"/>
				<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
			 </inertial>
			 <visual>
				<origin xyz="0 0 0" rpy="0 0 0" />
				<geometry>
				  <mesh filename="meshes/finger.dae" />
				</geometry>
				<material name="Blue" />
			 </visual>		
			 <collision>
				<origin xyz="0 0 0" rpy="0 0 0" />
				<geometry>
				  <mesh filename="meshes/finger.dae" />
				</geometry>
				<contact_coefficients kd="1.0" kp="1000.0" mu="0"/>
			 </collision>
		</link>

		<!-- joint between BH_finger_11_link and BH_finger_12_link -->
		<joint name="bh_j12_joint" type="revolute">
			<parent link="bh_finger_11_link"/>
			<child link="bh_finger_12_link"/>
			<origin	xyz="-0.05 0 0.0339"
				rpy="1.5708 0 0" />
			<axis xyz="0 0 -1"/>
			<limit effort="30.0" lower="0.0" upper="2.44" velocity="2.0"/>
			<dynamics damping="100.0" friction="1.0"/>
		</joint>

		
		
		<!-- finger 13 link -->
		<link name="bh_finger_13_link">
		 <inertial>
			<mass value="0.1"/>
			<origin xyz="0 0 0" rpy="0 0 0"/>
			<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
		 </inertial>
		 <visual>
			<origin xyz="0 0 0" rpy="0 0 0" />
			<geometry>
			  <mesh filename="meshes/finger_tip.dae" />
			</geometry>
			<material name="Blue" />
		 </visual>		
		 <collision>
			<origin xyz="0 0 0" rpy="0 0 0" />
			<geometry>
			  <mesh filename="meshes/finger_tip.dae" />
			</geometry>
			<contact_coefficients kd="1.0" kp="1000.0" mu="0"/>
		 </collision>
		</link>

		<!-- joint between BH_finger_12_link and BH_finger_13_link -->
		<joint name="bh_j13_joint" type="revolute">
			<parent link="bh_finger_12_link"/>
			<child link="bh_finger_13_link"/>
			<origin xyz="-0.069936 0.003 0" rpy="0 0 0" />
			<axis xyz="0 0 -1"/>
			<mimic joint="bh_j12_joint" multiplier="0.3442622950819672"/>
			<limit effort="30.0" lower="0.0" upper="0.84" velocity="2.0"/>
			<dynamics damping="100.0" friction="1.0"/>
		</joint>

		
		
		
		<!-- finger 2 -->
		<!-- finger 21 link -->
		<link name="bh_finger_21_link">
			<inertial>
			  <mass value="0.1"/>
			  <origin xyz="-0.046 0 0" rpy="0 0 0"/>
			  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
			</inertial>
			<visual>
			  <origin xyz="0 0 0" rpy="0 0 0" />
			  <geometry>
				 <mesh filename="meshes/knuckle.dae" />
			  </geometry>
			  <material name="Green" />
			</visual>
			<collision>
			  <origin xyz="0 0 0" rpy="0 0 0" />
			  <geometry>
				<mesh filename="meshes/knuckle.dae" />
			  </geometry>
			</collision>
		</link>

		<!-- joint between BH_palm_link and BH_finger_21_link -->
		<joint name="bh_j21_joint" type="revolute">
			<parent link="bh_base_link"/>
			<child link="bh_finger_21_link"/>
			<origin xyz="0.025 0 0.0252" rpy="0 0 1.5708" />
			<axis xyz="0 0 1"/>
			<mimic joint="bh_j11_joint" multiplier="1"/>
			<limit effort="30.0" lower="0" upper="3.1416" velocity="2.0"/>
			<dynamics damping="100.0" friction="1.0"/>
		</joint>

		
		
		<!-- finger 12 link -->
		<link name="bh_finger_22_link">
			 <inertial>
				<mass value="0.1"/>
				<origin xyz="0 0 0" rpy="0 0 0"/>
				<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
			 </inertial>
			 <visual>
				<origin xyz="0 0 0" rpy="0 0 0" />
				<geometry>
				  <mesh filename="meshes/finger.dae" />
				</geometry>
				<material name="Blue" />
			 </visual>		
			 <collision>
				<origin xyz="0 0 0" rpy="0 0 0" />
				<geometry>
				  <mesh filename="meshes/finger.dae" />
				</geometry>
				<contact_coefficients kd="1.0" kp="1000.0" mu="0"/>
			 </collision>
		</link>

		<!-- joint between BH_finger_21_link and BH_finger_22_link -->
		<joint name="bh_j22_joint" type="revolute">
			<parent link="bh_finger_21_link"/>
			<child link="bh_finger_22_link"/>
			<origin	xyz="-0.05 0 0.0339"
				rpy="1.5708 -8.8281E-17 0" />
			<axis xyz="0 0 -1"/>
			<limit effort="30.0" lower="0.0" upper="2.44" velocity="2.0"/>
			<dynamics damping="100.0" friction="1.0"/>
		</joint>

		
		
		<!-- finger 23 link -->
		<link name="bh_finger_23_link">
		 <inertial>
			<mass value="0.1"/>
			<origin xyz="0 0 0" rpy="0 0 0"/>
			<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
		 </inertial>
		 <visual>
			<origin xyz="0 0 0" rpy="0 0 0" />
			<geometry>
			  <mesh filename="meshes/finger_tip.dae" />
			</geometry>
			<material name="Blue" />
		 </visual>		
		 <collision>
			<origin xyz="0 0 0" rpy="0 0 0" />
			<geometry>
			  <mesh filename="meshes/finger_tip.dae" />
			</geometry>
			<contact_coefficients kd="1.0" kp="1000.0" mu="0"/>
		 </collision>
		</link>

		<!-- joint between BH_finger_22_link and BH_finger_23_link -->
		<joint name="bh_j23_joint" type="revolute">
			<parent link="bh_finger_22_link"/>
			<child link="bh_finger_23_link"/>
			<origin xyz="-0.069936 0.003 0" rpy="0 0 0" />
			<axis xyz="0 0 -1"/>
			<mimic joint="bh_j22_joint" multiplier="0.3442622950819672"/>
			<limit effort="30.0" lower="0.0" upper="0.84" velocity="2.0"/>
			<dynamics damping="100.0" friction="1.0"/>
		</joint>

			
		
		<xacro:bh_gazebo name="bh"/>
		
	</robot>
