"""The DH chain product, in either convention (a second route to the closed-form FK),
and the geometric Jacobian of any arm of the SCARA class read from it.

Standard DH: A_k = Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k), joint k moving along z_{k-1}.
Modified (Craig's): row k holds a_{k-1}, alpha_{k-1}, d_k, theta_k and
A_k = Rx(alpha_{k-1}) Tx(a_{k-1}) Rz(theta_k) Tz(d_k), joint k moving along z_k.
A revolute joint adds q_k to theta_k, a prismatic one to d_k.
"""
from __future__ import annotations

import math

import numpy as np
from scara_description.core.description import REVOLUTE, RobotDescription
from scara_description.core.scara_class import MODIFIED, link_transform


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """A = Rz(theta) Tz(d) Tx(a) Rx(alpha), a 4x4 homogeneous transform (standard DH)."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def _row(description: RobotDescription, k: int, q: np.ndarray) -> tuple[float, float]:
    """(theta_k, d_k) of row k with joint k's motion in it."""
    revolute = description.joint_types[k] == REVOLUTE
    return (description.dh_theta[k] + (q[k] if revolute else 0.0),
            description.dh_d[k] + (0.0 if revolute else q[k]))


def dh_chain(description: RobotDescription, q: np.ndarray) -> list[np.ndarray]:
    """Transforms 0T1 .. 0T4 of the chain at joint positions q (m | rad)."""
    q = np.asarray(q, dtype=float)
    transforms = []
    current = np.eye(4)
    for k in range(4):
        theta, d = _row(description, k, q)
        if description.dh_convention == MODIFIED:
            step = link_transform(MODIFIED, theta, d, description.dh_a[k],
                                  description.dh_alpha[k])
        else:
            step = dh_transform(theta, d, description.dh_a[k], description.dh_alpha[k])
        current = current @ step
        transforms.append(current)
    return transforms


def joint_frames(description: RobotDescription, q: np.ndarray) -> list[np.ndarray]:
    """The frame each joint moves along the z axis of, in frame 0: frame k-1 (standard DH)
    or frame k (modified)."""
    chain = dh_chain(description, q)
    if description.dh_convention == MODIFIED:
        return chain
    return [np.eye(4)] + chain[:3]


def chain_jacobian(description: RobotDescription, q: np.ndarray) -> np.ndarray:
    """6x4 geometric Jacobian of the tool (DH frame 4) in frame 0, rows (vx vy vz wx wy wz):
    a revolute column is (z x (p - o), z), a prismatic one (z, 0), with z and o the axis
    and origin of the joint's frame and p the tool's origin."""
    q = np.asarray(q, dtype=float)
    tool = dh_chain(description, q)[-1][:3, 3]
    columns = []
    for k, frame in enumerate(joint_frames(description, q)):
        z, origin = frame[:3, 2], frame[:3, 3]
        if description.joint_types[k] == REVOLUTE:
            columns.append(np.concatenate([np.cross(z, tool - origin), z]))
        else:
            columns.append(np.concatenate([z, np.zeros(3)]))
    return np.array(columns).T
