# control_msgs for the pip runtime, which lacks it: only FollowJointTrajectory and the
# tolerances it holds, with the field definitions of the Jazzy release (control_msgs 5.x,
# ros-controls/control_msgs branch jazzy, copied unchanged: a wire contract), so their
# type hashes are upstream's. scripts/setup.sh builds it only when the ROS environment has
# no control_msgs; on a full install the system's package is used.
cmake_minimum_required(VERSION 3.8)
project(control_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(trajectory_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/JointTolerance.msg"
  "msg/JointComponentTolerance.msg"
  "action/FollowJointTrajectory.action"
  DEPENDENCIES builtin_interfaces std_msgs trajectory_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
