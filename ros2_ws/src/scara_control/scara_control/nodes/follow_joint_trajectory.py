"""The controller's ``~/follow_joint_trajectory`` action (control_msgs/FollowJointTrajectory),
as ros2_controllers' joint trajectory controller serves it: the node's side only (messages
to arrays and back); the goal checks, tolerances and outcome are core.trajectory_goal's.

Goal checks with result codes, the same splines as the ``trajectory`` topic, feedback
(desired, actual, error) at ``action_monitor_rate`` of the joint states' time (every 50th
1 kHz state at 20 Hz, whatever the machine's speed: in lockstep a timer's wake would skip
the periods a loaded machine ran past), path and goal tolerances from the
goal or from ``constraints.<joint>.trajectory`` / ``.goal``, ``constraints.goal_time`` and
``constraints.stopped_velocity_tolerance`` (live: they apply to the next goal). A
cancelled or aborted goal leaves the arm holding where it was; a new goal, or a
``trajectory`` message, preempts the active one (aborted, saying so).
"""
from __future__ import annotations

import dataclasses

import numpy as np
from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.task import Future
from scara_runtime.messages.stamps import set_stamp, stamp_ns
from scara_runtime.parameters import LiveSettings, declare

from ..core.parameters import CONTROLLER
from ..core.trajectory import TrajectoryError
from ..core.trajectory_goal import (INVALID_GOAL, SUCCESSFUL, GoalError, GoalMonitor, JointPoint,
                                    Outcome, Tolerances, check_goal)


@dataclasses.dataclass
class ActiveGoal:
    """The goal being executed: its handle, its monitor, and the future its end sets."""

    handle: object
    monitor: GoalMonitor
    done: Future
    next_feedback_ns: int | None = None  # the stamp the next feedback is due at


