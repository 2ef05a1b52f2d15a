"""A FollowJointTrajectory goal without ROS: its checks, its tolerances, its end.

The semantics are those of ros2_controllers' joint trajectory controller (JTC):
- ``check_goal`` refuses a goal with unknown, missing or repeated joint names
  (INVALID_JOINTS); with no points, time_from_start not increasing, vectors of
  the wrong length, non-finite values, positions or velocities outside the
  limits, multi-DOF parts or component tolerances (INVALID_GOAL, this arm has
  no multi-DOF joint); or a header stamp more than ``stamp_tolerance`` in the
  past (OLD_HEADER_TIMESTAMP; a zero stamp means now).
- ``Tolerances``: per joint (position, velocity, acceleration) for the path and
  the goal, and the goal time. A goal's value 0 keeps the default (from the
  parameters ``constraints.<joint>.trajectory`` / ``.goal``), -1 erases it (no
  limit), > 0 sets it. Accelerations are not measured (joint states carry none),
  so acceleration tolerances are accepted and not checked.
- ``GoalMonitor.check`` judges every joint state against the setpoint of its
  stamp: before the trajectory's end a path tolerance violated aborts
  (PATH_TOLERANCE_VIOLATED); from its end, the goal succeeds once every joint is
  within its goal tolerance and below ``stopped_velocity``, and aborts
  (GOAL_TOLERANCE_VIOLATED) if that has not happened ``goal_time`` after the end.
Every message of a failure names the joint, the tolerance and by how much.
No rclpy import here.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np
from scara_description.core.description import RobotDescription
from scara_description.core.limits import LIMIT_TOLERANCE

# FollowJointTrajectory's result codes (control_msgs/action/FollowJointTrajectory)
SUCCESSFUL = 0
INVALID_GOAL = -1
INVALID_JOINTS = -2
OLD_HEADER_TIMESTAMP = -3
PATH_TOLERANCE_VIOLATED = -4
GOAL_TOLERANCE_VIOLATED = -5
_ERASED = -1.0


class GoalError(ValueError):
    """A goal cannot be followed: ``code`` is its result code, the message says why."""

    def __init__(self, code: int, message: str) -> None:
        super().__init__(message)
        self.code = code


@dataclasses.dataclass(frozen=True)
class JointPoint:
    """One trajectory point read from a message, in the message's joint order."""

    time: float  # s from the trajectory's start
    positions: Sequence[float]
    velocities: Sequence[float]
    accelerations: Sequence[float]


@dataclasses.dataclass(frozen=True)
class Tolerances:
    """(4, 3) arrays of (position, velocity, acceleration) tolerances per joint, 0 = none;
    ``goal_time`` (s) after the end to reach the goal tolerance."""

    path: np.ndarray
    goal: np.ndarray
    goal_time: float
    stopped_velocity: float

    def override(self, joint_names, path, goal, goal_time: float) -> 'Tolerances':
        """These tolerances with a goal's (name, position, velocity, acceleration) entries
        applied (0 keeps, -1 erases, > 0 sets) and its goal_time (0 keeps)."""
        return Tolerances(_apply(self.path, joint_names, path, 'path_tolerance'),
                          _apply(self.goal, joint_names, goal, 'goal_tolerance'),
                          goal_time if goal_time > 0 else self.goal_time,
                          self.stopped_velocity)


def _apply(base: np.ndarray, joint_names, entries, what: str) -> np.ndarray:
    table = base.copy()
    for name, *values in entries:
        if name not in joint_names:
            raise GoalError(INVALID_JOINTS, f'{what} names unknown joint {name!r}')
        row = list(joint_names).index(name)
        for column, value in enumerate(values):
            if not math.isfinite(value) or (value < 0 and value != _ERASED):
                raise GoalError(INVALID_GOAL, f'{what} of {name}: {value} is not a tolerance '
                                '(> 0, 0 for the default, -1 for none)')
            if value == _ERASED:
                table[row, column] = 0.0
            elif value > 0:
                table[row, column] = value
    return table


