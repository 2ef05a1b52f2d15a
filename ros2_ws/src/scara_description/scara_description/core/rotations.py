"""Rotation helpers: quaternions (ROS order x, y, z, w) and the arm's rotation family."""
from __future__ import annotations

import math

import numpy as np

_HALF_SQRT2 = math.sqrt(0.5)
#: Rotation of DH frame 1 in frame 0: Rx(pi/2).
R1 = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
R1.setflags(write=False)


def arm_rotation(angle: float) -> np.ndarray:
    """Rx(pi/2) Rz(angle): the orientation of frames 2..4 (angle = theta2 or gamma)."""
    c = math.cos(angle)
    s = math.sin(angle)
    return np.array([[c, -s, 0.0], [0.0, 0.0, -1.0], [s, c, 0.0]])


def arm_quaternion(angle: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of Rx(pi/2) Rz(angle).

    (w, x, y, z) of Rx(pi/2) is sqrt(1/2) (1, 1, 0, 0); of Rz(angle) it is
    (cos(angle/2), 0, 0, sin(angle/2)); their product is
    sqrt(1/2) (c, c, -s, s) with c, s = cos, sin of angle/2.
    """
    c = _HALF_SQRT2 * math.cos(0.5 * angle)
    s = _HALF_SQRT2 * math.sin(0.5 * angle)
    return (c, -s, s, c)


def quaternion_to_rotation(x: float, y: float, z: float, w: float) -> np.ndarray:
    """Rotation matrix of a unit quaternion (x, y, z, w)."""
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
        [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
        [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
    ])


def rpy_quaternion(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of Rz(yaw) Ry(pitch) Rx(roll) (URDF's rpy)."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def quaternion_multiply(a, b) -> tuple[float, float, float, float]:
    """The Hamilton product a b of quaternions (x, y, z, w): rotation b, then a."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def wrap_angle(angle: float) -> float:
    """Angle wrapped into (-pi, pi]."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def rotation_quaternion(rotation) -> tuple[float, float, float, float]:
    """Unit quaternion (x, y, z, w) of a rotation matrix, w >= 0 (Shepperd's method: the
    largest of the four squares is taken first, so no division by a small number)."""
    r = np.asarray(rotation, dtype=float)
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    squares = (trace, r[0, 0], r[1, 1], r[2, 2])
    k = int(np.argmax(squares))
    if k == 0:
        s = 2.0 * math.sqrt(max(1.0 + trace, 0.0))
        q = (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4
    elif k == 1:
        s = 2.0 * math.sqrt(max(1.0 + r[0, 0] - r[1, 1] - r[2, 2], 0.0))
        q = s / 4, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s
    elif k == 2:
        s = 2.0 * math.sqrt(max(1.0 + r[1, 1] - r[0, 0] - r[2, 2], 0.0))
        q = (r[0, 1] + r[1, 0]) / s, s / 4, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s
    else:
        s = 2.0 * math.sqrt(max(1.0 + r[2, 2] - r[0, 0] - r[1, 1], 0.0))
        q = (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, s / 4, (r[1, 0] - r[0, 1]) / s
    sign = -1.0 if q[3] < 0.0 else 1.0
    norm = math.sqrt(sum(v * v for v in q))
    return tuple(float(sign * v / norm) for v in q)
