"""Conversions between core results and ROS messages (no logic besides copying)."""
from __future__ import annotations

from geometry_msgs.msg import Pose as PoseMsg
from geometry_msgs.msg import PoseStamped


def pose_msg(position, quaternion) -> PoseMsg:
    """geometry_msgs/Pose from a position (m) and a quaternion (x, y, z, w)."""
    msg = PoseMsg()
    msg.position.x, msg.position.y, msg.position.z = (float(v) for v in position)
    (msg.orientation.x, msg.orientation.y,
     msg.orientation.z, msg.orientation.w) = (float(v) for v in quaternion)
    return msg


def pose_stamped(position, quaternion, frame_id: str, stamp) -> PoseStamped:
    """geometry_msgs/PoseStamped in ``frame_id`` at ``stamp``."""
    msg = PoseStamped()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    msg.pose = pose_msg(position, quaternion)
    return msg
