<?xml version="1.0"?>
<!-- UR5 (CB3) with a Robotiq 2F-85, flattened from the Denavit-Hartenberg table in
     shared/reference/ur5-robotiq-realsense.md. Joint i sits at the frame DH joint i-1 ends in:
     origin = Trans_z(d) Trans_x(a) Rot_x(alpha) of the previous row, then turns about its z.
     Primitive geometry only: the simulator and the 3D view need shapes, not meshes. -->
<robot name="ur5_robotiq_2f85">
  <link name="base_link">
    <visual><geometry><cylinder radius="0.06" length="0.12"/></geometry><material name="m_base_link"><color rgba="0.15 0.35 0.65 1"/></material></visual>
  </link>
  <link name="shoulder_link">
    <visual><geometry><cylinder radius="0.06" length="0.12"/></geometry><material name="m_shoulder_link"><color rgba="0.15 0.35 0.65 1"/></material></visual>
  </link>
  <link name="upper_arm_link">
    <visual><geometry><cylinder radius="0.06" length="0.12"/></geometry><material name="m_upper_arm_link"><color rgba="0.15 0.35 0.65 1"/></material></visual>
  </link>
  <link name="forearm_link">
    <visual><geometry><cylinder radius="0.06" length="0.12"/></geometry><material name="m_forearm_link"><color rgba="0.15 0.35 0.65 1"/></material></visual>
  </link>
  <link name="wrist_1_link">
    <visual><geometry><cylinder radius="0.06" length="0.12"/></geometry><material name="m_wrist_1_link"><color rgba="0.15 0.35 0.65 1"/></material></visual>
  </link>
  <link name="wrist_2_link">
    <visual><geometry><cylinder radius="0.06" length="0.12"/></geometry><material name="m_wrist_2_link"><color rgba="0.15 0.35 0.65 1"/></material></visual>
  </link>
  <link name="wrist_3_link">
    <visual><geometry><cylinder radius="0.06" length="0.12"/></geometry><material name="m_wrist_3_link"><color rgba="0.15 0.35 0.65 1"/></material></visual>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14159"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.570796326794897 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14159"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.14159"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.570796326794897 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.570796326794897 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159"/>
  </joint>
  <link name="tool0"/>
  <joint name="wrist_3_to_tool0" type="fixed"><parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/></joint>
  <link name="robotiq_2f85"><visual><origin xyz="0 0 0.07"/><geometry><box size="0.085 0.04 0.14"/></geometry><material name="m_grip"><color rgba="0.12 0.12 0.12 1"/></material></visual></link>
  <joint name="tool0_to_gripper" type="fixed"><parent link="tool0"/><child link="robotiq_2f85"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <!-- The tool centre point: between the 2F-85 fingertips, 0.15 m out from the flange. -->
  <link name="tcp"/>
  <joint name="gripper_to_tcp" type="fixed"><parent link="robotiq_2f85"/><child link="tcp"/><origin xyz="0 0 0.15" rpy="0 0 0"/></joint>
</robot>