class FollowJointTrajectoryAction:
    """The action server of ``controller`` (a ComputedTorqueController: its supervisor,
    description, joint names, lifecycle state, clock and logger)."""

    def __init__(self, controller) -> None:
        self.controller = controller
        self.joint_names = controller.joint_names
        self.constraints = self._declare_constraints()
        self.active_goal: ActiveGoal | None = None
        self.feedback = FollowJointTrajectory.Feedback(joint_names=self.joint_names)
        self.server = ActionServer(
            controller, FollowJointTrajectory, '~/follow_joint_trajectory', self.execute,
            goal_callback=self.on_goal,  # a bad goal is aborted, with why
            handle_accepted_callback=self.on_goal_accepted,
            cancel_callback=self.on_cancel_request)
        rate = declare(controller, CONTROLLER['action_monitor_rate'])
        self.feedback_period_ns = round(1e9 / rate)

    def _declare_constraints(self) -> LiveSettings:
        """The joint trajectory controller's constraints, live (they apply to the next goal)."""
        names = []
        for joint in self.joint_names:
            for kind in ('trajectory', 'goal'):
                name = f'constraints.{joint}.{kind}'
                declare(self.controller, CONTROLLER[f'constraints.{{joint}}.{kind}'], name=name)
                names.append(name)
        for name in ('constraints.goal_time', 'constraints.stopped_velocity_tolerance',
                     'goal_stamp_tolerance'):
            declare(self.controller, CONTROLLER[name])
            names.append(name)
        joints = self.joint_names

        def build(values):
            path = np.zeros((len(joints), 3))
            goal = np.zeros((len(joints), 3))
            for k, joint in enumerate(joints):
                path[k, 0] = values[f'constraints.{joint}.trajectory']
                goal[k, 0] = values[f'constraints.{joint}.goal']
            return (Tolerances(path, goal, values['constraints.goal_time'],
                               values['constraints.stopped_velocity_tolerance']),
                    values['goal_stamp_tolerance'])
        return LiveSettings(self.controller, names, build)

    def _now_ns(self) -> int:
        return self.controller.get_clock().now().nanoseconds

    def on_goal(self, goal) -> GoalResponse:
        if self.controller.active:
            return GoalResponse.ACCEPT
        self.controller.get_logger().warning(
            f'follow_joint_trajectory goal rejected: the controller is '
            f'{self.controller.state_label} (activate it first)')
        return GoalResponse.REJECT

    def on_goal_accepted(self, handle) -> None:
        self.preempt('preempted by a new goal')
        handle.execute()

    async def execute(self, handle):
        goal = handle.request
        trajectory = goal.trajectory
        tolerances, stamp_tolerance = self.constraints.current
        now = self._now_ns()
        stamp = stamp_ns(trajectory.header.stamp)
        supervisor = self.controller.supervisor
        log = self.controller.get_logger()
        try:
            points = [JointPoint(stamp_ns(p.time_from_start) * 1e-9, p.positions, p.velocities,
                                 p.accelerations) for p in trajectory.points]
            multi_dof = bool(goal.multi_dof_trajectory.joint_names
                             or goal.multi_dof_trajectory.points)
            components = bool(goal.component_path_tolerance or goal.component_goal_tolerance)
            times, read = check_goal(self.controller.description, trajectory.joint_names,
                                     points, stamp, now, stamp_tolerance, multi_dof, components)
            tolerances = tolerances.override(
                self.joint_names,
                [(t.name, t.position, t.velocity, t.acceleration) for t in goal.path_tolerance],
                [(t.name, t.position, t.velocity, t.acceleration) for t in goal.goal_tolerance],
                stamp_ns(goal.goal_time_tolerance) * 1e-9)
            spline = supervisor.load_trajectory(times, read, stamp, now)
        except (GoalError, TrajectoryError) as error:
            code = getattr(error, 'code', INVALID_GOAL)
            log.warning(f'follow_joint_trajectory goal refused: {error}')
            handle.abort()
            return FollowJointTrajectory.Result(error_code=code, error_string=str(error))
        active = ActiveGoal(handle, GoalMonitor(self.joint_names, tolerances, stamp or now,
                                                spline.duration), Future())
        self.active_goal = active
        log.info(f'follow_joint_trajectory: {len(read)} points, {spline.duration:g} s '
                 f'(degree {spline.degree})')
        how, outcome = await active.done
        if how == 'succeed':
            handle.succeed()
        elif how == 'cancel':
            handle.canceled()
        else:
            handle.abort()
        log.info(f'follow_joint_trajectory goal {how}: {outcome.message}')
        return FollowJointTrajectory.Result(error_code=outcome.code,
                                            error_string=outcome.message)

    def on_cancel_request(self, handle) -> CancelResponse:
        if self.active_goal is not None and self.active_goal.handle is handle:
            self.end('cancel', Outcome(SUCCESSFUL, 'canceled: holding the position where it '
                                       'was cancelled'), hold=True)
        return CancelResponse.ACCEPT

    def preempt(self, why: str) -> None:
        """Abort the active goal, if any, saying ``why`` (the arm follows what preempted it)."""
        if self.active_goal is not None:
            self.end('abort', Outcome(SUCCESSFUL, why), hold=False)

    def check(self, stamp: int, q, qd, setpoint) -> None:
        """The active goal's monitor on a tracking answer; its end when it ends, its
        feedback when one is due (one period of the joint states' stamps after the last,
        the first one period after the goal's first answer)."""
        active = self.active_goal
        if active is None:
            return
        outcome = active.monitor.check(stamp, q, qd, setpoint.position, setpoint.velocity)
        if outcome is not None:
            self.end('succeed' if outcome.succeeded else 'abort', outcome,
                     hold=not outcome.succeeded)
            return
        due = active.next_feedback_ns
        if due is None:
            active.next_feedback_ns = stamp + self.feedback_period_ns
        elif stamp >= due:
            # on the grid of the first; past a gap in the states, from this one
            due += self.feedback_period_ns
            active.next_feedback_ns = due if due > stamp else stamp + self.feedback_period_ns
            self.send_feedback()

    def end(self, how: str, outcome: Outcome, hold: bool) -> None:
        """End the active goal (its execute task resumes with ``how``); with ``hold`` the arm
        holds the last measured position."""
        active, self.active_goal = self.active_goal, None
        supervisor = self.controller.supervisor
        if hold and supervisor.last_q is not None:
            supervisor.hold(supervisor.last_q, self._now_ns())
        active.done.set_result((how, outcome))

    def send_feedback(self) -> None:
        """Feedback of the active goal: desired, actual and error at the last joint state."""
        sup = self.controller.supervisor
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
