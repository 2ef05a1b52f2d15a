<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>scara_dynamics</name>
  <version>0.1.0</version>
  <description>PRRP SCARA dynamics: closed-form Euler-Lagrange model, Pinocchio twin, simulator and computed-torque control over ROS 2.</description>
  <maintainer email="scara-suite@example.org">SCARA suite developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>scara_runtime</exec_depend>
  <exec_depend>scara_kinematics</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>scara_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <exec_depend>python3-meshcat</exec_depend>
  <exec_depend>python3-zmq</exec_depend>
  <exec_depend>python3-foxglove-sdk</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <!-- launch/scara.launch.py, on full installs -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