def check_goal(description: RobotDescription, joint_names: Sequence[str],
               points: Sequence[JointPoint], stamp_ns: int, now_ns: int,
               stamp_tolerance: float, multi_dof: bool = False,
               component_tolerances: bool = False) -> tuple[np.ndarray, list]:
    """The goal's points in joint order, as (times, [(q, qd | None, qdd | None)]) for
    ControllerSupervisor.load_trajectory; GoalError (with its result code) if refused."""
    names = list(joint_names)
    robot = list(description.joint_names)
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise GoalError(INVALID_JOINTS, f'joints {repeated} appear more than once')
    unknown = [n for n in names if n not in robot]
    missing = [n for n in robot if n not in names]
    if unknown or missing:
        raise GoalError(INVALID_JOINTS, f'joint_names {names}: '
                        + '; '.join(([f'unknown {unknown}'] if unknown else [])
                                    + ([f'missing {missing}'] if missing else []))
                        + f' (the controller has {robot})')
    if multi_dof:
        raise GoalError(INVALID_GOAL, 'multi_dof_trajectory is not empty: this arm has no '
                        'multi-DOF joints')
    if component_tolerances:
        raise GoalError(INVALID_GOAL, 'component_path_tolerance or component_goal_tolerance '
                        'is not empty: this arm has no multi-DOF joints')
    if not points:
        raise GoalError(INVALID_GOAL, 'the trajectory has no points')
    if stamp_ns and stamp_ns < now_ns - stamp_tolerance * 1e9:
        raise GoalError(OLD_HEADER_TIMESTAMP, f'header.stamp is {(now_ns - stamp_ns) * 1e-9:.3f}'
                        f' s in the past (tolerance {stamp_tolerance:g} s; 0 means now)')
    order = [names.index(n) for n in robot]
    times = np.array([p.time for p in points], dtype=float)
    if not np.isfinite(times).all() or times[0] < 0 or (np.diff(times) <= 0).any():
        raise GoalError(INVALID_GOAL, f'time_from_start {times.tolist()}: must start at >= 0 s '
                        'and increase strictly')
    read = []
    for k, point in enumerate(points):
        fields = []
        for what, values, required in (('positions', point.positions, True),
                                       ('velocities', point.velocities, False),
                                       ('accelerations', point.accelerations, False)):
            if not required and len(values) == 0:
                fields.append(None)
                continue
            if len(values) != len(names):
                raise GoalError(INVALID_GOAL, f'points[{k}].{what} has {len(values)} values '
                                f'for {len(names)} joints')
            array = np.asarray(values, dtype=float)[order]
            if not np.isfinite(array).all():
                raise GoalError(INVALID_GOAL, f'points[{k}].{what} {array.tolist()} is not '
                                'finite')
            fields.append(array)
        read.append(tuple(fields))
    outside = description.limits.first_violation(np.array([p[0] for p in read]), 'points')
    if outside is not None:
        raise GoalError(INVALID_GOAL, outside)
    for k, (_, qd, _) in enumerate(read):
        if qd is None:
            continue
        fast = np.flatnonzero(np.abs(qd) > description.velocity_limit + LIMIT_TOLERANCE)
        if len(fast):
            j = fast[0]
            raise GoalError(INVALID_GOAL, f'points[{k}] {robot[j]} velocity {qd[j]:.6g} beyond '
                            f'the limit {description.velocity_limit[j]:g}')
    return times, read


@dataclasses.dataclass(frozen=True)
class Outcome:
    """How a goal ended: its result code (SUCCESSFUL or a violation) and why."""

    code: int
    message: str

    @property
    def succeeded(self) -> bool:
        return self.code == SUCCESSFUL


class GoalMonitor:
    """Judges the joint states of one executing goal against its tolerances."""

    def __init__(self, joint_names: Sequence[str], tolerances: Tolerances, start_ns: int,
                 duration: float) -> None:
        self.joint_names = list(joint_names)
        self.tolerances = tolerances
        self.end_ns = start_ns + int(round(duration * 1e9))

    def check(self, stamp_ns: int, q, qd, q_ref, qd_ref) -> Outcome | None:
        """The goal's outcome at the joint state (q, qd) stamped ``stamp_ns``, with the
        setpoint (q_ref, qd_ref) of that stamp; None while it goes on."""
        error = np.abs(np.asarray(q_ref) - q)
        error_rate = np.abs(np.asarray(qd_ref) - qd)
        if stamp_ns < self.end_ns:
            found = self._violation(self.tolerances.path, error, error_rate, 'path')
            return None if found is None else Outcome(PATH_TOLERANCE_VIOLATED, found)
        found = self._violation(self.tolerances.goal, error, None, 'goal')
        stopped = self.tolerances.stopped_velocity
        if found is None and stopped > 0:
            moving = np.flatnonzero(np.abs(qd) > stopped)
            if len(moving):
                j = moving[0]
                found = (f'{self.joint_names[j]} still moves at {qd[j]:.3g} (stopped velocity '
                         f'tolerance {stopped:g})')
        if found is None:
            worst = ', '.join(f'{n} {e:.3g}' for n, e in zip(self.joint_names, error))
            return Outcome(SUCCESSFUL, f'reached: final position error {worst}')
        late = (stamp_ns - self.end_ns) * 1e-9
        if late > self.tolerances.goal_time:
            return Outcome(GOAL_TOLERANCE_VIOLATED, f'{found}, {late:.3f} s after the end '
                           f'(goal_time_tolerance {self.tolerances.goal_time:g} s)')
        return None

    def _violation(self, table: np.ndarray, error, error_rate, what: str) -> str | None:
        for column, values, unit in ((0, error, 'position'), (1, error_rate, 'velocity')):
            if values is None:
                continue
            limits = table[:, column]
            over = np.flatnonzero((limits > 0) & (values > limits))
            if len(over):
                j = over[0]
                return (f'{self.joint_names[j]} {unit} error {values[j]:.3g} beyond the {what} '
                        f'tolerance {limits[j]:g}')
        return None
