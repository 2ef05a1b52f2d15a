<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>scara_viz</name>
  <version>0.1.0</version>
  <description>Seeing the SCARA: the Meshcat viewer (viewer) and the Foxglove WebSocket bridge (foxglove_bridge).</description>
  <maintainer email="scara-suite@example.org">SCARA suite developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>scara_runtime</exec_depend>
  <exec_depend>scara_description</exec_depend>
  <exec_depend>scara_kinematics</exec_depend>
  <exec_depend>scara_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>python3-meshcat</exec_depend>
  <exec_depend>python3-zmq</exec_depend>
  <exec_depend>python3-foxglove-sdk</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
