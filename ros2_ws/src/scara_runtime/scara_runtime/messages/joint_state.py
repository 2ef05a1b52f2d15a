"""Reading joint-space messages by name (never by position in the message), checked.

JointState, JointSetpoint and JointTrajectoryPoint fields become arrays in the
robot's joint order; a wrong length is an InputError, NaN or inf a NonFiniteInput.
The messages are only read (duck-typed): no rclpy import here.
"""
from __future__ import annotations

import math

import numpy as np

from .checks import InputError, NonFiniteInput


class JointStateReader:
    """Maps a message's (names, values) into the robot's joint order.

    The permutation is cached for the last name list seen, so a stream with a
    fixed order costs one comparison per message.
    """

    def __init__(self, joint_names) -> None:
        self.joint_names = tuple(joint_names)
        self._names: tuple[str, ...] | None = None
        self._order: np.ndarray | None = None

    def order(self, names) -> np.ndarray:
        """Index of each robot joint in ``names``, or InputError naming what is wrong."""
        names = tuple(names)
        if names == self._names:
            return self._order
        index = {}
        for i, name in enumerate(names):
            if name in index:
                raise InputError(f'joint {name!r} appears twice in name')
            index[name] = i
        missing = [n for n in self.joint_names if n not in index]
        if missing:
            raise InputError(f'joints {missing} missing from name {list(names)}')
        unknown = [n for n in names if n not in self.joint_names]
        if unknown:
            raise InputError(f'unknown joints {unknown} in name (expected '
                             f'{list(self.joint_names)})')
        order = [index[n] for n in self.joint_names]
        # None: the names are in the robot's order already (no permutation to apply)
        self._order = None if order == list(range(len(names))) else np.array(order)
        self._names = names
        return self._order

    def read(self, names, position, velocity=()) -> tuple[np.ndarray, np.ndarray | None]:
        """(q, qd) in joint order; qd is None when ``velocity`` is empty. InputError if bad."""
        order = self.order(names)
        count = len(self._names)
        q = mapped_field(position, order, count, 'position')
        if len(velocity) == 0:
            return q, None
        return q, mapped_field(velocity, order, count, 'velocity')

    def read_values(self, names: tuple, arrays, what: tuple[str, ...]) -> list[np.ndarray]:
        """A hosted publisher's values (runtime.intra_process.publish_values: ``names``
        and the fields' arrays, ``what`` naming them) in joint order, checked as the
        message would be: the arrays themselves when the order is the robot's (they are
        handed over, never modified), InputError or NonFiniteInput otherwise."""
        order = self.order(names)
        count = len(names)
        out = []
        for values, name in zip(arrays, what):
            if len(values) != count:
                raise InputError(f'{name} has {len(values)} values for {count} names')
            listed = values.tolist()
            if not all(map(math.isfinite, listed)):  # (as mapped_field: cheaper than numpy's)
                raise NonFiniteInput(f'{name} {listed} is not finite')
            out.append(values if order is None else values[order])
        return out


def mapped_field(values, order, count: int, what: str) -> np.ndarray:
    """One array field of a message with ``count`` names, put in joint order by ``order``
    (from JointStateReader.order: None when no permutation is needed); InputError on a
    wrong length, NonFiniteInput on NaN/inf. A new array: the message may be reused."""
    if len(values) != count:
        raise InputError(f'{what} has {len(values)} values for {count} names')
    array = np.array(values, dtype=float) if order is None else \
        np.asarray(values, dtype=float)[order]
    if not all(map(math.isfinite, values)):  # a 1 kHz stream: cheaper than numpy's
        raise NonFiniteInput(f'{what} {array.tolist()} is not finite')
    return array


def read_setpoint(reader: JointStateReader, msg) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd) of a JointSetpoint; all three fields are required."""
    order = reader.order(msg.name)
    count = len(msg.name)
    return (mapped_field(msg.position, order, count, 'position'),
            mapped_field(msg.velocity, order, count, 'velocity'),
            mapped_field(msg.acceleration, order, count, 'acceleration'))


def read_trajectory_point(order, count: int, point, k: int):
    """(positions, velocities | None, accelerations | None) of JointTrajectoryPoint ``k``."""
    positions = mapped_field(point.positions, order, count, f'points[{k}].positions')
    velocities = accelerations = None
    if len(point.velocities):
        velocities = mapped_field(point.velocities, order, count, f'points[{k}].velocities')
    if len(point.accelerations):
        accelerations = mapped_field(point.accelerations, order, count,
                                     f'points[{k}].accelerations')
    return positions, velocities, accelerations
