"""Conversions between core results and ROS messages (no logic besides copying)."""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped


def fill_pose_stamped(msg: PoseStamped, position, quaternion, frame_id: str, stamp) -> None:
    """Write a pose (m; quaternion x, y, z, w) in ``frame_id`` at ``stamp`` into an existing
    PoseStamped: building geometry_msgs objects costs ~10 us each in Python, the largest
    part of a compute_fk answer."""
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp.sec, stamp.nanosec
    point, orientation = msg.pose.position, msg.pose.orientation
    point.x, point.y, point.z = (float(v) for v in position)
    orientation.x, orientation.y, orientation.z, orientation.w = (float(v) for v in quaternion)
