<?xml version="1.0"?>
<!-- Generated from config/scara.yaml by scripts/generate_urdf.py: do not edit. -->
<robot name="scara">
  <material name="rail"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="carriage"><color rgba="0.2 0.35 0.75 1"/></material>
  <material name="upper_arm"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="forearm"><color rgba="0.25 0.65 0.35 1"/></material>
  <material name="quill"><color rgba="0.85 0.85 0.88 1"/></material>
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.6"/></geometry>
      <material name="rail"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.6"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="prismatic">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="200.0" velocity="1.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="carriage"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="50.0" velocity="3.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0.2577" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0018" ixy="0" ixz="0" iyy="0.0409" iyz="0" izz="0.0409"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.12885" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.2577"/></geometry>
      <material name="upper_arm"/>
    </visual>
    <visual>
      <origin xyz="0.2 0 0.2577" rpy="0 0 0"/>
      <geometry><box size="0.4 0.05 0.05"/></geometry>
      <material name="upper_arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.12885" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.2577"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.2 0 0.2577" rpy="0 0 0"/>
      <geometry><box size="0.4 0.05 0.05"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4 0 0.2577" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="30.0" velocity="4.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.000833" ixy="0" ixz="0" iyy="0.010833" iyz="0" izz="0.010833"/>
    </inertial>
    <visual>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.04000000000000001 0.04000000000000001"/></geometry>
      <material name="forearm"/>
    </visual>
    <collision>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.04000000000000001 0.04000000000000001"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="prismatic">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.2" effort="100.0" velocity="0.5"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001679" ixy="0" ixz="0" iyy="0.001679" iyz="0" izz="2.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0125" length="0.25"/></geometry>
      <material name="quill"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0125" length="0.25"/></geometry>
    </collision>
  </link>
  <joint name="tool0_joint" type="fixed">
    <parent link="link4"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
