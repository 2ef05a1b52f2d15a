"""The DH chain as the conventions define it, written out for the tests (a second route to
scara_kinematics.core.dh, which the suite computes with): no code of the suite in it."""
from __future__ import annotations

import math

import numpy as np


def _rz(t: float) -> np.ndarray:
    return np.array([[math.cos(t), -math.sin(t), 0, 0], [math.sin(t), math.cos(t), 0, 0],
                     [0, 0, 1, 0], [0, 0, 0, 1]])


def _rx(t: float) -> np.ndarray:
    return np.array([[1, 0, 0, 0], [0, math.cos(t), -math.sin(t), 0],
                     [0, math.sin(t), math.cos(t), 0], [0, 0, 0, 1]])


def _move(x: float = 0.0, z: float = 0.0) -> np.ndarray:
    m = np.eye(4)
    m[0, 3], m[2, 3] = x, z
    return m


def dh_product(robot, q) -> np.ndarray:
    """0T4 of ``robot`` at joint positions ``q``: standard A_k = Rz(theta) Tz(d) Tx(a)
    Rx(alpha), modified (Craig's) A_k = Rx(alpha_{k-1}) Tx(a_{k-1}) Rz(theta_k) Tz(d_k); a
    revolute joint adds q_k to theta_k, a prismatic one to d_k."""
    total = np.eye(4)
    for k in range(4):
        revolute = robot.joint_types[k] == 'revolute'
        theta = robot.dh_theta[k] + (q[k] if revolute else 0.0)
        d = robot.dh_d[k] + (0.0 if revolute else q[k])
        a, alpha = robot.dh_a[k], robot.dh_alpha[k]
        if robot.dh_convention == 'modified':
            total = total @ _rx(alpha) @ _move(x=a) @ _rz(theta) @ _move(z=d)
        else:
            total = total @ _rz(theta) @ _move(z=d) @ _move(x=a) @ _rx(alpha)
    return total
