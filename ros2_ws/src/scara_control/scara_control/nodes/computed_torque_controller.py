"""computed_torque_controller: closes the loop on joint_states with the computed-torque law.

    ros2 run scara_control computed_torque_controller --ros-args \
        --params-file config/scara.yaml -r __ns:=/scara

On every ``joint_states`` (sensor_msgs/JointState, mapped by name) it computes
tau = M(q) (qdd_d + Kd e' + Kp e) + C(q, qd) qd + g(q) (scara_control.core.control_law)
with the setpoint *at the joint state's stamp* and publishes ``effort_command``
(std_msgs/Float64MultiArray, joint order) and ``controller_state``
(scara_interfaces/ControllerState, stamped with the joint state's stamp).

Setpoints come from ``reference`` (scara_interfaces/JointSetpoint, buffered by
stamp) or from a ``trajectory`` (trajectory_msgs/JointTrajectory, every joint
by name; quintic/cubic/linear splines as ros2_control's joint trajectory
controller; header.stamp zero = start now). A trajectory replaces the one
before and, while loaded, takes precedence over ``reference``; it holds its
last point after its end; an empty trajectory (no points) cancels it.

A backlog of joint states (the controller stalled: a busy machine) is not worked
through: of those waiting together, the ones older than the newest by more than
``stale_after`` (5 ms: five periods at 1 kHz; the scheduler's usual jitter is
answered) are skipped, counted on /diagnostics and in a throttled
warning; the answers are to the arm as it is now.

Watchdog: a joint state or setpoint older than ``watchdog.timeout``, or a
non-finite input, gives the safe output (``watchdog.safe_mode``: gravity = g(q),
zero = no effort), said when it starts, and when tracking resumes by itself as good
data returns (throttled: at most once every 2 s each; /diagnostics counts the rest).
The decisions are core.supervisor's; this node converts messages.

Action ``~/follow_joint_trajectory`` (control_msgs/action/FollowJointTrajectory,
so /scara/computed_torque_controller/follow_joint_trajectory), as ros2_controllers'
joint trajectory controller serves it: nodes.follow_joint_trajectory.

The decisions are the core's: core.supervisor (the law, the watchdog, setpoints and
trajectories), core.backlog (which of the waiting joint states are answered) and
core.lockstep_gate (in lockstep, which joint state waits for its setpoint, and for how
long).

Managed (scara_runtime.lifecycle; ``autostart`` true: configured and active at once).
Unconfigured, it answers nothing. Inactive, it holds the arm where it was deactivated
(that position at rest, gravity compensated: the law on a one-point setpoint; or where
it first sees the arm), refuses goals and ignores ``trajectory``; deactivation aborts
the active goal and drops a loaded trajectory. Activated, it starts from where the arm
is: it holds that position until the reference comes within ``activation.tolerance``
(per joint) of it, or a trajectory or goal arrives, so no effort steps.

Live parameters (``ros2 param set``, validated, in force from the next joint
state, or the next goal for the constraints): ``gains.kp``, ``gains.kd``,
``watchdog.timeout``, ``watchdog.safe_mode``, ``constraints.*``,
``goal_stamp_tolerance``. ``backend``, ``action_monitor_rate`` and the robot are
read-only.
"""
from __future__ import annotations

import time

import numpy as np
from rclpy.clock import Clock, ClockType, JumpThreshold
from rclpy.duration import Duration
from scara_description.robot_parameters import declare_robot
from scara_dynamics.core.backends import make_dynamics
from scara_interfaces.msg import ControllerState, JointSetpoint
from scara_runtime import rclpy_adapter as rcl
from scara_runtime.diagnostics import Diagnostics
from scara_runtime.input_wait import say_what_is_missing
from scara_runtime.intra_process import listened, publish_values
from scara_runtime.lifecycle import ManagedNode
from scara_runtime.messages.checks import InputError, NonFiniteInput
from scara_runtime.messages.joint_state import (JointStateReader, read_setpoint,
                                                read_trajectory_point)
from scara_runtime.messages.stamps import set_stamp, stamp_ns
from scara_runtime.parameters import LiveSettings, declare
from scara_runtime.qos import ANSWERED_QOS, PUBLISH_QOS, STREAM_QOS
from scara_runtime.startup import run
from scara_runtime.stream_executor import add_schedule, ros_clock_ns, steady_clock_ns
from scara_runtime.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from ..core.backlog import fresh
from ..core.control_law import ComputedTorqueLaw
from ..core.lockstep_gate import LockstepGate
from ..core.parameters import CONTROLLER
from ..core.supervisor import ControllerSettings, ControllerSupervisor, ControlStep
from ..core.trajectory import TrajectoryError
from .controller_health import ControllerHealth
from .follow_joint_trajectory import FollowJointTrajectoryAction

