"""The robot as a tree of links and joints, as the URDF and /tf name them. No rclpy here.

Links: the base frame (``base_link``), ``link1`` .. ``link4`` (the frame of joint k,
DH frame k-1 moved by q_k) and the tool frame (``tool0``, DH frame 4). Joint k's
origin on its parent is the fixed part of the DH transform before it,
F_{k-1} = Rz(theta) Tz(d) Tx(a) Rx(alpha): xyz = (a cos theta, a sin theta, d),
rpy = (alpha, 0, theta); it then turns (revolute) or slides (prismatic) along its
z axis by q_k. ``tool0`` is fixed at F_4 on ``link4``. core.urdf writes these
joints; nodes.state_publisher publishes their transforms.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from .description import REVOLUTE, RobotDescription
from .rotations import quaternion_multiply, rpy_quaternion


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
    joints = []
    parent, xyz, rpy = d.base_frame, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    for k in range(4):
        kind = 'revolute' if d.joint_types[k] == REVOLUTE else 'prismatic'
        joints.append(TreeJoint(d.joint_names[k], kind, parent, f'link{k + 1}', xyz, rpy, k))
        theta, dk, a, alpha = (float(v) for v in (d.dh_theta[k], d.dh_d[k], d.dh_a[k],
                                                  d.dh_alpha[k]))
        parent = f'link{k + 1}'
        xyz, rpy = (a * math.cos(theta), a * math.sin(theta), dk), (alpha, 0.0, theta)
    joints.append(TreeJoint(f'{d.tool_frame}_joint', 'fixed', parent, d.tool_frame, xyz, rpy,
                            None))
    return joints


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
