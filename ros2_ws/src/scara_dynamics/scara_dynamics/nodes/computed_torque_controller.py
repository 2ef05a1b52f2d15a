"""computed_torque_controller: closes the loop on joint_states with the computed-torque law.

    ros2 run scara_dynamics computed_torque_controller --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara

On every ``joint_states`` (sensor_msgs/JointState, mapped by name) it computes
tau = M(q) (qdd_d + Kd e' + Kp e) + C(q, qd) qd + g(q) (scara_dynamics.core.control_law)
with the setpoint *at the joint state's stamp* and publishes ``effort_command``
(std_msgs/Float64MultiArray, joint order) and ``controller_state``
(scara_interfaces/ControllerState, stamped with the joint state's stamp).

Setpoints come from ``reference`` (scara_interfaces/JointSetpoint, buffered by
stamp) or from a ``trajectory`` (trajectory_msgs/JointTrajectory, every joint
by name; quintic/cubic/linear splines as ros2_control's joint trajectory
controller; header.stamp zero = start now). A trajectory replaces the one
before and, while loaded, takes precedence over ``reference``; it holds its
last point after its end; an empty trajectory (no points) cancels it.

Watchdog: a joint state or setpoint older than ``watchdog.timeout``, or a
non-finite input, gives the safe output (``watchdog.safe_mode``: gravity = g(q),
zero = no effort) with a throttled warning; tracking resumes by itself when
good data returns. The decisions are core.supervisor's; this node converts messages.

Live parameters (``ros2 param set``, validated, in force from the next joint
state): ``gains.kp``, ``gains.kd``, ``watchdog.timeout``, ``watchdog.safe_mode``.
``backend`` and the robot are read-only.
"""
from __future__ import annotations

import time

from rclpy.node import Node
from scara_interfaces.msg import ControllerState, JointSetpoint
from scara_kinematics.core.checks import InputError, NonFiniteInput
from scara_kinematics.core.joint_state import (JointStateReader, read_setpoint,
                                               read_trajectory_point)
from scara_kinematics.core.stamps import copy_stamp, set_stamp, stamp_ns
from scara_kinematics.runtime.parameters import (LiveSettings, declare_choice, declare_float,
                                                 declare_floats, declare_robot)
from scara_kinematics.runtime.qos import PUBLISH_QOS, STREAM_QOS
from scara_kinematics.runtime.startup import run
from scara_kinematics.runtime.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from ..core.backends import BACKENDS, make_dynamics
from ..core.control_law import SAFE_MODES, ComputedTorqueLaw, critically_damped
from ..core.supervisor import ControllerSettings, ControllerSupervisor, ControlStep
from ..core.trajectory import TrajectoryError

_ZEROS = [0.0] * 4
_FALSES = [False] * 4


