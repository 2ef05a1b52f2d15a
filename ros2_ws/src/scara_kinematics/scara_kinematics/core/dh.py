"""Generic standard-DH chain product, a second route to the closed-form FK."""
from __future__ import annotations

import math

import numpy as np
from scara_description.core.description import REVOLUTE, RobotDescription


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """A = Rz(theta) Tz(d) Tx(a) Rx(alpha), a 4x4 homogeneous transform."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def dh_chain(description: RobotDescription, q: np.ndarray) -> list[np.ndarray]:
    """Transforms 0T1 .. 0T4 of the chain at joint positions q (m | rad)."""
    q = np.asarray(q, dtype=float)
    transforms = []
    current = np.eye(4)
    for k, kind in enumerate(description.joint_types):
        theta = description.dh_theta[k] + (q[k] if kind == REVOLUTE else 0.0)
        d = description.dh_d[k] + (q[k] if kind != REVOLUTE else 0.0)
        current = current @ dh_transform(theta, d, description.dh_a[k],
                                         description.dh_alpha[k])
        transforms.append(current)
    return transforms
