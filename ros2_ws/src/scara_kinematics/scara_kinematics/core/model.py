"""The kinematic model: the description's geometry as plain floats for the closed forms.

Built once from a RobotDescription (like a Pinocchio ``Model``); the free
functions in ``forward``, ``inverse`` and ``jacobian`` take it as first argument.
For the seed's PRRP (``description.seed_shaped``) they are the hand-derived closed
forms; for every other arm of the class ``chain`` holds its ChainKinematics
(core.chain_kinematics) and they answer from it, in the same shapes.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scara_description.core.description import RobotDescription
from scara_description.core.limits import JointLimits

from .chain_kinematics import ChainKinematics


@dataclasses.dataclass(frozen=True, eq=False)
class KinematicModel:
    """Closed-form geometry of the PRRP arm (m, rad).

    With b1 = q1 + d1, theta2 = q2 + theta_off2, theta3 = q3 + theta_off3,
    b4 = q4 + d4 and gamma = theta2 + theta3, the tool is at
    p = (a1 + a2 c2 + (a3 + a4) c_gamma, -(d2 + d3 + b4), b1 + a2 s2 + (a3 + a4) s_gamma).
    """

    description: RobotDescription
    a1: float
    a2: float
    a3: float
    a4: float
    forearm: float  # a3 + a4: elbow axis to tool along the forearm (m)
    y_offset: float  # d2 + d3
    b1_offset: float  # d1
    b4_offset: float  # d4
    theta2_offset: float
    theta3_offset: float
    limits: JointLimits
    revolute: np.ndarray  # bool mask
    #: the chain's routes, for an arm the closed forms do not hold for (None on the seed)
    chain: ChainKinematics | None = None


def kinematic_model(description: RobotDescription, chain: bool | None = None
                    ) -> KinematicModel:
    """Build the kinematic model of a validated description: the closed forms for the
    seed's PRRP, the chain's routes for any other arm (``chain=True`` forces them, a
    second route on the seed)."""
    if chain is None:
        chain = not description.seed_shaped
    a = description.dh_a
    d = description.dh_d
    theta = description.dh_theta
    return KinematicModel(
        description=description,
        a1=float(a[0]), a2=float(a[1]), a3=float(a[2]), a4=float(a[3]),
        forearm=float(a[2] + a[3]),
        y_offset=float(d[1] + d[2]), b1_offset=float(d[0]), b4_offset=float(d[3]),
        theta2_offset=float(theta[1]), theta3_offset=float(theta[2]),
        limits=description.limits,
        revolute=description.is_revolute,
        chain=ChainKinematics(description) if chain else None,
    )
