<?xml version="1.0"?>
<!-- Generated from config/scara.yaml by scripts/generate_urdf.py: do not edit. -->
<robot name="scara">
  <link name="base_link"/>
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
  </link>
  <joint name="tool0_joint" type="fixed">
    <parent link="link4"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
