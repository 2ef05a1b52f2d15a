"""Forward kinematics (base frame 0, SI units): the seed's PRRP in closed form, any other
arm of the class from its chain (``model.chain``, core.chain_kinematics)."""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scara_description.core.rotations import R1, arm_quaternion, arm_rotation

from .model import KinematicModel


class Pose(NamedTuple):
    """A frame in the base frame: position (m), rotation matrix, quaternion (x, y, z, w)."""

    position: np.ndarray
    rotation: np.ndarray
    quaternion: tuple[float, float, float, float]


class ToolPose(NamedTuple):
    """The tool (DH frame 4) in frame 0, and the tool angle gamma = theta2 + theta3 (rad)."""

    position: np.ndarray
    rotation: np.ndarray
    quaternion: tuple[float, float, float, float]
    gamma: float


def forward(model: KinematicModel, q) -> ToolPose:
    """Tool pose at joint positions q = [b1 (m), theta2 (rad), theta3 (rad), b4 (m)].

    p = (a1 + a2 c2 + (a3 + a4) c_gamma, -(d2 + d3 + b4), b1 + a2 s2 + (a3 + a4) s_gamma),
    R = Rx(pi/2) Rz(gamma). Another arm: its DH chain, gamma its turn about u.
    """
    if model.chain is not None:
        chain = model.chain
        return ToolPose(*chain.pose(chain.tool(q)), chain.gamma(q))
    theta2 = q[1] + model.theta2_offset
    gamma = theta2 + q[2] + model.theta3_offset
    c_gamma = math.cos(gamma)
    s_gamma = math.sin(gamma)
    forearm = model.forearm
    position = np.array([
        model.a1 + model.a2 * math.cos(theta2) + forearm * c_gamma,
        -(model.y_offset + q[3] + model.b4_offset),
        q[0] + model.b1_offset + model.a2 * math.sin(theta2) + forearm * s_gamma,
    ])
    rotation = np.array([[c_gamma, -s_gamma, 0.0], [0.0, 0.0, -1.0], [s_gamma, c_gamma, 0.0]])
    return ToolPose(position, rotation, arm_quaternion(gamma), gamma)


def frames(model: KinematicModel, q) -> list[Pose]:
    """Poses of DH frames 1..4 in frame 0."""
    if model.chain is not None:
        return [Pose(*model.chain.pose(frame)) for frame in model.chain.frames(q)]
    b1 = q[0] + model.b1_offset
    theta2 = q[1] + model.theta2_offset
    gamma = theta2 + q[2] + model.theta3_offset
    b4 = q[3] + model.b4_offset
    c2, s2 = math.cos(theta2), math.sin(theta2)
    cg, sg = math.cos(gamma), math.sin(gamma)
    y2 = -model.y_offset  # frames 3 and 4 sit d2 + d3 along -y0
    p1 = np.array([model.a1, 0.0, b1])
    # frame 2: through d2 along -y0 and a2 along the upper arm
    p2 = np.array([model.a1 + model.a2 * c2, -model.description.dh_d[1], b1 + model.a2 * s2])
    p3 = np.array([p2[0] + model.a3 * cg, y2, p2[2] + model.a3 * sg])
    p4 = np.array([p3[0] + model.a4 * cg, y2 - b4, p3[2] + model.a4 * sg])
    r2 = arm_rotation(theta2)
    r34 = arm_rotation(gamma)
    q34 = arm_quaternion(gamma)
    return [
        Pose(p1, np.array(R1), arm_quaternion(0.0)),
        Pose(p2, r2, arm_quaternion(theta2)),
        Pose(p3, r34, q34),
        Pose(p4, r34.copy(), q34),
    ]
