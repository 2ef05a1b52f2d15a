"""computed_torque_controller: closes the loop on joint_states with the computed-torque law.

    ros2 run scara_dynamics computed_torque_controller --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara

On every ``joint_states`` (sensor_msgs/JointState, mapped by name) it computes
tau = M(q) (qdd_d + Kd e' + Kp e) + C(q, qd) qd + g(q) (scara_dynamics.control_law)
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
good data returns.
"""
from __future__ import annotations

import time

import numpy as np
from rclpy.node import Node
from scara_interfaces.msg import ControllerState, JointSetpoint
from scara_kinematics.checks import InputError, NonFiniteInput
from scara_kinematics.joint_state import JointStateReader
from scara_kinematics.node_support import (PUBLISH_QOS, STREAM_QOS, declare_choice, declare_float,
                                           declare_floats, declare_robot, run, set_stamp,
                                           stamp_ns)
from scara_kinematics.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from .backends import BACKENDS, make_dynamics
from .control_law import SAFE_MODES, ComputedTorqueLaw, critically_damped
from .conversions import read_setpoint, read_trajectory_point
from .setpoints import SetpointBuffer
from .trajectory import JointTrajectorySpline, TrajectoryError

_ZERO = np.zeros(4)


class ComputedTorqueController(Node):
    """Thin adapter: messages to arrays, the control-law core, arrays to messages."""

    def __init__(self) -> None:
        super().__init__('computed_torque_controller')
        self.description = declare_robot(self)
        backend = declare_choice(self, 'backend', 'closed_form', sorted(BACKENDS),
                                 'dynamics model of the law')
        kp, kd = critically_damped(20.0)
        kp = declare_floats(self, 'gains.kp', kp, 'Kp per joint (1/s^2); default w^2, '
                            'w = 20 rad/s', minimum=0.0)
        kd = declare_floats(self, 'gains.kd', kd, 'Kd per joint (1/s); default 2 w',
                            minimum=0.0)
        self.timeout = declare_float(
            self, 'watchdog.timeout', 0.1,
            'a joint state or setpoint older than this (s) triggers the safe output',
            1e-3, 3600.0)
        self.safe_mode = declare_choice(self, 'watchdog.safe_mode', 'gravity', SAFE_MODES,
                                        'output while inputs are stale or non-finite')
        self.law = ComputedTorqueLaw(make_dynamics(self.description, backend), kp, kd,
                                     self.description.effort_limit)
        self.joint_names = list(self.description.joint_names)
        self.reader = JointStateReader(self.joint_names)
        self.setpoints = SetpointBuffer()
        self.trajectory = None  # (JointTrajectorySpline, start ns)
        self.last_q = None
        self.last_state_monotonic = None
        self.safe_reason = 'waiting for a setpoint'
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
        self.create_timer(self.timeout / 2.0, self.on_watchdog)
        self.get_logger().info(
            f'computed-torque control ({backend}), Kp {kp}, Kd {kd}, watchdog '
            f'{self.timeout * 1e3:g} ms -> {self.safe_mode}')

    # -- inputs ---------------------------------------------------------------------------

    def drop(self, text: str) -> None:
        self.dropped += 1
        self.log.warning('drop', f'{text} ({self.dropped} dropped so far)')

    def on_setpoint(self, msg: JointSetpoint) -> None:
        try:
            q, qd, qdd = read_setpoint(self.reader, msg)
        except NonFiniteInput as error:
            self.setpoints.clear()  # the stream is bad: no setpoint until it is good again
            self.drop(f'reference dropped: {error}')
            return
        except InputError as error:
            self.drop(f'reference dropped: {error}')
            return
        self.setpoints.add(stamp_ns(msg.header.stamp), q, qd, qdd)

    def on_trajectory(self, msg: JointTrajectory) -> None:
        if not msg.points:
            if self.trajectory is not None:
                self.get_logger().info('empty trajectory: cancelled, back to reference')
            self.trajectory = None
            return
        try:
            spline, start = self.load_trajectory(msg)
        except (InputError, TrajectoryError) as error:
            self.drop(f'trajectory refused (the previous one, if any, goes on): {error}')
            return
        self.trajectory = (spline, start)
        self.get_logger().info(f'trajectory of {len(msg.points)} points, {spline.duration:g} s '
                               f'(degree {spline.degree}) loaded')

    def load_trajectory(self, msg: JointTrajectory):
        order = JointStateReader(self.joint_names).order(msg.joint_names)
        count = len(msg.joint_names)
        points = [read_trajectory_point(order, count, p, k) for k, p in enumerate(msg.points)]
        positions = np.array([p[0] for p in points])
        lower, upper = self.description.lower, self.description.upper
        outside = np.argwhere((positions < lower - 1e-9) | (positions > upper + 1e-9))
        if len(outside):
            k, j = outside[0]
            raise TrajectoryError(f'points[{k}] {self.joint_names[j]} = {positions[k, j]:.6g} '
                                  f'outside the limits [{lower[j]:g}, {upper[j]:g}]')
        for column, what in ((1, 'velocities'), (2, 'accelerations')):
            given = [p[column] is not None for p in points]
            if any(given) and not all(given):
                raise TrajectoryError(f'{what} given for some points only')
        velocities = None if points[0][1] is None else np.array([p[1] for p in points])
        accelerations = None if points[0][2] is None else np.array([p[2] for p in points])
        times = [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points]
        now = self.get_clock().now().nanoseconds
        start = stamp_ns(msg.header.stamp) or now
        current = self.setpoint_at(now)
        if current is None:
            q = self.last_q if self.last_q is not None else self.description.initial_positions
            current = (q, _ZERO, _ZERO)
        spline = JointTrajectorySpline(times, positions, velocities, accelerations,
                                       start=current)
        return spline, start

    def setpoint_at(self, stamp: int):
        """(q_d, qd_d, qdd_d) at ``stamp`` ns, or None when there is no fresh setpoint."""
        if self.trajectory is not None:
            spline, start = self.trajectory
            return spline.sample((stamp - start) * 1e-9)
        found = self.setpoints.at(stamp)
        if found is None or found[1] > self.timeout:
            return None
        return found[0]

    # -- the control step -----------------------------------------------------------------

    def on_state(self, msg: JointState) -> None:
        try:
            q, qd = self.reader.read(msg.name, msg.position, msg.velocity)
            if qd is None:
                raise InputError('velocity is required')
        except NonFiniteInput as error:
            self.go_safe(self.last_q, msg.header.stamp, f'non-finite joint state: {error}')
            return
        except InputError as error:
            self.drop(f'joint state dropped: {error}')
            return
        self.last_q = q
        self.last_state_monotonic = time.monotonic()
        stamp = stamp_ns(msg.header.stamp)
        age = (self.get_clock().now().nanoseconds - stamp) * 1e-9
        if age > self.timeout:
            self.go_safe(q, msg.header.stamp, f'joint state is {age * 1e3:.1f} ms old')
            return
        setpoint = self.setpoint_at(stamp)
        if setpoint is None:
            newest = self.setpoints.newest_stamp()
            reason = ('no setpoint received yet' if newest is None else
                      f'setpoint is {(stamp - newest) * 1e-6:.1f} ms old')
            self.go_safe(q, msg.header.stamp, reason)
            return
        out = self.law.compute(q, qd, *setpoint)
        self.effort_msg.data = out.commanded.tolist()
        self.effort_pub.publish(self.effort_msg)
        if self.safe_reason is not None:
            self.get_logger().info(f'tracking ({self.safe_reason} is over)')
            self.safe_reason = None
        s = self.state_msg
        s.header.stamp = msg.header.stamp
        s.mode = ControllerState.MODE_TRACKING
        s.reference = setpoint[0].tolist()
        s.reference_velocity = setpoint[1].tolist()
        s.reference_acceleration = setpoint[2].tolist()
        s.error = out.error.tolist()
        s.error_rate = out.error_rate.tolist()
        s.feedforward_effort = out.feedforward.tolist()
        s.feedback_effort = out.feedback.tolist()
        s.commanded_effort = self.effort_msg.data
        s.saturated = out.saturated.tolist()
        self.state_pub.publish(s)

    def go_safe(self, q, stamp, reason: str) -> None:
        """Publish the safe output (g(q) or zero) and say why, throttled."""
        if self.safe_reason is None:  # entering: always said, then throttled
            self.log.logger.warning(f'safe output ({self.safe_mode}): {reason}')
        else:
            self.log.warning('safe', f'safe output ({self.safe_mode}): {reason}')
        self.safe_reason = reason
        effort = self.law.safe_effort(q, self.safe_mode)
        self.effort_msg.data = effort.tolist()
        self.effort_pub.publish(self.effort_msg)
        s = self.state_msg
        if isinstance(stamp, int):
            set_stamp(s.header.stamp, stamp)
        else:
            s.header.stamp = stamp
        s.mode = ControllerState.MODE_SAFE
        position = (q if q is not None else self.description.initial_positions).tolist()
        s.reference, s.reference_velocity, s.reference_acceleration = position, [0.0] * 4, \
            [0.0] * 4
        s.error = s.error_rate = s.feedback_effort = [0.0] * 4
        s.feedforward_effort = s.commanded_effort = self.effort_msg.data
        s.saturated = [False] * 4
        self.state_pub.publish(s)

    def on_watchdog(self) -> None:
        if self.last_state_monotonic is None:
            return  # never had a joint state: nothing to hold yet
        silence = time.monotonic() - self.last_state_monotonic
        if silence > self.timeout:
            self.go_safe(self.last_q, self.get_clock().now().nanoseconds,
                         f'no joint state for {silence * 1e3:.0f} ms')


def main(args=None) -> int:
    return run(ComputedTorqueController, args, executor='stream')


if __name__ == '__main__':
    raise SystemExit(main())
