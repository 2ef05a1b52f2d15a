"""Message fields to checked arrays in joint order (mapped by name), for the nodes."""
from __future__ import annotations

import numpy as np
from scara_kinematics.joint_state import JointStateReader
from scara_kinematics.joint_state import mapped_field as _field


def read_setpoint(reader: JointStateReader, msg) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd) of a JointSetpoint; all three fields are required."""
    order = reader.order(msg.name)
    count = len(msg.name)
    return (_field(msg.position, order, count, 'position'),
            _field(msg.velocity, order, count, 'velocity'),
            _field(msg.acceleration, order, count, 'acceleration'))


def read_trajectory_point(order, count: int, point, k: int):
    """(positions, velocities | None, accelerations | None) of JointTrajectoryPoint ``k``."""
    positions = _field(point.positions, order, count, f'points[{k}].positions')
    velocities = accelerations = None
    if len(point.velocities):
        velocities = _field(point.velocities, order, count, f'points[{k}].velocities')
    if len(point.accelerations):
        accelerations = _field(point.accelerations, order, count, f'points[{k}].accelerations')
    return positions, velocities, accelerations
