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
joint trajectory controller serves it (core.trajectory_goal): goal checks with
result codes, the same splines as ``trajectory``, feedback (desired, actual, error)
at ``action_monitor_rate``, path and goal tolerances from the goal or from
``constraints.<joint>.trajectory`` / ``.goal``, ``constraints.goal_time`` and
``constraints.stopped_velocity_tolerance``; a cancelled or aborted goal leaves the
arm holding where it was; a new goal, or a ``trajectory`` message, preempts the
active one (aborted, saying so).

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

import dataclasses
import time

from control_msgs.action import FollowJointTrajectory
import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.clock import Clock, ClockType, JumpThreshold
from rclpy.duration import Duration
from rclpy.task import Future
from scara_description.robot_parameters import declare_robot
from scara_dynamics.core.backends import make_dynamics
from scara_interfaces.msg import ControllerState, JointSetpoint
from scara_runtime.diagnostics import Diagnostics
from scara_runtime.input_wait import say_what_is_missing
from scara_runtime.lifecycle import ManagedNode
from scara_runtime.messages.checks import InputError, NonFiniteInput
from scara_runtime.messages.joint_state import (JointStateReader, read_setpoint,
                                                read_trajectory_point)
from scara_runtime.messages.stamps import copy_stamp, set_stamp, stamp_ns
from scara_runtime.parameters import LiveSettings, declare
from scara_runtime.qos import ANSWERED_QOS, PUBLISH_QOS, STREAM_QOS
from scara_runtime.startup import run
from scara_runtime.stream_executor import ros_clock_ns, steady_clock_ns
from scara_runtime.throttled_log import ThrottledLog
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from ..core.control_law import ComputedTorqueLaw
from ..core.parameters import CONTROLLER
from ..core.supervisor import ControllerSettings, ControllerSupervisor, ControlStep
from ..core.trajectory import TrajectoryError
from ..core.trajectory_goal import (INVALID_GOAL, SUCCESSFUL, GoalError, GoalMonitor, JointPoint,
                                    Outcome, Tolerances, check_goal)
from .controller_health import ControllerHealth

_ZEROS = [0.0] * 4
#: Lockstep: how long (ns of wall time) the first joint state waits for a first setpoint.
LOCKSTEP_START_NS = 5_000_000_000
_FALSES = [False] * 4


