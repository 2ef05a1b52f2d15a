<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>scara_bringup</name>
  <version>0.1.0</version>
  <description>Bringing the SCARA suite up: the table of its nodes, scara_container (several nodes in one process), and launch/scara.launch.py for full installs.</description>
  <maintainer email="scara-suite@example.org">SCARA suite developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>scara_runtime</exec_depend>
  <exec_depend>scara_description</exec_depend>
  <exec_depend>scara_kinematics</exec_depend>
  <exec_depend>scara_dynamics</exec_depend>
  <exec_depend>scara_control</exec_depend>
  <exec_depend>scara_viz</exec_depend>
  <!-- launch/scara.launch.py, on full installs -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