_ZEROS = [0.0] * 4
_FALSES = [False] * 4
#: The fields a hosted publisher's values stand for (the messages' names, for the errors).
SETPOINT_FIELDS = ('position', 'velocity', 'acceleration')
STATE_FIELDS = ('position', 'velocity')


class ComputedTorqueController(ManagedNode):
    """Thin adapter: messages to arrays, the supervisor core, its steps to messages."""

    def __init__(self, **options) -> None:  # options: rclpy Node's (context, ...)
        super().__init__('computed_torque_controller', **options)
        self.description = declare_robot(self)
        backend = declare(self, CONTROLLER['backend'])
        for name in ControllerSettings.NAMES:
            declare(self, CONTROLLER[name])
        self.settings = LiveSettings(self, ControllerSettings.NAMES,
                                     ControllerSettings.from_values, self.on_settings)
        settings = self.settings.current
        law = ComputedTorqueLaw(make_dynamics(self.description, backend), settings.kp,
                                settings.kd, self.description.effort_limit)
        self.supervisor = ControllerSupervisor(law, self.description, settings)
        self.supervisor.inactive = True  # until activated
        self.activation_tolerance = declare(self, CONTROLLER['activation.tolerance'])
        self.joint_names = list(self.description.joint_names)
        # the node clock's own reading (ROS time when use_sim_time): Clock.now() wraps it in
        # a Time object, a few us of every joint state
        self._clock_now = rcl.clock_reader(self.get_clock())
        self._steady_ns = steady_clock_ns(self)  # what the watchdog's silence counts on
        # a clock that goes back (a restarted simulation, a second /clock): start afresh
        self._jump = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=None, min_backward=Duration(nanoseconds=-1),
                          on_clock_change=False), post_callback=self.on_clock_jump)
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
        self.create_subscription(JointSetpoint, 'reference', self.on_setpoint,
                                 STREAM_QOS).values_callback = self.on_setpoint_values
        # counted on the graph: hosted in a container, the subscription's own handle is
        # gone (runtime.intra_process feeds it in-process)
        self.reference_topic = self.resolve_topic_name('reference')
        self.state_sub = self.create_subscription(JointState, 'joint_states', self.on_state,
                                                  ANSWERED_QOS)
        self.state_sub.batch_callback = self.on_states  # (runtime.stream_executor)
        self.state_sub.values_callback = self.on_state_values  # (runtime.intra_process)
        self.stale_ns = int(declare(self, CONTROLLER['stale_after']) * 1e9)
        say_what_is_missing(self, ['joint_states', 'reference'])
        # a timer on the loop's thread (an rclpy timer's wakes cost a cell's every entity)
        self.watchdog = add_schedule(self, settings.timeout_ns // 2,
                                     lambda k: self.on_watchdog(), catch_up=False)
        self.lockstep = declare(self, CONTROLLER['lockstep'])
        self.gate = LockstepGate(time.monotonic_ns)  # lockstep: a state waits for its setpoint
        self.pending_timer = None
        if self.lockstep:  # looked at as often as the watchdog: its waits are of that order
            self.pending_timer = self.create_timer(
                settings.timeout / 2.0, self.on_pending,
                clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.action = FollowJointTrajectoryAction(self)
        self.get_logger().info(
            f'computed-torque control ({backend}), Kp {settings.kp.tolist()}, Kd '
            f'{settings.kd.tolist()}, watchdog {settings.timeout * 1e3:g} ms -> '
            f'{settings.safe_mode}')
        self.diagnostics = Diagnostics(self)
        self.health = ControllerHealth(self.joint_names, ros_clock_ns(self))
        self.diagnostics.add('loop', lambda: self.health.check(self.setpoint_source()))
        self.diagnostics.add('lifecycle', self.lifecycle_check)
        self.start()

    # -- lifecycle (scara_runtime.lifecycle) ----------------------------------------------

    def activate_node(self) -> None:
        self.supervisor.activate(self.activation_tolerance, self.get_clock().now().nanoseconds)
        if self.supervisor.awaiting is not None:
            self.get_logger().info(
                'active: holding q = '
                f'{np.round(self.supervisor.awaiting[1], 4).tolist()} until the reference '
                f'comes within {self.activation_tolerance} or a trajectory arrives')

    def deactivate_node(self) -> None:
        self.action.preempt('aborted: the controller was deactivated')
        self.supervisor.deactivate(self.get_clock().now().nanoseconds)
        q = self.supervisor.last_q
        self.get_logger().info('inactive: holding ' + (
            f'q = {np.round(q, 4).tolist()}' if q is not None else 'the first position seen'))

    def setpoint_source(self) -> str:
        """Which setpoint the answers follow now (for /diagnostics)."""
        sup = self.supervisor
        if not self.configured:
            return 'none (unconfigured)'
        if sup.inactive:
            return 'hold (inactive)'
        if sup.awaiting is not None:
            return 'hold (activated: until the reference is near)'
        if self.action.active_goal is not None:
            return 'follow_joint_trajectory goal'
        return 'trajectory' if sup.trajectory is not None else 'reference'

    def cleanup_node(self) -> None:
        self.gate.forget()
        self.supervisor.forget()

    def on_settings(self, settings: ControllerSettings) -> None:
        self.supervisor.apply(settings)
        self.watchdog.set_period(settings.timeout_ns // 2)
        if self.pending_timer is not None:
            self.pending_timer.timer_period_ns = settings.timeout_ns // 2

    # -- inputs ---------------------------------------------------------------------------

    def drop(self, text: str) -> None:
        self.dropped += 1
        self.log.warning('drop', f'{text} ({self.dropped} dropped so far)')

    def on_setpoint(self, msg: JointSetpoint) -> None:
        self.take_setpoint(stamp_ns(msg.header.stamp), lambda: read_setpoint(self.reader, msg))

    def on_setpoint_values(self, stamp: int, names: tuple, q, qd, qdd) -> None:
        """A hosted reference's setpoint, as arrays (runtime.intra_process.publish_values)."""
        arrays = (q, qd, qdd)
        self.take_setpoint(stamp, lambda: self.reader.read_values(names, arrays,
                                                                  SETPOINT_FIELDS))

    def take_setpoint(self, stamp: int, read) -> None:
        try:
            q, qd, qdd = read()
        except NonFiniteInput as error:
            self.supervisor.reference_broken()
            self.drop(f'reference dropped: {error}')
            return
        except InputError as error:
            self.drop(f'reference dropped: {error}')
            return
        self.supervisor.add_setpoint(stamp, q, qd, qdd)
        self.gate.setpoint_came()
        held = self.gate.held
        if held is not None and self.supervisor.has_setpoint_for(held.stamp_ns):
            self.answer_held()

    def on_trajectory(self, msg: JointTrajectory) -> None:
        if not self.active:
            self.drop(f'trajectory ignored: the controller is {self.state_label}')
            return
        self.action.preempt('preempted by a trajectory message')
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
        if self.gate.held is not None:  # its setpoint is the trajectory's now
            self.answer_held()

    def on_states(self, batch: list) -> None:
        """Every joint state waiting, oldest first: the newest ones answered (those within
        ``stale_after`` of the newest), the stale ones skipped and counted."""
        if len(batch) > 1 and self.configured:
            keep = fresh([stamp_ns(m.header.stamp) for m in batch], self.stale_ns)
            skipped = keep.count(False)
            if skipped:
                self.health.skipped_states(skipped)
                self.log.warning('stale', f'{skipped} stale joint states skipped (a backlog: '
                                 f'the controller was stalled; {self.health.skipped_total} so '
                                 'far): answering the newest')
                batch = [m for m, kept in zip(batch, keep) if kept]
        for msg in batch:
            self.on_state(msg)

    def on_state(self, msg: JointState) -> None:
        self.take_state(stamp_ns(msg.header.stamp),
                        lambda: self.reader.read(msg.name, msg.position, msg.velocity))

    def on_state_values(self, stamp: int, names: tuple, q, qd, effort) -> None:
        """A hosted simulator's joint state, as arrays (runtime.intra_process)."""
        self.take_state(stamp, lambda: self.reader.read_values(names, (q, qd), STATE_FIELDS))

    def take_state(self, stamp: int, read) -> None:
        if not self.configured:  # unconfigured: not there
            return
        self.health.received_state()
        try:
            q, qd = read()
            if qd is None:
                raise InputError('velocity is required')
        except NonFiniteInput as error:
            self.publish(self.supervisor.on_nonfinite_state(stamp, str(error)))
            return
        except InputError as error:
            self.drop(f'joint state dropped: {error}')
            return
        if (self.lockstep and self.active and not self.gate.admit(
                stamp, q, qd, self.supervisor.has_setpoint_for(stamp))):
            return  # held until its setpoint comes (core.lockstep_gate)
        self.answer(stamp, q, qd)

    def answer(self, stamp: int, q, qd) -> None:
        """The step of a good joint state, published, and the active goal checked."""
        if self.supervisor.awaiting is not None and self.supervisor.reference_reached(stamp):
            self.get_logger().info('the reference is within activation.tolerance: tracking it')
        begun = time.perf_counter_ns()
        now = self._clock_now().nanoseconds
        step = self.supervisor.on_state(stamp, q, qd, now, self._steady_ns())
        self.publish(step)
        # its age once written, as the simulator gets it: a machine that preempts the
        # controller between its clock reading and its write makes the answer late too
        answered = self._clock_now().nanoseconds
        self.health.record(step, time.perf_counter_ns() - begun, answered - stamp)
        if step.tracking:
            self.action.check(stamp, q, qd, step.setpoint)

    def answer_held(self) -> None:
        held = self.gate.release()
        self.answer(held.stamp_ns, held.q, held.qd)

    def on_pending(self) -> None:
        """Lockstep, on the steady clock: the gate's look at the state it holds (answered
        without its setpoint once the reference is gone; a long wait is said, throttled)."""
        decision = self.gate.look(self.supervisor.setpoints.newest_stamp() is not None,
                                  self.count_publishers(self.reference_topic),
                                  self.supervisor.settings.timeout_ns)
        if decision is None:
            return
        self.log.warning(decision.key, decision.message)
        if decision.release is not None:
            held = decision.release
            self.answer(held.stamp_ns, held.q, held.qd)

    def on_clock_jump(self, jump) -> None:
        """Post-jump callback of the node's clock (rclpy's TimeJump, called where /clock is
        taken: inside the executor, between callbacks)."""
        delta = jump.delta.nanoseconds
        if delta < 0:
            self.supervisor.clock_jumped_back(delta)
            self.log.warning('clock', f'the clock jumped back by {-delta * 1e-9:.3f} s: '
                             'setpoints and watchdog cleared, safe output until fresh joint '
                             'states and setpoints arrive')

    def on_watchdog(self) -> None:
        if not self.configured:
            return
        step = self.supervisor.watchdog(self.get_clock().now().nanoseconds, self._steady_ns())
        if step is not None:
            self.publish(step)

    # -- outputs --------------------------------------------------------------------------

    def publish(self, step: ControlStep) -> None:
        """effort_command and controller_state of one step (stamped with the step's stamp:
        the joint state's when it answers one), and the log line of a change of mode."""
        effort = step.effort
        publish_values(self.effort_pub, (effort,), lambda: self.effort_message(effort))
        if not listened(self.state_pub):  # nobody hears it (a cell in one container): its
            self.said_transition(step)    # ten arrays are not built, the log still says
            return
        s = self.state_msg
        set_stamp(s.header.stamp, step.stamp_ns)
        setpoint, out = step.setpoint, step.output
        s.reference = setpoint.position.tolist()
        s.reference_velocity = setpoint.velocity.tolist()
        s.reference_acceleration = setpoint.acceleration.tolist()
        s.commanded_effort = self.effort_message(step.effort).data
        if out is not None:
            s.mode = ControllerState.MODE_TRACKING
            s.error = out.error.tolist()
            s.error_rate = out.error_rate.tolist()
            s.feedforward_effort = out.feedforward.tolist()
            s.feedback_effort = out.feedback.tolist()
            s.saturated = out.saturated.tolist()
        else:
            s.mode = ControllerState.MODE_SAFE
            s.error = s.error_rate = s.feedback_effort = _ZEROS
            s.feedforward_effort = s.commanded_effort
            s.saturated = _FALSES
        self.said_transition(step)
        self.state_pub.publish(s)

    def effort_message(self, effort) -> Float64MultiArray:
        """effort_command's message (the one object, filled again)."""
        self.effort_msg.data = effort.tolist()
        return self.effort_msg

    def said_transition(self, step: ControlStep) -> None:
        """The log line of a change of mode, throttled (a loaded machine flips often)."""
        if step.transition is None:
            return
        if step.output is not None:
            self.log.info('tracking', f'tracking ({step.reason} is over)')
        else:  # said on entering (and on leaving); /diagnostics has the period's figures
            self.log.warning(
                'safe', f'safe output ({self.supervisor.settings.safe_mode}): {step.reason}')


def main(args=None) -> int:
    return run(ComputedTorqueController, args)


if __name__ == '__main__':
    raise SystemExit(main())
