"""Reference profiles: q_d(t), qd_d(t), qdd_d(t) in joint order, mutually consistent.

- ``sine``: q0 + A (1 - cos 2 pi f t) per joint, the seed's test (starts at rest at q0);
- ``quintic``: from q0 through joint waypoints, each segment a rest-to-rest quintic
  s(u) = 10 u^3 - 15 u^4 + 6 u^5 over its duration, then holds the last waypoint;
- ``cartesian``: a joint quintic from q0 to the first tool waypoint (x, y, z, gamma),
  then the same quintic along straight lines in tool coordinates through the others,
  solved by the analytic IK; the elbow branch is kept continuous (the solution
  nearest the previous sample), qd = Jr^-1 xd and qdd = Jr^-1 (xdd - Jr' qd) with Jr
  the task rows (xdot, ydot, zdot, gamma dot) of the Jacobian (jacobian.task_jacobian:
  on the seed (vx, vy, vz, -wy); on any other arm gamma is its turn about u);
- ``excitation``: the finite Fourier series of core.excitation (for identification),
  reached from q0 by a quintic, then repeated; periodic, at rest at each period's ends;
- ``hold``: q0 at rest.
``check_profile`` samples a profile on the publishing grid and refuses one that
leaves the joint or velocity limits, or the acceleration limits of a profile that
has them (ProfileError, with when and which joint).
No rclpy import here.
"""
from __future__ import annotations

import math

import numpy as np
from scara_description.core.description import RobotDescription
from scara_description.core.limits import LIMIT_TOLERANCE
from scara_kinematics.core.forward import forward
from scara_kinematics.core.inverse import joint_distance, solve_position_gamma
from scara_kinematics.core.jacobian import task_jacobian, task_jacobian_dot
from scara_kinematics.core.model import kinematic_model

from .excitation import DEFAULT_ACCELERATION, ExcitationError, excitation_series

PROFILES = ('sine', 'quintic', 'cartesian', 'excitation', 'hold')
_ZERO = np.zeros(4)


class ProfileError(ValueError):
    """A profile cannot be followed (bad parameters, limits, reach); the message says why."""


class HoldProfile:
    """Stay at ``position`` at rest."""

    duration = 0.0

    def __init__(self, position) -> None:
        self.position = np.array(position, dtype=float)

    def sample(self, t: float):
        return self.position, _ZERO, _ZERO


class SineProfile:
    """q0 + A (1 - cos 2 pi f t): starts at rest at q0, period 1/f."""

    def __init__(self, q0, amplitude, frequency: float) -> None:
        self.q0 = np.array(q0, dtype=float)
        self.amplitude = _joint_array(amplitude, 'sine.amplitude')
        if not (math.isfinite(frequency) and frequency > 0):
            raise ProfileError(f'sine.frequency = {frequency}: expected a positive number (Hz)')
        self.omega = 2.0 * math.pi * frequency
        self.duration = 1.0 / frequency  # one period shows every value it takes

    def sample(self, t: float):
        w = self.omega
        c, s = math.cos(w * t), math.sin(w * t)
        a = self.amplitude
        return self.q0 + a * (1.0 - c), a * (w * s), a * (w * w * c)


def _quintic(u: float) -> tuple[float, float, float]:
    """Rest-to-rest blend s(u), s'(u), s''(u) on [0, 1]."""
    u = min(max(u, 0.0), 1.0)
    u2 = u * u
    return (u2 * u * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * (1.0 - u) ** 2,
            60.0 * u * (1.0 - u) * (1.0 - 2.0 * u))


class _Segments:
    """Rest-to-rest quintic segments through ``points`` (first = start) with durations."""

    def __init__(self, points: np.ndarray, durations: np.ndarray, what: str) -> None:
        if len(durations) != len(points) - 1:
            raise ProfileError(f'{what}.durations: expected {len(points) - 1} values (one per '
                               f'waypoint), got {len(durations)}')
        if not (np.isfinite(durations).all() and (durations > 0).all()):
            raise ProfileError(f'{what}.durations = {durations.tolist()}: expected positive '
                               'seconds')
        self.points = points
        self.durations = durations
        self.ends = np.cumsum(durations)
        self.duration = float(self.ends[-1])

    def sample(self, t: float):
        if t >= self.duration:
            return self.points[-1], _ZERO, _ZERO
        k = int(np.searchsorted(self.ends, t, side='right'))
        start = self.ends[k - 1] if k else 0.0
        T = self.durations[k]
        s, ds, dds = _quintic((t - start) / T)
        delta = self.points[k + 1] - self.points[k]
        return self.points[k] + s * delta, (ds / T) * delta, (dds / (T * T)) * delta


