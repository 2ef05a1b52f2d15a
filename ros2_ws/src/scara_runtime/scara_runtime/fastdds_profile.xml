<?xml version="1.0" encoding="UTF-8" ?>
<!-- The suite's Fast DDS profile (runtime/middleware.py says why and when it is used).
     Only the writers' NACK suppression: every QoS a node asks for through ROS
     (reliability, durability, history, depth) is still applied by rmw_fastrtps. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="scara_suite_writer" is_default_profile="true">
    <times>
      <nackSupressionDuration>
        <sec>0</sec>
        <nanosec>10000000</nanosec>
      </nackSupressionDuration>
    </times>
  </data_writer>
</profiles>
