"""The Pinocchio twin of the robot, built programmatically from the description.

Standard DH: each transform splits as A_k = J_k(q_k) F_k, with J_k = Rz(q_k) (revolute)
or Tz(q_k) (prismatic) and the fixed part F_k = Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k)
at the joint's zero (Rz and Tz commute). Joint k sits at DH frame k-1, placed at
F_{k-1} on joint k-1; link k's body and DH frame k sit at F_k on joint k.
Modified DH: A_k = B_k J_k(q_k) E_k with B_k = Rx(alpha_{k-1}) Tx(a_{k-1}) and
E_k = Rz(theta_k) Tz(d_k): joint k is placed at E_{k-1} B_k on joint k-1, and link k's
body and DH frame k sit at E_k on it.
Frames ``frame1``..``frame4`` are the DH frames; the tool frame is frame 4.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin
from scara_description.core.description import REVOLUTE, RobotDescription
from scara_description.core.scara_class import MODIFIED, rot_x, rot_z, translation

from .dh import dh_transform


def _se3(matrix: np.ndarray) -> pin.SE3:
    return pin.SE3(np.array(matrix[:3, :3]), np.array(matrix[:3, 3]))


def body_placement(description: RobotDescription, k: int) -> np.ndarray:
    """DH frame k+1 (k = 0..3) in the frame of Pinocchio's joint k+1 (4x4): what follows the
    joint's motion in its row, Rz(theta) Tz(d) Tx(a) Rx(alpha) (standard) or Rz(theta)
    Tz(d) (modified). Link k+1's inertia is given in DH frame k+1, so it sits there."""
    d = description
    if d.dh_convention == MODIFIED:
        return rot_z(d.dh_theta[k]) @ translation(z=d.dh_d[k])
    return dh_transform(d.dh_theta[k], d.dh_d[k], d.dh_a[k], d.dh_alpha[k])


def build_pinocchio_model(description: RobotDescription) -> pin.Model:
    """A pin.Model with joints, inertias, limits, gravity and DH frames of the robot."""
    model = pin.Model()
    model.name = 'scara'
    modified = description.dh_convention == MODIFIED
    parent = 0
    placement = pin.SE3.Identity()  # of the next joint, on its parent
    for k, name in enumerate(description.joint_names):
        if modified:  # B_k before the joint
            placement = placement * _se3(rot_x(description.dh_alpha[k])
                                         @ translation(x=description.dh_a[k]))
        fixed = _se3(body_placement(description, k))
        joint = pin.JointModelRZ() if description.joint_types[k] == REVOLUTE \
            else pin.JointModelPZ()
        joint_id = model.addJoint(
            parent, joint, placement, name,
            np.array([description.effort_limit[k]]),
            np.array([description.velocity_limit[k]]),
            np.array([description.lower[k]]), np.array([description.upper[k]]))
        inertia = pin.Inertia(float(description.mass[k]), np.array(description.com[k]),
                              np.array(description.inertia[k]))
        model.appendBodyToJoint(joint_id, inertia, fixed)
        model.addFrame(pin.Frame(f'frame{k + 1}', joint_id, fixed, pin.FrameType.OP_FRAME))
        parent, placement = joint_id, fixed
    model.addFrame(pin.Frame(description.tool_frame, parent, placement,
                             pin.FrameType.OP_FRAME))
    model.gravity.linear = np.array(description.gravity)
    return model
