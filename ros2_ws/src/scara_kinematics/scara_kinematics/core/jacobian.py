"""Geometric Jacobian of the PRRP SCARA, its time derivative, and singularity measures.

Rows (vx, vy, vz, wx, wy, wz) in frame 0, columns in joint order [b1, theta2, theta3, b4].
With L = a3 + a4 and gamma = theta2 + theta3, differentiating the tool position
p = (a1 + a2 c2 + L c_gamma, -(d2 + d3 + b4), b1 + a2 s2 + L s_gamma) gives
    col b1     = (0, 0, 1, 0, 0, 0)
    col theta2 = (-a2 s2 - L s_gamma, 0, a2 c2 + L c_gamma, 0, -1, 0)
    col theta3 = (-L s_gamma, 0, L c_gamma, 0, -1, 0)
    col b4     = (0, -1, 0, 0, 0, 0)
(both revolute axes are -y0). The four independent task rows (vx, vy, vz, wy)
form a square Jr. Expanding det Jr along the b1 column (only vz has its 1),
then along the b4 column (only vy has its -1):
    det Jr = det [[-a2 s2 - L s_gamma, -L s_gamma], [-1, -1]] = a2 sin theta2.
So this arm is singular where sin theta2 = 0 (the upper arm along x0), not where
sin theta3 = 0 as DESIGN §1 and the seed say: the rail b1 lies in the arm's
plane and supplies z, so x at fixed gamma rests on the shoulder alone
(dx = -a2 s2 dtheta2). It is also where the two IK branches merge.
Any other arm of the class answers from its chain (``model.chain``,
core.chain_kinematics): the same shapes, its task rows (vx, vy, vz, u . w) and its own
planar arm's measures (core.singularity).
"""
from __future__ import annotations

import math

import numpy as np

from .model import KinematicModel

#: Rows of the geometric Jacobian that are independent for this arm: vx, vy, vz, wy.
TASK_ROWS = (0, 1, 2, 4)


def jacobian(model: KinematicModel, q) -> np.ndarray:
    """6x4 geometric Jacobian in frame 0 (rows vx vy vz wx wy wz)."""
    if model.chain is not None:
        return model.chain.jacobian(q)
    theta2 = q[1] + model.theta2_offset
    gamma = theta2 + q[2] + model.theta3_offset
    forearm = model.forearm
    lsg = forearm * math.sin(gamma)
    lcg = forearm * math.cos(gamma)
    a2 = model.a2
    return np.array([
        [0.0, -a2 * math.sin(theta2) - lsg, -lsg, 0.0],
        [0.0, 0.0, 0.0, -1.0],
        [1.0, a2 * math.cos(theta2) + lcg, lcg, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, -1.0, -1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
    ])


def jacobian_dot(model: KinematicModel, q, qd) -> np.ndarray:
    """dJ/dt (6x4, frame 0) at positions q and velocities qd."""
    if model.chain is not None:
        return model.chain.jacobian_dot(q, qd)
    theta2 = q[1] + model.theta2_offset
    gamma = theta2 + q[2] + model.theta3_offset
    w2 = qd[1]
    wg = qd[1] + qd[2]
    forearm = model.forearm
    lcg = forearm * math.cos(gamma) * wg
    lsg = forearm * math.sin(gamma) * wg
    a2 = model.a2
    return np.array([
        [0.0, -a2 * math.cos(theta2) * w2 - lcg, -lcg, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, -a2 * math.sin(theta2) * w2 - lsg, -lsg, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
    ])


def jacobian_tool(model: KinematicModel, q) -> np.ndarray:
    """6x4 Jacobian in the tool frame: both blocks rotated by R^T (Pinocchio's LOCAL)."""
    if model.chain is not None:
        rotation_t = model.chain.tool(q)[:3, :3].T
        j = model.chain.jacobian(q)
        return np.vstack((rotation_t @ j[:3], rotation_t @ j[3:]))
    theta2 = q[1] + model.theta2_offset
    gamma = theta2 + q[2] + model.theta3_offset
    c, s = math.cos(gamma), math.sin(gamma)
    rotation_t = np.array([[c, 0.0, s], [-s, 0.0, c], [0.0, -1.0, 0.0]])
    j = jacobian(model, q)
    return np.vstack((rotation_t @ j[:3], rotation_t @ j[3:]))


def task_jacobian(model: KinematicModel, q) -> np.ndarray:
    """4x4: the rows of the tool's task velocity (xdot, ydot, zdot, gamma dot); on the seed
    (vx, vy, vz, -wy), as gamma dot = -wy."""
    if model.chain is not None:
        return model.chain.task_jacobian(q)
    j = jacobian(model, q)
    return np.vstack([j[:3], -j[4]])


def task_jacobian_dot(model: KinematicModel, q, qd) -> np.ndarray:
    """d/dt of task_jacobian."""
    if model.chain is not None:
        return model.chain.task_jacobian_dot(q, qd)
    j_dot = jacobian_dot(model, q, qd)
    return np.vstack([j_dot[:3], -j_dot[4]])


def manipulability(model: KinematicModel, q) -> float:
    """Yoshikawa's sqrt(det(Jr Jr^T)) = |det Jr| of the task rows (vx vy vz wy) = a2 |s2|."""
    if model.chain is not None:
        return model.chain.singularity.manipulability(q)
    return model.a2 * abs(math.sin(q[1] + model.theta2_offset))


def condition_number(model: KinematicModel, q) -> float:
    """2-norm condition number of the task rows (inf at a singularity)."""
    if model.chain is not None:
        return model.chain.singularity.condition_number(q)
    singular = np.linalg.svd(jacobian(model, q)[TASK_ROWS, :], compute_uv=False)
    return math.inf if singular[-1] <= 1e-15 * singular[0] else float(singular[0] / singular[-1])


def near_singular(model: KinematicModel, q, threshold: float) -> bool:
    """True when |sin theta2| < threshold, i.e. manipulability < a2 * threshold (another
    arm: below ``threshold`` of its largest)."""
    if model.chain is not None:
        return model.chain.singularity.near_singular(q, threshold)
    return abs(math.sin(q[1] + model.theta2_offset)) < threshold
