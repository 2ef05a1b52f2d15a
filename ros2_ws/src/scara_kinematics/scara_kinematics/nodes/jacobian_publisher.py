"""jacobian_publisher: the tool Jacobian of every joint state.

Subscribes ``joint_states`` (sensor_msgs/JointState), publishes ``jacobian``
(scara_interfaces/JacobianStamped) with the input's stamp. Joints are mapped by
name; ``data_dot`` (dJ/dt) is filled when the state carries velocities. A
malformed state is dropped with a throttled warning. On /diagnostics
(``jacobian_publisher: jacobian``, each ``diagnostics.period``): the joint states
received, dropped and answered in the period and the time per answer (WARN when a
state was dropped, or none came).
"""
from __future__ import annotations

import time

from rclpy.node import Node
from scara_description.robot_parameters import declare_robot
from scara_interfaces.msg import JacobianStamped
from scara_runtime.diagnostics import Diagnostics, InputStats
from scara_runtime.input_wait import say_what_is_missing
from scara_runtime.messages.checks import InputError
from scara_runtime.messages.joint_state import JointStateReader
from scara_runtime.parameters import LiveSettings, declare
from scara_runtime.qos import PUBLISH_QOS, STREAM_QOS
from scara_runtime.startup import run
from scara_runtime.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState

from ..core.jacobian import jacobian, jacobian_dot, manipulability, near_singular
from ..core.model import kinematic_model
from ..core.parameters import JACOBIAN_PUBLISHER


class JacobianPublisher(Node):
    """Thin adapter: JointState to arrays, the Jacobian core, arrays to JacobianStamped."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('jacobian_publisher', **options)
        self.description = declare_robot(self)
        self.model = kinematic_model(self.description)
        declare(self, JACOBIAN_PUBLISHER['singularity_threshold'])
        self.threshold = LiveSettings(self, ('singularity_threshold',),
                                      lambda values: values['singularity_threshold'])
        self.reader = JointStateReader(self.description.joint_names)
        self.joint_names = list(self.description.joint_names)  # built once, not per message
        self.publisher = self.create_publisher(JacobianStamped, 'jacobian', PUBLISH_QOS)
        self.create_subscription(JointState, 'joint_states', self.on_state, STREAM_QOS)
        say_what_is_missing(self, ['joint_states'])
        self.log = ThrottledLog(self.get_logger())
        self.stats = InputStats('joint states', 'Jacobians published')
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add('jacobian', self.stats.check)

    def on_state(self, state: JointState) -> None:
        began = time.perf_counter_ns()
        stats = self.stats
        stats.receive()
        try:
            q, qd = self.reader.read(state.name, state.position, state.velocity)
        except InputError as error:
            stats.drop(str(error))
            self.log.warning('drop', f'joint state dropped ({stats.dropped_total} so far): '
                             f'{error}')
            return
        out = JacobianStamped()
        out.header.stamp = state.header.stamp
        out.header.frame_id = self.description.base_frame
        out.joint_names = self.joint_names
        out.rows, out.cols = 6, 4
        out.data = jacobian(self.model, q).reshape(-1).tolist()
        if qd is not None:
            out.data_dot = jacobian_dot(self.model, q, qd).reshape(-1).tolist()
        out.manipulability = manipulability(self.model, q)
        out.near_singular = near_singular(self.model, q, self.threshold.current)
        self.publisher.publish(out)
        stats.publish(time.perf_counter_ns() - began)


def main(args=None) -> int:
    return run(JacobianPublisher, args, executor='stream')


if __name__ == '__main__':
    raise SystemExit(main())