@dataclasses.dataclass
class ActiveGoal:
    """The goal being executed: its handle, its monitor, and the future its end sets."""

    handle: object
    monitor: GoalMonitor
    done: Future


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
        self._clock_now = self.get_clock().handle.get_now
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
        self.reference_sub = self.create_subscription(JointSetpoint, 'reference',
                                                      self.on_setpoint, STREAM_QOS)
        self.state_sub = self.create_subscription(JointState, 'joint_states', self.on_state,
                                                  ANSWERED_QOS)
        self.state_sub.batch_callback = self.on_states  # (runtime.stream_executor)
        self.stale_ns = int(declare(self, CONTROLLER['stale_after']) * 1e9)
        say_what_is_missing(self, ['joint_states', 'reference'])
        self.watchdog_timer = self.create_timer(settings.timeout / 2.0, self.on_watchdog)
        self.lockstep = declare(self, CONTROLLER['lockstep'])
        self.pending = None  # lockstep: (stamp, q, qd, monotonic ns) waiting for its setpoint
        self.reference_due = True  # lockstep waits for setpoints (until one is overdue)
        self.pending_timer = None
        if self.lockstep:  # looked at as often as the watchdog: its waits are of that order
            self.pending_timer = self.create_timer(
                settings.timeout / 2.0, self.on_pending,
                clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.declare_action_parameters()
        self.active_goal: ActiveGoal | None = None
        self.feedback = FollowJointTrajectory.Feedback(joint_names=self.joint_names)
        self.action = ActionServer(
            self, FollowJointTrajectory, '~/follow_joint_trajectory', self.execute_goal,
            goal_callback=self.on_goal,  # a bad goal is aborted, with why
            handle_accepted_callback=self.on_goal_accepted,
            cancel_callback=self.on_cancel_request)
        rate = declare(self, CONTROLLER['action_monitor_rate'])
        # runs only while a goal is active (a 20 Hz wake of the executor less otherwise)
        self.monitor_timer = self.create_timer(1.0 / rate, self.on_monitor)
        self.monitor_timer.cancel()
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
        if self.active_goal is not None:
            self.end_goal('abort', Outcome(SUCCESSFUL, 'aborted: the controller was '
                                           'deactivated'), hold=False)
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
        if self.active_goal is not None:
            return 'follow_joint_trajectory goal'
        return 'trajectory' if sup.trajectory is not None else 'reference'

    def cleanup_node(self) -> None:
        self.pending = None
        self.supervisor.forget()

    def declare_action_parameters(self) -> None:
        """The joint trajectory controller's constraints, live (they apply to the next goal)."""
        names = []
        for joint in self.joint_names:
            for kind in ('trajectory', 'goal'):
                name = f'constraints.{joint}.{kind}'
                declare(self, CONTROLLER[f'constraints.{{joint}}.{kind}'], name=name)
                names.append(name)
        for name in ('constraints.goal_time', 'constraints.stopped_velocity_tolerance',
                     'goal_stamp_tolerance'):
            declare(self, CONTROLLER[name])
            names.append(name)
        joints = self.joint_names

        def build(values):
            path = np.zeros((4, 3))
            goal = np.zeros((4, 3))
            for k, joint in enumerate(joints):
                path[k, 0] = values[f'constraints.{joint}.trajectory']
                goal[k, 0] = values[f'constraints.{joint}.goal']
            return (Tolerances(path, goal, values['constraints.goal_time'],
                               values['constraints.stopped_velocity_tolerance']),
                    values['goal_stamp_tolerance'])
        self.constraints = LiveSettings(self, names, build)

    def on_settings(self, settings: ControllerSettings) -> None:
        self.supervisor.apply(settings)
        self.watchdog_timer.timer_period_ns = settings.timeout_ns // 2
        if self.pending_timer is not None:
            self.pending_timer.timer_period_ns = settings.timeout_ns // 2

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
        self.reference_due = True
        if self.pending is not None and self.supervisor.has_setpoint_for(self.pending[0]):
            self.answer_pending()

    def on_trajectory(self, msg: JointTrajectory) -> None:
        if not self.active:
            self.drop(f'trajectory ignored: the controller is {self.state_label}')
            return
        if self.active_goal is not None:
            self.end_goal('abort', Outcome(SUCCESSFUL, 'preempted by a trajectory message'),
                          hold=False)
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
        if self.pending is not None:  # its setpoint is the trajectory's now
            self.answer_pending()

    def on_states(self, batch: list) -> None:
        """Every joint state waiting, oldest first: the newest ones answered (those within
        ``stale_after`` of the newest), the stale ones skipped and counted."""
        if len(batch) > 1 and self.configured:
            newest = max(stamp_ns(m.header.stamp) for m in batch)
            fresh = [m for m in batch if newest - stamp_ns(m.header.stamp) <= self.stale_ns]
            skipped = len(batch) - len(fresh)
            if skipped:
                self.health.skipped_states(skipped)
                self.log.warning('stale', f'{skipped} stale joint states skipped (a backlog: '
                                 f'the controller was stalled; {self.health.skipped_total} so '
                                 'far): answering the newest')
                batch = fresh
        for msg in batch:
            self.on_state(msg)

    def on_state(self, msg: JointState) -> None:
        if not self.configured:  # unconfigured: not there
            return
        self.health.received_state()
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
        if (self.lockstep and self.active and self.reference_due
                and not self.supervisor.has_setpoint_for(stamp)):
            if self.pending is None or self.pending[0] != stamp:  # (the simulator may repeat
                self.pending = (stamp, q, qd, time.monotonic_ns())  # it: the wait goes on)
            return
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
        if self.active_goal is not None and step.tracking:
            outcome = self.active_goal.monitor.check(stamp, q, qd, step.setpoint.position,
                                                     step.setpoint.velocity)
            if outcome is not None:
                self.end_goal('succeed' if outcome.succeeded else 'abort', outcome,
                              hold=not outcome.succeeded)

    def answer_pending(self) -> None:
        pending, self.pending = self.pending, None
        self.answer(*pending[:3])

    def on_pending(self) -> None:
        """Lockstep, on the steady clock: a joint state held for its setpoint is answered
        without it (and so are the next ones, until a setpoint comes again) once the
        reference is gone: no publisher left on ``reference`` and watchdog.timeout of wall
        time waited. While a publisher is there, the wait lasts LOCKSTEP_START_NS (as
        before the first setpoint: the reference may still be starting), so that a
        reference process stalled by a busy machine slows the run instead of changing it
        (a wait beyond 1 s is said, throttled)."""
        if self.pending is None:
            return
        waited = time.monotonic_ns() - self.pending[3]
        started = self.supervisor.setpoints.newest_stamp() is not None
        publishers = self.reference_sub.get_publisher_count()
        gone = started and publishers == 0
        if waited > (self.supervisor.settings.timeout_ns if gone else LOCKSTEP_START_NS):
            self.reference_due = False
            self.log.warning('lockstep', f'lockstep: no setpoint for {waited * 1e-6:.0f} ms of '
                             'wall time: answering without one until the reference is back')
            self.answer_pending()
        elif waited > 1_000_000_000:
            self.log.warning('lockstep-wait', f'lockstep: waiting {waited * 1e-9:.1f} s of '
                             f'wall time for the setpoint of t = {self.pending[0] * 1e-9:.3f} s '
                             f'({publishers} reference publisher(s))')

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

    # -- follow_joint_trajectory ----------------------------------------------------------

    def on_goal(self, goal) -> GoalResponse:
        if self.active:
            return GoalResponse.ACCEPT
        self.get_logger().warning(f'follow_joint_trajectory goal rejected: the controller is '
                                  f'{self.state_label} (activate it first)')
        return GoalResponse.REJECT

    def on_goal_accepted(self, handle) -> None:
        if self.active_goal is not None:
            self.end_goal('abort', Outcome(SUCCESSFUL, 'preempted by a new goal'), hold=False)
        handle.execute()

    async def execute_goal(self, handle):
        goal = handle.request
        trajectory = goal.trajectory
        tolerances, stamp_tolerance = self.constraints.current
        now = self.get_clock().now().nanoseconds
        stamp = stamp_ns(trajectory.header.stamp)
        try:
            points = [JointPoint(stamp_ns(p.time_from_start) * 1e-9, p.positions, p.velocities,
                                 p.accelerations) for p in trajectory.points]
            multi_dof = bool(goal.multi_dof_trajectory.joint_names
                             or goal.multi_dof_trajectory.points)
            components = bool(goal.component_path_tolerance or goal.component_goal_tolerance)
            times, read = check_goal(self.description, trajectory.joint_names, points, stamp,
                                     now, stamp_tolerance, multi_dof, components)
            tolerances = tolerances.override(
                self.joint_names,
                [(t.name, t.position, t.velocity, t.acceleration) for t in goal.path_tolerance],
                [(t.name, t.position, t.velocity, t.acceleration) for t in goal.goal_tolerance],
                stamp_ns(goal.goal_time_tolerance) * 1e-9)
            spline = self.supervisor.load_trajectory(times, read, stamp, now)
        except (GoalError, TrajectoryError) as error:
            code = getattr(error, 'code', INVALID_GOAL)
            self.get_logger().warning(f'follow_joint_trajectory goal refused: {error}')
            handle.abort()
            return FollowJointTrajectory.Result(error_code=code, error_string=str(error))
        active = ActiveGoal(handle, GoalMonitor(self.joint_names, tolerances, stamp or now,
                                                spline.duration), Future())
        self.active_goal = active
        self.monitor_timer.reset()
        self.get_logger().info(f'follow_joint_trajectory: {len(read)} points, '
                               f'{spline.duration:g} s (degree {spline.degree})')
        how, outcome = await active.done
        if how == 'succeed':
            handle.succeed()
        elif how == 'cancel':
            handle.canceled()
        else:
            handle.abort()
        self.get_logger().info(f'follow_joint_trajectory goal {how}: {outcome.message}')
        return FollowJointTrajectory.Result(error_code=outcome.code,
                                            error_string=outcome.message)

    def on_cancel_request(self, handle) -> CancelResponse:
        if self.active_goal is not None and self.active_goal.handle is handle:
            self.end_goal('cancel', Outcome(SUCCESSFUL, 'canceled: holding the position where '
                                            'it was cancelled'), hold=True)
        return CancelResponse.ACCEPT

    def end_goal(self, how: str, outcome: Outcome, hold: bool) -> None:
        """End the active goal (its execute task resumes with ``how``); with ``hold`` the arm
        holds the last measured position."""
        active, self.active_goal = self.active_goal, None
        self.monitor_timer.cancel()
        if hold and self.supervisor.last_q is not None:
            self.supervisor.hold(self.supervisor.last_q, self.get_clock().now().nanoseconds)
        active.done.set_result((how, outcome))

    def on_monitor(self) -> None:
        """Feedback of the active goal: desired, actual and error at the last joint state."""
        sup = self.supervisor
        if self.active_goal is None or sup.last_q is None:
            return
        desired = sup.setpoint_at(sup.last_stamp_ns)
        if desired is None:
            return
        f = self.feedback
        set_stamp(f.header.stamp, sup.last_stamp_ns)
        f.desired.positions = desired.position.tolist()
        f.desired.velocities = desired.velocity.tolist()
        f.desired.accelerations = desired.acceleration.tolist()
        f.actual.positions = sup.last_q.tolist()
        f.actual.velocities = sup.last_qd.tolist()
        f.error.positions = (desired.position - sup.last_q).tolist()
        f.error.velocities = (desired.velocity - sup.last_qd).tolist()
        self.active_goal.handle.publish_feedback(f)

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
            if step.transition is not None:  # (throttled: a loaded machine flips often)
                self.log.info('tracking', f'tracking ({step.reason} is over)')
        else:
            s.mode = ControllerState.MODE_SAFE
            s.error = s.error_rate = s.feedback_effort = _ZEROS
            s.feedforward_effort = self.effort_msg.data
            s.saturated = _FALSES
            if step.transition is not None:  # said on entering (and on leaving), throttled:
                self.log.warning(  # /diagnostics has the whole period's figures
                    'safe', f'safe output ({self.supervisor.settings.safe_mode}): {step.reason}')
        self.state_pub.publish(s)


def main(args=None) -> int:
    return run(ComputedTorqueController, args)


if __name__ == '__main__':
    raise SystemExit(main())