class ComputedTorqueController(Node):
    """Thin adapter: messages to arrays, the supervisor core, its steps to messages."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('computed_torque_controller', **options)
        self.description = declare_robot(self)
        backend = declare_choice(self, 'backend', 'closed_form', sorted(BACKENDS),
                                 'dynamics model of the law')
        kp, kd = critically_damped(20.0)
        declare_floats(self, 'gains.kp', kp, 'Kp per joint (1/s^2); default w^2, '
                       'w = 20 rad/s', minimum=0.0, live=True)
        declare_floats(self, 'gains.kd', kd, 'Kd per joint (1/s); default 2 w',
                       minimum=0.0, live=True)
        declare_float(self, 'watchdog.timeout', 0.1,
                      'a joint state or setpoint older than this (s) triggers the safe '
                      'output', *ControllerSettings.TIMEOUT_RANGE, live=True)
        declare_choice(self, 'watchdog.safe_mode', 'gravity', SAFE_MODES,
                       'output while inputs are stale or non-finite', live=True)
        self.settings = LiveSettings(self, ControllerSettings.NAMES,
                                     ControllerSettings.from_values, self.on_settings)
        settings = self.settings.current
        law = ComputedTorqueLaw(make_dynamics(self.description, backend), settings.kp,
                                settings.kd, self.description.effort_limit)
        self.supervisor = ControllerSupervisor(law, self.description, settings)
        self.joint_names = list(self.description.joint_names)
        self.reader = JointStateReader(self.joint_names)
        self.dropped = 0
        self.log = ThrottledLog(self.get_logger())
        self.effort_msg = Float64MultiArray()
        self.state_msg = ControllerState()
        self.state_msg.joint_names = self.joint_names
        self.effort_pub = self.create_publisher(Float64MultiArray, 'effort_command', PUBLISH_QOS)
        self.state_pub = self.create_publisher(ControllerState, 'controller_state', PUBLISH_QOS)
        # setpoints first: the StreamExecutor takes ready messages in this order
        self.create_subscription(JointTrajectory, 'trajectory', self.on_trajectory, STREAM_QOS)
        self.create_subscription(JointSetpoint, 'reference', self.on_setpoint, STREAM_QOS)
        self.create_subscription(JointState, 'joint_states', self.on_state, STREAM_QOS)
        self.watchdog_timer = self.create_timer(settings.timeout / 2.0, self.on_watchdog)
        self.get_logger().info(
            f'computed-torque control ({backend}), Kp {settings.kp.tolist()}, Kd '
            f'{settings.kd.tolist()}, watchdog {settings.timeout * 1e3:g} ms -> '
            f'{settings.safe_mode}')

    def on_settings(self, settings: ControllerSettings) -> None:
        self.supervisor.apply(settings)
        self.watchdog_timer.timer_period_ns = settings.timeout_ns // 2

    # -- inputs ---------------------------------------------------------------------------

    def drop(self, text: str) -> None:
        self.dropped += 1
        self.log.warning('drop', f'{text} ({self.dropped} dropped so far)')

    def on_setpoint(self, msg: JointSetpoint) -> None:
        try:
            q, qd, qdd = read_setpoint(self.reader, msg)
        except NonFiniteInput as error:
            self.supervisor.reference_broken()
            self.drop(f'reference dropped: {error}')
            return
        except InputError as error:
            self.drop(f'reference dropped: {error}')
            return
        self.supervisor.add_setpoint(stamp_ns(msg.header.stamp), q, qd, qdd)

    def on_trajectory(self, msg: JointTrajectory) -> None:
        if not msg.points:
            if self.supervisor.cancel_trajectory():
                self.get_logger().info('empty trajectory: cancelled, back to reference')
            return
        try:
            order = JointStateReader(self.joint_names).order(msg.joint_names)
            count = len(msg.joint_names)
            points = [read_trajectory_point(order, count, p, k)
                      for k, p in enumerate(msg.points)]
            times = [stamp_ns(p.time_from_start) * 1e-9 for p in msg.points]
            spline = self.supervisor.load_trajectory(
                times, points, stamp_ns(msg.header.stamp), self.get_clock().now().nanoseconds)
        except (InputError, TrajectoryError) as error:
            self.drop(f'trajectory refused (the previous one, if any, goes on): {error}')
            return
        self.get_logger().info(f'trajectory of {len(msg.points)} points, {spline.duration:g} s '
                               f'(degree {spline.degree}) loaded')

    def on_state(self, msg: JointState) -> None:
        stamp = stamp_ns(msg.header.stamp)
        try:
            q, qd = self.reader.read(msg.name, msg.position, msg.velocity)
            if qd is None:
                raise InputError('velocity is required')
        except NonFiniteInput as error:
            self.publish(self.supervisor.on_nonfinite_state(stamp, str(error)), msg.header.stamp)
            return
        except InputError as error:
            self.drop(f'joint state dropped: {error}')
            return
        self.publish(self.supervisor.on_state(stamp, q, qd, self.get_clock().now().nanoseconds,
                                              time.monotonic_ns()), msg.header.stamp)

    def on_watchdog(self) -> None:
        step = self.supervisor.watchdog(self.get_clock().now().nanoseconds, time.monotonic_ns())
        if step is not None:
            self.publish(step)

    # -- outputs --------------------------------------------------------------------------

    def publish(self, step: ControlStep, stamp=None) -> None:
        """effort_command and controller_state of one step (stamped with the joint state's
        ``stamp`` when it answers one), and the log line of a change of mode."""
        self.effort_msg.data = step.effort.tolist()
        self.effort_pub.publish(self.effort_msg)
        s = self.state_msg
        if stamp is None:
            set_stamp(s.header.stamp, step.stamp_ns)
        else:
            copy_stamp(s.header.stamp, stamp)
        setpoint, out = step.setpoint, step.output
        s.reference = setpoint.position.tolist()
        s.reference_velocity = setpoint.velocity.tolist()
        s.reference_acceleration = setpoint.acceleration.tolist()
        s.commanded_effort = self.effort_msg.data
        if out is not None:
            s.mode = ControllerState.MODE_TRACKING
            s.error = out.error.tolist()
            s.error_rate = out.error_rate.tolist()
            s.feedforward_effort = out.feedforward.tolist()
            s.feedback_effort = out.feedback.tolist()
            s.saturated = out.saturated.tolist()
            if step.transition is not None:
                self.get_logger().info(f'tracking ({step.reason} is over)')
        else:
            s.mode = ControllerState.MODE_SAFE
            s.error = s.error_rate = s.feedback_effort = _ZEROS
            s.feedforward_effort = self.effort_msg.data
            s.saturated = _FALSES
            text = f'safe output ({self.supervisor.settings.safe_mode}): {step.reason}'
            if step.transition is not None:  # entering: always said, then throttled
                self.log.logger.warning(text)
            else:
                self.log.warning('safe', text)
        self.state_pub.publish(s)


def main(args=None) -> int:
    return run(ComputedTorqueController, args)


if __name__ == '__main__':
    raise SystemExit(main())
