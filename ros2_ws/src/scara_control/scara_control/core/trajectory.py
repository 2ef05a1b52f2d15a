"""Joint trajectories interpolated in time, as ros2_control's joint trajectory controller does.

The points (time_from_start, positions[, velocities[, accelerations]]) are
joined by one polynomial per segment and joint, starting from the state the
controller had when the trajectory arrived:
- quintic when every point gives accelerations (position, velocity and
  acceleration continuous),
- cubic when every point gives velocities,
- linear when only positions are given.
After the last point the trajectory holds it at rest.
No rclpy import here.
"""
from __future__ import annotations

import numpy as np


class TrajectoryError(ValueError):
    """A trajectory cannot be followed; the message says why."""


def _quintic(p0, v0, a0, p1, v1, a1, T: float) -> np.ndarray:
    d = p1 - p0
    return np.array([
        p0, v0, 0.5 * a0,
        (20 * d - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T * T) / (2 * T ** 3),
        (-30 * d + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T * T) / (2 * T ** 4),
        (12 * d - 6 * (v1 + v0) * T + (a1 - a0) * T * T) / (2 * T ** 5)])


def _cubic(p0, v0, p1, v1, T: float) -> np.ndarray:
    d = p1 - p0
    zero = np.zeros_like(p0)
    return np.array([p0, v0, (3 * d - (2 * v0 + v1) * T) / (T * T),
                     (-2 * d + (v0 + v1) * T) / T ** 3, zero, zero])


def _linear(p0, p1, T: float) -> np.ndarray:
    zero = np.zeros_like(p0)
    return np.array([p0, (p1 - p0) / T, zero, zero, zero, zero])


class JointTrajectorySpline:
    """Spline through ``positions`` (n x 4) at ``times`` (s from start), from ``start``.

    ``start`` is the (q, qd, qdd) at time 0; a first point at time 0 replaces it.
    """

    def __init__(self, times, positions, velocities=None, accelerations=None,
                 start=None) -> None:
        times = np.asarray(times, dtype=float)
        positions = np.asarray(positions, dtype=float).reshape(-1, 4)
        if len(times) == 0 or len(times) != len(positions):
            raise TrajectoryError(f'{len(times)} times for {len(positions)} points')
        if not np.isfinite(times).all() or times[0] < 0 or (np.diff(times) <= 0).any():
            raise TrajectoryError(f'time_from_start {times.tolist()}: must start at >= 0 s '
                                  'and increase strictly')
        n = len(times)
        velocities = None if velocities is None else np.asarray(velocities, float).reshape(n, 4)
        accelerations = (None if accelerations is None
                         else np.asarray(accelerations, float).reshape(n, 4))
        if accelerations is not None and velocities is None:
            raise TrajectoryError('accelerations given without velocities')
        self.degree = 5 if accelerations is not None else 3 if velocities is not None else 1
        zero = np.zeros((n, 4))
        v = zero if velocities is None else velocities
        a = zero if accelerations is None else accelerations
        if start is None or times[0] == 0.0:
            knots = times
            p_all, v_all, a_all = positions, v, a
        else:
            q0, qd0, qdd0 = (np.asarray(x, dtype=float) for x in start)
            knots = np.concatenate(([0.0], times))
            p_all = np.vstack([q0, positions])
            v_all = np.vstack([qd0, v])
            a_all = np.vstack([qdd0, a])
        self.knots = knots
        self.final = p_all[-1].copy()
        self.duration = float(knots[-1])
        self.coefficients = []
        for k in range(len(knots) - 1):
            T = knots[k + 1] - knots[k]
            if self.degree == 5:
                c = _quintic(p_all[k], v_all[k], a_all[k], p_all[k + 1], v_all[k + 1],
                             a_all[k + 1], T)
            elif self.degree == 3:
                c = _cubic(p_all[k], v_all[k], p_all[k + 1], v_all[k + 1], T)
            else:
                c = _linear(p_all[k], p_all[k + 1], T)
            self.coefficients.append(c)

    def sample(self, t: float):
        """(q, qd, qdd) at ``t`` s from the start (before it: the first knot at rest)."""
        zero = np.zeros(4)
        if t >= self.duration or not self.coefficients:
            return self.final, zero, zero
        if t <= 0.0:
            c = self.coefficients[0]
            return c[0], c[1], 2.0 * c[2]
        k = int(np.searchsorted(self.knots, t, side='right')) - 1
        c = self.coefficients[k]
        u = t - self.knots[k]
        q = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))))
        qd = c[1] + u * (2 * c[2] + u * (3 * c[3] + u * (4 * c[4] + u * 5 * c[5])))
        qdd = 2 * c[2] + u * (6 * c[3] + u * (12 * c[4] + u * 20 * c[5]))
        return q, qd, qdd