def _waypoints(values, what: str) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.size == 0 or values.size % 4:
        raise ProfileError(f'{what}.waypoints: expected 4 values per waypoint, got '
                           f'{values.size}')
    if not np.isfinite(values).all():
        raise ProfileError(f'{what}.waypoints: not all finite')
    return values.reshape(-1, 4)


class QuinticProfile:
    """From q0 through joint waypoints (flat, 4 per waypoint), rest at each."""

    def __init__(self, q0, waypoints, durations) -> None:
        points = np.vstack([np.asarray(q0, dtype=float), _waypoints(waypoints, 'quintic')])
        self.segments = _Segments(points, np.asarray(durations, dtype=float), 'quintic')
        self.duration = self.segments.duration

    def sample(self, t: float):
        return self.segments.sample(t)


class CartesianProfile:
    """From q0 to the first tool waypoint in joint space (the arm may start stretched,
    where no tool-space line can leave), then straight lines in tool space (x, y, z,
    gamma) through the other waypoints, by IK with the branch kept continuous."""

    def __init__(self, description: RobotDescription, q0, waypoints, durations) -> None:
        self.model = kinematic_model(description)
        self.q0 = q0 = np.asarray(q0, dtype=float)
        targets = _waypoints(waypoints, 'cartesian')
        durations = np.asarray(durations, dtype=float)
        if len(durations) != len(targets):
            raise ProfileError(f'cartesian.durations: expected {len(targets)} values (one per '
                               f'waypoint), got {len(durations)}')
        # gamma is an angle: unwrap each target onto the previous so the path turns the short way
        previous = forward(self.model, q0).gamma
        for k in range(len(targets)):
            targets[k, 3] = previous + math.remainder(targets[k, 3] - previous, 2 * math.pi)
            previous = targets[k, 3]
        solutions, excess = solve_position_gamma(self.model, *targets[0].tolist())
        if not solutions:
            raise ProfileError(f'cartesian: the first waypoint {targets[0].tolist()} is out of '
                               f'reach by {excess:.3g} m')
        first = min(solutions, key=lambda s: joint_distance(self.model, s, q0))
        self.approach = _Segments(np.vstack([q0, first]), durations[:1], 'cartesian')
        self.lines = (_Segments(targets, durations[1:], 'cartesian') if len(targets) > 1
                      else None)
        self.t_first = float(durations[0])
        self.duration = float(durations.sum())
        self.previous = q0

    def restart(self) -> None:
        self.previous = self.q0

    def sample(self, t: float):
        if t < self.t_first or self.lines is None:
            q, qd, qdd = self.approach.sample(t)
            self.previous = q
            return q, qd, qdd
        t_line = t - self.t_first
        x, xd, xdd = self.lines.sample(t_line)
        solutions, excess = solve_position_gamma(self.model, *x.tolist())
        if not solutions:
            raise ProfileError(f'cartesian: tool point {np.round(x, 6).tolist()} at t = '
                               f'{t:.3f} s is out of reach by {excess:.3g} m')
        q = min(solutions, key=lambda s: joint_distance(self.model, s, self.previous))
        self.previous = q
        jr = task_jacobian(self.model, q)
        try:
            qd = np.linalg.solve(jr, xd)
            qdd = np.linalg.solve(jr, xdd - task_jacobian_dot(self.model, q, qd) @ qd)
        except np.linalg.LinAlgError:
            raise ProfileError(f'cartesian: singular arm (its planar arm stretched or '
                               f'folded) at t = {t:.3f} s, q = {np.round(q, 6).tolist()}'
                               ) from None
        return q, qd, qdd


