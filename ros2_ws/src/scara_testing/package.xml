<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>scara_testing</name>
  <version>0.1.0</version>
  <description>What the SCARA suite's tests and benchmarks share: its executables started as processes, a client node over DDS and captures (with their pytest fixtures), two hosts in network namespaces, an offline closed loop, a headless browser.</description>
  <maintainer email="scara-suite@example.org">SCARA suite developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>scara_runtime</exec_depend>
  <exec_depend>scara_dynamics</exec_depend>
  <exec_depend>scara_control</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>scara_description</exec_depend>
  <exec_depend>scara_interfaces</exec_depend>
  <exec_depend>scara_kinematics</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <exec_depend>python3-websockets</exec_depend>
  <exec_depend>python3-pytest</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
