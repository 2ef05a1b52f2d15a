"""state_publisher: the arm as a larger ROS stack sees it (robot_state_publisher's role).

    ros2 run scara_description state_publisher --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara

Subscribes ``joint_states`` (mapped by name). At ``publish_frequency`` (20 Hz, as
robot_state_publisher; on the ROS clock under ``use_sim_time``) it publishes ``/tf``
(tf2_msgs/TFMessage: one TransformStamped per moving joint, parent and child named as
the URDF links, stamped with the newest joint state's stamp; nothing when no new state
came).
Once at start: ``/tf_static`` (the tool's fixed joint; transient-local) and
``robot_description`` (std_msgs/String, the URDF generated from the robot;
reliable, transient-local, depth 1, so a late subscriber still gets it), which is
also its read-only parameter. ``frame_prefix`` is put before every frame name;
``base.parent_frame`` (with ``base.xyz``, ``base.rpy``) adds the base's place in that frame
to ``/tf_static``, as an arm of a cell stands in its world.
Every parameter is read-only. The transforms are core.robot_tree's.
Managed (scara_runtime.lifecycle; ``autostart`` true: configured and active at once):
``/tf_static`` and ``robot_description`` are published on activation, ``/tf`` only
while active.
"""
from __future__ import annotations

from geometry_msgs.msg import TransformStamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from scara_runtime.messages.checks import InputError
from scara_runtime.messages.joint_state import JointStateReader
from scara_runtime.diagnostics import Diagnostics
from scara_runtime.input_wait import say_what_is_missing
from scara_runtime.lifecycle import ManagedNode
from scara_runtime.messages.stamps import set_stamp, stamp_ns
from scara_runtime.parameters import declare
from scara_runtime.qos import STREAM_QOS
from scara_runtime.startup import StartupError, run
from scara_runtime.stream_executor import add_schedule
from scara_runtime.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from ..core.parameters import STATE_PUBLISHER
from ..core.robot_tree import joint_transform, tree_joints
from ..core.rotations import rpy_quaternion
from ..core.urdf import urdf_text
from ..robot_parameters import declare_robot

#: /tf as tf2_ros' TransformBroadcaster offers it; /tf_static and robot_description as
#: its StaticTransformBroadcaster and robot_state_publisher do.
TF_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _transform(joint, value: float, prefix: str) -> TransformStamped:
    msg = TransformStamped()
    msg.header.frame_id = prefix + joint.parent
    msg.child_frame_id = prefix + joint.child
    translation, quaternion = joint_transform(joint, value)
    t, r = msg.transform.translation, msg.transform.rotation
    t.x, t.y, t.z = (float(v) for v in translation)
    r.x, r.y, r.z, r.w = quaternion
    return msg


class StatePublisher(ManagedNode):
    """Thin adapter: joint states in, the robot tree's transforms out on /tf."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('state_publisher', **options)
        self.description = declare_robot(self)
        rate = declare(self, STATE_PUBLISHER['publish_frequency'])
        self.prefix = declare(self, STATE_PUBLISHER['frame_prefix'])
        urdf = urdf_text(self.description)
        given = declare(self, STATE_PUBLISHER['robot_description'], urdf)
        if given != urdf:
            raise StartupError('robot_description: it is generated from the robot.* '
                               'parameters; do not set it', 'robot_description',
                               self.get_fully_qualified_name())
        joints = tree_joints(self.description)
        self.moving = [j for j in joints if j.index is not None]
        self.reader = JointStateReader(self.description.joint_names)
        self.latest = None  # (stamp ns, q) of the newest joint state (messages are reused)
        self.published_stamp = None
        self.dropped = 0
        self.log = ThrottledLog(self.get_logger())
        self.tf_pub = self.create_publisher(TFMessage, '/tf', TF_QOS)
        self.static_pub = self.create_publisher(TFMessage, '/tf_static', LATCHED_QOS)
        self.static = TFMessage(transforms=[_transform(j, 0.0, self.prefix) for j in joints
                                            if j.index is None] + self._base())
        self.description_pub = self.create_publisher(String, 'robot_description', LATCHED_QOS)
        self.urdf = String(data=urdf)
        self.create_subscription(JointState, 'joint_states', self.on_state,
                                 STREAM_QOS).values_callback = self.on_state_values
        say_what_is_missing(self, ['joint_states'])
        # a timer on the loop's thread: an rclpy timer would wake the executor's wait thread
        # 20 times a second, and each wake waits on every entity of the process (a cell's)
        add_schedule(self, int(round(1e9 / rate)), lambda k: self.on_timer(), catch_up=False)
        self.get_logger().info(f'/tf at {rate:g} Hz from joint_states; robot_description '
                               f'({len(urdf)} characters) and /tf_static latched')
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add('lifecycle', self.lifecycle_check)
        self.start()

    def _base(self) -> list[TransformStamped]:
        """base.parent_frame -> the prefixed base frame, when a parent is given (an arm
        of a cell placed in its world)."""
        parent = declare(self, STATE_PUBLISHER['base.parent_frame'])
        xyz = declare(self, STATE_PUBLISHER['base.xyz'])
        rpy = declare(self, STATE_PUBLISHER['base.rpy'])
        if not parent:
            return []
        msg = TransformStamped()
        msg.header.frame_id = parent
        msg.child_frame_id = self.prefix + self.description.base_frame
        t, r = msg.transform.translation, msg.transform.rotation
        t.x, t.y, t.z = (float(v) for v in xyz)
        r.x, r.y, r.z, r.w = rpy_quaternion(*(float(v) for v in rpy))
        return [msg]

    def activate_node(self) -> None:
        self.static_pub.publish(self.static)
        self.description_pub.publish(self.urdf)

    def on_state(self, msg: JointState) -> None:
        self.take_state(stamp_ns(msg.header.stamp),
                        lambda: self.reader.read(msg.name, msg.position)[0])

    def on_state_values(self, stamp: int, names: tuple, q, qd, effort) -> None:
        """A hosted simulator's joint state, as arrays (runtime.intra_process)."""
        self.take_state(stamp, lambda: self.reader.read_values(names, (q,), ('position',))[0])

    def take_state(self, stamp: int, read) -> None:
        try:
            q = read()
        except InputError as error:
            self.dropped += 1
            self.log.warning('drop', f'joint state dropped ({self.dropped} so far): {error}')
            return
        self.latest = (stamp, q)

    def on_timer(self) -> None:
        if not self.active or self.latest is None or self.latest[0] == self.published_stamp:
            return
        stamp, q = self.latest
        transforms = [_transform(j, float(q[j.index]), self.prefix) for j in self.moving]
        for transform in transforms:
            set_stamp(transform.header.stamp, stamp)
        self.tf_pub.publish(TFMessage(transforms=transforms))
        self.published_stamp = stamp


def main(args=None) -> int:
    return run(StatePublisher, args)


if __name__ == '__main__':
    raise SystemExit(main())
