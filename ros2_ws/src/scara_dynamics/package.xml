<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>scara_dynamics</name>
  <version>0.1.0</version>
  <description>SCARA dynamics: the closed-form Euler-Lagrange model and its Pinocchio twin, base parameters and identification, and the torque-driven simulator (dynamics_server, joint_state_simulator).</description>
  <maintainer email="scara-suite@example.org">SCARA suite developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>scara_runtime</exec_depend>
  <exec_depend>scara_description</exec_depend>
  <exec_depend>scara_kinematics</exec_depend>
  <exec_depend>scara_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-sympy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>pinocchio</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
