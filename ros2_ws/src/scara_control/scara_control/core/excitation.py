"""The exciting motion for identification: a finite Fourier series per joint (Swevers).

    q_i(t) = c_i + k_i sum_{l=1..L} (alpha_il sin(l w t) + beta_il cos(l w t)),  w = 2 pi f
with L = ``harmonics`` (at most 5) and f = ``base_frequency``; every period 1/f
starts and ends at rest: sum_l l alpha_il = 0 (qd = 0) and sum_l l^2 beta_il = 0
(qdd = 0) at t = n / f. c_i is the middle of joint i's range and k_i the largest
factor that keeps the joint inside ``scale`` of its half-range, its velocity limit
and its acceleration limit (``acceleration``, m/s^2 | rad/s^2: the description has
none) over a whole period. The ``excitation`` profile (core.profiles) first moves
from q0 to the series' start by a rest-to-rest quintic, then repeats the series.

The shapes (alpha, beta) were chosen once to keep the regressor well conditioned:
the best of 200 random draws (numpy seed 0), refined by Nelder-Mead, minimising
the condition number of the base regressor (columns scaled to unit norm, so that
units do not count) over one period of the default arm; it came out at 3.2
(``condition_number`` reports it for any arm and setting: 3.3 with the defaults).
With fewer harmonics the first L of each row are used, projected back onto the rest constraints.
No rclpy import here.
"""
from __future__ import annotations

import math

import numpy as np
from scara_description.core.description import RobotDescription

MAX_HARMONICS = 5
#: alpha_i1..alpha_i5, beta_i1..beta_i5 per joint (before projection and scaling)
SHAPES = np.array([
    [0.5201, -0.4141, -0.5187, -0.1775, 0.0841, -0.0618, 0.1029, -0.3975, 1.969, 0.8913],
    [1.53, 0.0552, 0.8031, 0.5926, 0.5931, -0.1926, -2.1724, 1.5824, -1.7793, -0.25],
    [-0.3108, -1.7279, 0.5175, -0.0966, -0.163, 0.3119, -0.4382, 0.6483, 0.4752, -0.642],
    [-0.5132, -1.2539, 1.0298, -0.0438, -0.3815, 2.3508, -0.6908, -0.8482, -0.3561, 0.6328],
])
DEFAULT_ACCELERATION = (1.5, 8.0, 10.0, 1.5)
_GRID = 200  # samples per period of the highest harmonic, to find the extremes


class ExcitationError(ValueError):
    """Bad excitation settings; the message names the setting."""


def _coefficients(harmonics: int) -> tuple[np.ndarray, np.ndarray]:
    """(alpha, beta), (4, L) each, meeting the rest constraints at t = 0."""
    order = np.arange(1, harmonics + 1, dtype=float)
    alpha = SHAPES[:, :harmonics].copy()
    beta = SHAPES[:, MAX_HARMONICS:MAX_HARMONICS + harmonics].copy()
    alpha -= np.outer(alpha @ order, order) / (order @ order)
    beta -= np.outer(beta @ order ** 2, order ** 2) / (order ** 2 @ order ** 2)
    return alpha, beta


class FourierSeries:
    """q, qd, qdd of c + sum_l (alpha_l sin(l w t) + beta_l cos(l w t)) per joint."""

    def __init__(self, centre, alpha, beta, omega: float) -> None:
        self.centre = np.asarray(centre, dtype=float)
        self.alpha, self.beta = np.asarray(alpha, dtype=float), np.asarray(beta, dtype=float)
        self.omega = omega
        self.lw = omega * np.arange(1, self.alpha.shape[1] + 1)

    def sample_many(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        phase = np.outer(np.asarray(t, dtype=float), self.lw)
        s, c = np.sin(phase), np.cos(phase)
        lw = self.lw
        q = self.centre + s @ self.alpha.T + c @ self.beta.T
        qd = (c * lw) @ self.alpha.T - (s * lw) @ self.beta.T
        qdd = -(s * lw ** 2) @ self.alpha.T - (c * lw ** 2) @ self.beta.T
        return q, qd, qdd

    def sample(self, t: float):
        q, qd, qdd = self.sample_many([t])
        return q[0], qd[0], qdd[0]


def excitation_series(description: RobotDescription, harmonics: int = 5,
                      base_frequency: float = 0.1, acceleration=DEFAULT_ACCELERATION,
                      scale: float = 0.9) -> FourierSeries:
    """The series of the module docstring for this arm; ExcitationError for bad settings."""
    if int(harmonics) != harmonics or not 2 <= harmonics <= MAX_HARMONICS:
        raise ExcitationError(f'excitation.harmonics = {harmonics}: expected an integer '
                              f'in [2, {MAX_HARMONICS}]')
    if not (math.isfinite(base_frequency) and base_frequency > 0):
        raise ExcitationError(f'excitation.base_frequency = {base_frequency}: expected a '
                              'positive number (Hz)')
    acceleration = np.asarray(acceleration, dtype=float)
    if acceleration.shape != (4,) or not (np.isfinite(acceleration).all()
                                          and (acceleration > 0).all()):
        raise ExcitationError(f'excitation.acceleration = {acceleration.tolist()}: expected '
                              '4 positive values (m/s^2 | rad/s^2)')
    if not (math.isfinite(scale) and 0 < scale <= 1):
        raise ExcitationError(f'excitation.scale = {scale}: expected a value in (0, 1]')
    omega = 2.0 * math.pi * base_frequency
    alpha, beta = _coefficients(int(harmonics))
    shape = FourierSeries(np.zeros(4), alpha, beta, omega)
    grid = np.linspace(0.0, 1.0 / base_frequency, _GRID * int(harmonics) + 1)
    q, qd, qdd = (np.abs(x).max(axis=0) for x in shape.sample_many(grid))
    factor = scale * np.minimum.reduce([0.5 * (description.upper - description.lower) / q,
                                        description.velocity_limit / qd, acceleration / qdd])
    return FourierSeries(0.5 * (description.lower + description.upper),
                         alpha * factor[:, None], beta * factor[:, None], omega)


def condition_number(base, regressor, q, qd, qdd) -> float:
    """cond(Y_b) over the samples, each column scaled to unit norm (units do not count)."""
    y = base.regressor(regressor(q, qd, qdd)).reshape(-1, base.rank)
    norms = np.linalg.norm(y, axis=0)
    if (norms == 0).any():
        return math.inf
    singular = np.linalg.svd(y / norms, compute_uv=False)
    return float(singular[0] / singular[-1]) if singular[-1] > 0 else math.inf


def series_condition(description: RobotDescription, series: FourierSeries,
                     samples: int = 2000) -> float:
    """The condition number (``condition_number``) of the base regressor over one period
    of ``series``, sampled ``samples`` times."""
    # imported here: scipy costs every node that samples profiles 0.2 s at start
    from scara_dynamics.core.base_parameters import base_parameters
    from scara_dynamics.core.regressor import make_regressor

    t = np.arange(samples) * (2.0 * math.pi / series.omega / samples)
    return condition_number(base_parameters(description), make_regressor(description),
                            *series.sample_many(t))
