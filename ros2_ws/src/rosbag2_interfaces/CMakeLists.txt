# rosbag2_interfaces for the pip runtime, which lacks it: the services and messages of
# rosbag2's Jazzy release (ros2/rosbag2, branch jazzy, 0.26.x), the definition files
# copied unchanged (a wire contract), so that their type hashes are upstream's and
# rosbag2's own clients can drive the suite's bag_player. scripts/setup.sh builds it only
# when the ROS environment has no rosbag2_interfaces; on a full install the system's
# package is used.
cmake_minimum_required(VERSION 3.8)
project(rosbag2_interfaces)

find_package(ament_cmake REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ReadSplitEvent.msg"
  "msg/WriteSplitEvent.msg"
  "srv/Burst.srv"
  "srv/GetRate.srv"
  "srv/IsPaused.srv"
  "srv/Pause.srv"
  "srv/Play.srv"
  "srv/PlayNext.srv"
  "srv/Resume.srv"
  "srv/Seek.srv"
  "srv/SetRate.srv"
  "srv/Snapshot.srv"
  "srv/SplitBagfile.srv"
  "srv/Stop.srv"
  "srv/TogglePaused.srv"
  DEPENDENCIES builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