class ExcitationProfile:
    """From q0 to the start of the excitation series by a quintic (within ``scale`` of
    the velocity and acceleration limits, at least 1 s), then the series, repeated."""

    def __init__(self, description: RobotDescription, q0, harmonics: int, base_frequency: float,
                 acceleration, scale: float) -> None:
        try:
            self.series = excitation_series(description, harmonics, base_frequency,
                                            acceleration, scale)
        except ExcitationError as error:
            raise ProfileError(str(error)) from None
        self.acceleration_limit = np.asarray(acceleration, dtype=float)
        start = self.series.sample(0.0)[0]
        distance = np.abs(start - q0)  # a quintic peaks at 1.875 d / T and 5.7735 d / T^2
        self.approach = max(1.0, float(np.max(1.875 * distance
                                              / (scale * description.velocity_limit))),
                            math.sqrt(float(np.max(5.7735 * distance
                                                   / (scale * self.acceleration_limit)))))
        self.segments = _Segments(np.vstack([q0, start]), np.array([self.approach]),
                                  'excitation')
        self.period = 2.0 * math.pi / self.series.omega
        self.duration = self.approach + self.period  # one period shows every value

    def sample(self, t: float):
        if t < self.approach:
            return self.segments.sample(t)
        return self.series.sample(t - self.approach)


def _joint_array(values, what: str) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.shape != (4,) or not np.isfinite(array).all():
        raise ProfileError(f'{what} = {list(values)}: expected 4 finite values in joint order')
    return array


def check_profile(profile, description: RobotDescription, step: float) -> None:
    """Sample ``profile`` every ``step`` s over its duration; ProfileError at the first
    position or velocity outside the limits (or the first failed IK)."""
    names = description.joint_names
    limits = description.limits
    acceleration = getattr(profile, 'acceleration_limit', None)
    count = int(math.ceil(profile.duration / step)) + 1
    for i in range(count):
        t = min(i * step, profile.duration)
        q, qd, qdd = profile.sample(t)
        if not (np.isfinite(q).all() and np.isfinite(qd).all() and np.isfinite(qdd).all()):
            raise ProfileError(f'profile is not finite at t = {t:.3f} s')
        outside = np.flatnonzero(limits.outside(q))
        if len(outside):
            k = outside[0]
            raise ProfileError(
                f'profile leaves the limits of {names[k]} at t = {t:.3f} s: position '
                f'{q[k]:.6g} outside [{limits.lower[k]:g}, {limits.upper[k]:g}]')
        for k in range(4):
            if abs(qd[k]) > description.velocity_limit[k] + LIMIT_TOLERANCE:
                raise ProfileError(
                    f'profile exceeds the velocity limit of {names[k]} at t = {t:.3f} s: '
                    f'|{qd[k]:.6g}| > {description.velocity_limit[k]:g}')
            if acceleration is not None and abs(qdd[k]) > acceleration[k] + LIMIT_TOLERANCE:
                raise ProfileError(
                    f'profile exceeds the acceleration limit of {names[k]} at t = {t:.3f} s: '
                    f'|{qdd[k]:.6g}| > {acceleration[k]:g}')
    if hasattr(profile, 'restart'):
        profile.restart()


def checked_profile(name: str, description: RobotDescription, step: float, q0=None,
                    **options):
    """``make_profile`` then ``check_profile`` on the grid of ``step`` s; ProfileError
    (``profile 'name' refused: ...``) when it cannot be followed."""
    try:
        profile = make_profile(name, description, q0, **options)
        check_profile(profile, description, step)
    except ProfileError as error:
        raise ProfileError(f'profile {name!r} refused: {error}') from None
    return profile


def make_profile(name: str, description: RobotDescription, q0=None, *,
                 amplitude=(0.05, 0.5, 0.5, 0.02), frequency: float = 0.5,
                 waypoints=(), durations=(), harmonics: int = 5,
                 base_frequency: float = 0.1, acceleration=DEFAULT_ACCELERATION,
                 scale: float = 0.9):
    """Build the profile ``name`` starting at ``q0`` (default: the initial positions)."""
    q0 = description.initial_positions if q0 is None else _joint_array(q0, 'start position')
    if name == 'sine':
        return SineProfile(q0, amplitude, frequency)
    if name == 'quintic':
        return QuinticProfile(q0, waypoints, durations)
    if name == 'cartesian':
        return CartesianProfile(description, q0, waypoints, durations)
    if name == 'excitation':
        return ExcitationProfile(description, q0, harmonics, base_frequency, acceleration,
                                 scale)
    if name == 'hold':
        return HoldProfile(q0)
    raise ProfileError(f'profile {name!r}: expected one of {" | ".join(PROFILES)}')
