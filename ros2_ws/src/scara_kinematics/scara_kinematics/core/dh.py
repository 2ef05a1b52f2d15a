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


def joint_frames(description: RobotDescription, q: np.ndarray,
                 chain: list[np.ndarray] | None = None) -> list[np.ndarray]:
    """The frame each joint moves along the z axis of, in frame 0: frame k-1 (standard DH)
    or frame k (modified); ``chain``: dh_chain's transforms at q, if already computed."""
    chain = dh_chain(description, q) if chain is None else chain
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


def link_transforms(convention: str, theta: np.ndarray, d: np.ndarray, a: float,
                    alpha: float) -> np.ndarray:
    """(N, 4, 4): A_k of one row of the table for N values of theta_k and d_k at once."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    out = np.zeros(theta.shape + (4, 4))
    out[..., 3, 3] = 1.0
    if convention == MODIFIED:  # Rx(alpha) Tx(a) Rz(theta) Tz(d)
        out[..., 0, 0], out[..., 0, 1], out[..., 0, 3] = ct, -st, a
        out[..., 1, 0], out[..., 1, 1], out[..., 1, 2], out[..., 1, 3] = (
            st * ca, ct * ca, -sa, -sa * d)
        out[..., 2, 0], out[..., 2, 1], out[..., 2, 2], out[..., 2, 3] = (
            st * sa, ct * sa, ca, ca * d)
        return out
    # Rz(theta) Tz(d) Tx(a) Rx(alpha)
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2], out[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2], out[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    out[..., 2, 1], out[..., 2, 2], out[..., 2, 3] = sa, ca, d
    return out


def dh_chain_batch(description: RobotDescription, q) -> list[np.ndarray]:
    """dh_chain over N joint vectors (N, 4): the transforms 0T1 .. 0T4, (N, 4, 4) each."""
    q = np.asarray(q, dtype=float)
    current = np.broadcast_to(np.eye(4), (q.shape[0], 4, 4))
    transforms = []
    for k in range(4):
        revolute = description.joint_types[k] == REVOLUTE
        theta = description.dh_theta[k] + (q[:, k] if revolute else 0.0 * q[:, k])
        d = description.dh_d[k] + (0.0 * q[:, k] if revolute else q[:, k])
        current = current @ link_transforms(description.dh_convention, theta, d,
                                            float(description.dh_a[k]),
                                            float(description.dh_alpha[k]))
        transforms.append(current)
    return transforms


def chain_jacobian_batch(description: RobotDescription, q) -> np.ndarray:
    """chain_jacobian over N joint vectors: (N, 6, 4)."""
    q = np.asarray(q, dtype=float)
    chain = dh_chain_batch(description, q)
    if description.dh_convention == MODIFIED:
        frames = chain
    else:
        frames = [np.broadcast_to(np.eye(4), (q.shape[0], 4, 4))] + chain[:3]
    tool = chain[-1][:, :3, 3]
    j = np.zeros((q.shape[0], 6, 4))
    for k, frame in enumerate(frames):
        z, origin = frame[:, :3, 2], frame[:, :3, 3]
        if description.joint_types[k] == REVOLUTE:
            j[:, :3, k] = np.cross(z, tool - origin)
            j[:, 3:, k] = z
        else:
            j[:, :3, k] = z
    return j
