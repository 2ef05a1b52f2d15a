cmake_minimum_required(VERSION 3.8)
project(scara_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/JointSolution.msg"
  "msg/JacobianStamped.msg"
  "msg/JointSetpoint.msg"
  "msg/ControllerState.msg"
  "srv/ComputeFK.srv"
  "srv/ComputeIK.srv"
  "srv/ComputeJacobian.srv"
  "srv/ComputeDynamics.srv"
  "srv/StepSimulation.srv"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
