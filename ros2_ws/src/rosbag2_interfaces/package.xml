<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rosbag2_interfaces</name>
  <version>0.26.5</version>
  <description>rosbag2's interface definitions (Jazzy, 0.26.x) with upstream's definitions, for the SCARA suite's bag_player: its services pause, resume, toggle_paused, is_paused, play_next, set_rate, get_rate and seek. Built only where the ROS environment has no rosbag2_interfaces (the pip runtime).</description>
  <maintainer email="scara-suite@example.org">SCARA suite developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
