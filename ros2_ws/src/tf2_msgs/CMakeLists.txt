# tf2_msgs for the pip runtime, which lacks it: only TFMessage, with the field definition
# of ros2/geometry2's Jazzy release (a wire contract), so its type hash is upstream's.
# scripts/setup.sh builds it only when the ROS environment has no tf2_msgs; on a full
# install the system's package is used.
cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
