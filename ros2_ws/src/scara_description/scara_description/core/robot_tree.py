"""The robot as a tree of links and joints, as the URDF and /tf name them. No rclpy here.

Links: the base frame (``base_link``), ``link1`` .. ``link4`` (the frame joint k moves)
and the tool frame (``tool0``, DH frame 4). A joint's motion is a turn about, or a slide
along, its frame's z axis, so each DH transform splits into a fixed part and the motion:
- standard DH, A_k = Rz(theta_k + q) Tz(d_k) Tx(a_k) Rx(alpha_k) = Rz(q) F_k with
  F_k = Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k) (Tz(q) F_k for a prismatic joint): link k
  is DH frame k-1 moved by q_k, joint k+1's origin on it is F_k (xyz = (a cos theta,
  a sin theta, d), rpy = (alpha, 0, theta)), DH frame k sits at F_k on link k, and
  ``tool0`` is fixed at F_4 on ``link4``;
- modified DH (Craig's), A_k = Rx(alpha_{k-1}) Tx(a_{k-1}) Rz(theta_k) Tz(d_k) Rz(q)
  (Tz(q) for a prismatic joint): joint k's origin on its parent is that fixed part B_k,
  link k is DH frame k itself, and ``tool0`` coincides with ``link4``.
core.urdf writes these joints; nodes.state_publisher publishes their transforms.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from .description import REVOLUTE, RobotDescription
from .rotations import quaternion_multiply, rpy_quaternion
from .scara_class import MODIFIED, link_transform


def rotation_rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) with rotation = Rz(yaw) Ry(pitch) Rx(roll) (URDF's convention);
    at pitch = +-pi/2 the roll is taken 0."""
    r = np.asarray(rotation, dtype=float)
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if math.hypot(r[0, 0], r[1, 0]) < 1e-12:
        return 0.0, pitch, math.atan2(-r[0, 1], r[1, 1])
    return (math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0]))


def fixed_part(description: RobotDescription, k: int) -> np.ndarray:
    """Row k's transform at q_k = 0 (4x4): F_k (standard) or B_k (modified)."""
    d = description
    return link_transform(d.dh_convention, float(d.dh_theta[k]), float(d.dh_d[k]),
                          float(d.dh_a[k]), float(d.dh_alpha[k]))


def dh_frame_on_link(description: RobotDescription, k: int) -> np.ndarray:
    """DH frame k+1 (k = 0..3) in link k+1's frame: F_{k+1} (standard) or the identity."""
    if description.dh_convention == MODIFIED:
        return np.eye(4)
    return fixed_part(description, k)


def _origin(matrix: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:
    xyz = tuple(float(v) for v in matrix[:3, 3])
    return xyz, rotation_rpy(matrix[:3, :3])


@dataclasses.dataclass(frozen=True)
class TreeJoint:
    """One joint of the tree: its kind, the links it joins and its origin on the parent."""

    name: str
    kind: str  # revolute | prismatic | fixed
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    index: int | None  # the joint's place in joint order; None when fixed


def tree_joints(description: RobotDescription) -> list[TreeJoint]:
    """The four moving joints in joint order, then the tool's fixed joint."""
    d = description
    joints, parent = [], d.base_frame
    for k in range(4):
        kind = 'revolute' if d.joint_types[k] == REVOLUTE else 'prismatic'
        joints.append(TreeJoint(d.joint_names[k], kind, parent, f'link{k + 1}',
                                *_joint_origin(d, k), k))
        parent = f'link{k + 1}'
    joints.append(TreeJoint(f'{d.tool_frame}_joint', 'fixed', parent, d.tool_frame,
                            *_joint_origin(d, 4), None))
    return joints


def _joint_origin(d: RobotDescription, k: int):
    """xyz and rpy of joint k's origin on its parent (k = 4: the tool's): modified DH, row
    k's fixed part B_k (the tool: on link 4 itself); standard, the row before's F_{k-1} in
    the form the seed's URDF has always had, (a cos theta, a sin theta, d), (alpha, 0,
    theta) (joint 1: on the base itself)."""
    if d.dh_convention == MODIFIED:
        return _origin(fixed_part(d, k) if k < 4 else np.eye(4))
    if k == 0:
        return _origin(np.eye(4))
    theta, dk, a, alpha = (float(v) for v in (d.dh_theta[k - 1], d.dh_d[k - 1],
                                              d.dh_a[k - 1], d.dh_alpha[k - 1]))
    return (a * math.cos(theta), a * math.sin(theta), dk), (alpha, 0.0, theta)


def joint_transform(joint: TreeJoint, value: float = 0.0
                    ) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """(translation (m), quaternion (x, y, z, w)) of ``joint.child`` in ``joint.parent`` at
    joint value ``value`` (rad | m; ignored when fixed)."""
    origin = rpy_quaternion(*joint.rpy)
    translation = np.array(joint.xyz, dtype=float)
    if joint.kind == 'revolute':
        half = 0.5 * value
        return translation, quaternion_multiply(origin, (0.0, 0.0, math.sin(half),
                                                         math.cos(half)))
    if joint.kind == 'prismatic':  # along the origin's z axis
        x, y, z, w = origin
        axis = np.array([2.0 * (x * z + y * w), 2.0 * (y * z - x * w),
                         1.0 - 2.0 * (x * x + y * y)])
        return translation + value * axis, origin
    return translation, origin
