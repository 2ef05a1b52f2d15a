"""Which 4-joint arms are SCARAs: every revolute axis parallel to one axis u, each prismatic
joint along u (a lift) or perpendicular to it (a rail). No rclpy here.

The check reads the DH table at q = 0, in either convention (standard: A_k = Rz(theta_k)
Tz(d_k) Tx(a_k) Rx(alpha_k), joint k moving along z_{k-1}; modified, Craig's: A_k =
Rx(alpha_{k-1}) Tx(a_{k-1}) Rz(theta_k) Tz(d_k), joint k moving along z_k). That is
enough: a revolute joint turns the joints after it about u, which keeps every angle to u,
and a prismatic joint turns nothing. A SCARA also needs two revolute joints at least (its
planar arm) and one lift (its height); an arm that has neither is refused, saying why.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

PRISMATIC = 'prismatic'
REVOLUTE = 'revolute'
STANDARD = 'standard'
MODIFIED = 'modified'
CONVENTIONS = (STANDARD, MODIFIED)
#: |cos| of the angle between two axes: parallel above 1 - ANGLE_TOL, perpendicular below
ANGLE_TOL = 1e-9


class NotAScara(ValueError):
    """An arm outside the SCARA class: the message names the joint and why."""


def rot_x(alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, c, -s, 0.0], [0.0, s, c, 0.0],
                     [0.0, 0.0, 0.0, 1.0]])


def rot_z(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0],
                     [0.0, 0.0, 0.0, 1.0]])


def translation(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = (x, y, z)
    return matrix


def link_transform(convention: str, theta: float, d: float, a: float,
                   alpha: float) -> np.ndarray:
    """A_k of row k of the table (theta and d with the joint's motion in them)."""
    if convention == MODIFIED:  # row k holds a_{k-1}, alpha_{k-1}, d_k, theta_k
        return rot_x(alpha) @ translation(x=a) @ rot_z(theta) @ translation(z=d)
    return rot_z(theta) @ translation(z=d) @ translation(x=a) @ rot_x(alpha)


def joint_axes(convention: str, a, d, alpha, theta) -> np.ndarray:
    """(4, 3): each joint's axis in frame 0 at q = 0."""
    axes, current = [], np.eye(4)
    for k in range(4):
        if convention == MODIFIED:  # joint k moves along z_k, after Rx(alpha) Tx(a)
            current = current @ rot_x(alpha[k]) @ translation(x=a[k])
            axes.append(current[:3, 2].copy())
            current = current @ rot_z(theta[k]) @ translation(z=d[k])
        else:  # joint k moves along z_{k-1}
            axes.append(current[:3, 2].copy())
            current = current @ link_transform(STANDARD, theta[k], d[k], a[k], alpha[k])
    return np.array(axes)


@dataclasses.dataclass(frozen=True)
class ScaraClass:
    """Where an arm sits in the class: u (unit, frame 0), and per joint its role:
    'revolute' (about u, ``sign`` +1 or -1 as its axis is u or -u), 'lift' (along u,
    ``sign`` likewise) or 'rail' (perpendicular to u)."""

    u: tuple[float, float, float]
    roles: tuple[str, ...]
    signs: tuple[int, ...]

    @property
    def arrangement(self) -> str:
        """The joints' roles in one word: R for revolute, L for a lift, P for a rail."""
        return ''.join({'revolute': 'R', 'lift': 'L', 'rail': 'P'}[r] for r in self.roles)


def _axis_text(axis: np.ndarray) -> str:
    return '(' + ', '.join(f'{0.0 if abs(v) < 1e-12 else v:.6g}' for v in axis) + ')'


def classify(types, convention: str, a, d, alpha, theta, names=None) -> ScaraClass:
    """The arm's place in the SCARA class, or NotAScara naming the joint and why."""
    names = list(names) if names is not None else [f'joint{k + 1}' for k in range(4)]
    if convention not in CONVENTIONS:
        raise NotAScara(f'robot.dh.convention = {convention!r}: expected one of '
                        f'{", ".join(CONVENTIONS)}')
    axes = joint_axes(convention, a, d, alpha, theta)
    revolute = [k for k, kind in enumerate(types) if kind == REVOLUTE]
    if len(revolute) < 2:
        raise NotAScara(f'robot.joint_types = {list(types)}: a SCARA has two revolute joints '
                        'at least (its planar arm)')
    u = axes[revolute[0]]
    roles, signs = [], []
    for k, kind in enumerate(types):
        cosine = float(np.dot(axes[k], u))
        joint = f'joint {k + 1} ({names[k]})'
        if kind == REVOLUTE:
            if abs(cosine) < 1.0 - ANGLE_TOL:
                raise NotAScara(
                    f'{joint}: its axis {_axis_text(axes[k])} is not parallel to joint '
                    f'{revolute[0] + 1}\'s {_axis_text(u)} (at q = 0): a SCARA turns every '
                    'revolute joint about one axis')
            roles.append('revolute')
            signs.append(1 if cosine > 0 else -1)
        elif abs(cosine) >= 1.0 - ANGLE_TOL:
            roles.append('lift')
            signs.append(1 if cosine > 0 else -1)
        elif abs(cosine) <= ANGLE_TOL:
            roles.append('rail')
            signs.append(1)
        else:
            raise NotAScara(
                f'{joint}: a prismatic axis {_axis_text(axes[k])} at '
                f'{math.degrees(math.acos(min(1.0, abs(cosine)))):.6g} deg to the revolute '
                f'axis {_axis_text(u)}: a SCARA\'s prismatic joints run along it (a lift) '
                'or perpendicular to it (a rail)')
    if roles.count('lift') != 1:
        raise NotAScara(
            f'robot.joint_types = {list(types)}: {roles.count("lift")} prismatic joints run '
            f'along the revolute axis {_axis_text(u)}; a SCARA has one (its height): '
            f'{", ".join(f"joint {k + 1} {r}" for k, r in enumerate(roles))}')
    return ScaraClass(tuple(float(v) for v in u), tuple(roles), tuple(signs))
