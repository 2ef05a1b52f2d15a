"""The Pinocchio twin of the robot, built programmatically from the description.

Each DH transform splits as A_k = J_k(q_k) F_k, with J_k = Rz(q_k) (revolute) or
Tz(q_k) (prismatic) and the fixed part F_k = Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k)
at the joint's zero (Rz and Tz commute). Joint k sits at DH frame k-1, placed at
F_{k-1} on joint k-1; link k's body and DH frame k sit at F_k on joint k.
Frames ``frame1``..``frame4`` are the DH frames; the tool frame is frame 4.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin
from scara_description.core.description import REVOLUTE, RobotDescription

from .dh import dh_transform


def _se3(matrix: np.ndarray) -> pin.SE3:
    return pin.SE3(np.array(matrix[:3, :3]), np.array(matrix[:3, 3]))


def build_pinocchio_model(description: RobotDescription) -> pin.Model:
    """A pin.Model with joints, inertias, limits, gravity and DH frames of the robot."""
    model = pin.Model()
    model.name = 'scara'
    parent = 0
    placement = pin.SE3.Identity()
    for k, name in enumerate(description.joint_names):
        joint = pin.JointModelRZ() if description.joint_types[k] == REVOLUTE \
            else pin.JointModelPZ()
        joint_id = model.addJoint(
            parent, joint, placement, name,
            np.array([description.effort_limit[k]]),
            np.array([description.velocity_limit[k]]),
            np.array([description.lower[k]]), np.array([description.upper[k]]))
        fixed = _se3(dh_transform(description.dh_theta[k], description.dh_d[k],
                                  description.dh_a[k], description.dh_alpha[k]))
        inertia = pin.Inertia(float(description.mass[k]), np.array(description.com[k]),
                              np.array(description.inertia[k]))
        model.appendBodyToJoint(joint_id, inertia, fixed)
        model.addFrame(pin.Frame(f'frame{k + 1}', joint_id, fixed, pin.FrameType.OP_FRAME))
        parent, placement = joint_id, fixed
    model.addFrame(pin.Frame(description.tool_frame, parent, placement,
                             pin.FrameType.OP_FRAME))
    model.gravity.linear = np.array(description.gravity)
    return model
