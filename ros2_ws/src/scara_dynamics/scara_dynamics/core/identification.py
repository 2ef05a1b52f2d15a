"""Identification of the base parameters from recorded joint states, by weighted least squares.

Measurements: joint states on a fixed period, with the applied effort. The simulator
(and a hardware driver that reports its command) publishes at tick n the effort it
held over the period (t_{n-1}, t_n], so the effort at t_n is taken as the mean of
the efforts of the two periods around it, (tau_n + tau_{n+1}) / 2.

Filter (``prepare``): the record is cut where a stamp gap breaks the period (lost or
skipped messages); each piece is filtered by a Savitzky-Golay filter
(``scipy.signal.savgol_filter``, polynomial order ``order`` over ``window`` samples):
positions and velocities smoothed, accelerations as the filter's first derivative of
the velocities (never from the simulator's internals). The same filter smooths the
efforts, so both sides of tau = Y beta see the same filter. The filter's edges are
dropped, and with the description of the arm (``robot``) so is every sample within
half a window of a state where some joint
- reverses or moves slower than MIN_SPEED of its velocity limit (there the Coulomb
  step, not smooth, decides the motion: the filter would blur it, and sticking
  breaks the friction model),
- is within LIMIT_BAND of a position limit (a hard stop's impulse is no model's),
- is faster than its velocity limit, or at its effort limit (a violent transient,
  a reference that jumped: the window cannot follow it);
then one sample in
``decimate`` is kept.

Estimate (``identify``): ordinary least squares first, then every joint's rows are
weighted by the inverse of that joint's residual standard deviation and solved
again (Gautier's weighting); the covariance of beta is sigma^2 (W^T W)^-1 of the
weighted system, times the long-run factor of its residuals' correlation between
neighbouring samples (Bartlett weights over the lags a filter window spans, as in
Newey and West): the diagonal gives the standard deviations. The condition number is that of the
weighted base regressor with its columns scaled to unit norm (units do not count).
No rclpy import here.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import scipy.signal
from scara_description.core.description import RobotDescription

from .base_parameters import BaseParameters, base_parameters
from .regressor import make_regressor

#: The filter's defaults: 51 samples (51 ms at 1 kHz), cubic; one sample in 25 kept.
#: Kept samples less than a window apart share measurements, so their residuals are
#: correlated: the covariance is widened by that correlation (``_correlation_factor``;
#: without it the standard deviations came out 1.5 times too small in bench.sh identify).
WINDOW, ORDER, DECIMATE = 51, 3, 25
#: How near a joint limit (m | rad) a state counts as at the stop.
LIMIT_BAND = 1e-3
#: The slowest speed kept, as a fraction of the velocity limit (see ``prepare``).
MIN_SPEED = 0.01
#: Fewer samples than this per base parameter (after filtering) is too short a record.
MIN_SAMPLES_PER_PARAMETER = 10
#: A base parameter whose column is below this (relative to the largest, after
#: unit-norm scaling) is not excited: the motion cannot show it.
_EXCITED = 1e-6


class IdentificationError(ValueError):
    """The record cannot be identified from; the message says what is missing."""


@dataclasses.dataclass(frozen=True)
class Samples:
    """Filtered samples (N, 4) each: q, qd, qdd and the effort that produced them."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    window: int = WINDOW  # the filter's, in recorded samples
    decimate: int = DECIMATE  # recorded samples per kept one

    def __len__(self) -> int:
        return len(self.t)


@dataclasses.dataclass(frozen=True)
class Identification:
    """The estimate: beta with its standard deviations, and how well it fits."""

    base: BaseParameters
    beta: np.ndarray
    std: np.ndarray
    condition: float
    residual_rms: np.ndarray  # per joint, on the identification samples (N | N m)
    samples: int

    def predict(self, regressor, q, qd, qdd) -> np.ndarray:
        """tau = Y_b beta for N x 4 states."""
        return self.base.regressor(regressor(q, qd, qdd)) @ self.beta


def _pieces(stamps_ns: np.ndarray, period_ns: int) -> list[slice]:
    """Runs of consecutive samples one period apart (a gap starts a new piece)."""
    breaks = np.flatnonzero(np.abs(np.diff(stamps_ns) - period_ns) > period_ns // 2) + 1
    edges = np.concatenate(([0], breaks, [len(stamps_ns)]))
    return [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def prepare(stamps_ns, position, velocity, effort, robot: RobotDescription | None = None,
            window: int = WINDOW, order: int = ORDER, decimate: int = DECIMATE) -> Samples:
    """Samples from joint states (stamps in ns, N x 4 arrays), as the module says; without
    ``robot`` only sign changes are avoided."""
    stamps = np.asarray(stamps_ns, dtype=np.int64)
    position, velocity, effort = (np.asarray(x, dtype=float)
                                  for x in (position, velocity, effort))
    if len(stamps) < 3:
        raise IdentificationError(f'{len(stamps)} joint states: too short a record')
    if window % 2 == 0 or window <= order + 1:
        raise IdentificationError(f'filter window {window}: expected an odd number of '
                                  f'samples > order + 1 = {order + 1}')
    order_of = np.argsort(stamps, kind='stable')
    stamps, position, velocity, effort = (x[order_of] for x in (stamps, position, velocity,
                                                                effort))
    period_ns = int(np.median(np.diff(stamps)))
    if period_ns <= 0:
        raise IdentificationError('the joint states do not advance in time (repeated stamps)')
    dt = period_ns * 1e-9
    half = window // 2
    out = {name: [] for name in ('t', 'q', 'qd', 'qdd', 'tau')}
    slow = np.zeros(4)  # per joint: filtered states slower than MIN_SPEED
    for piece in _pieces(stamps, period_ns):
        n = piece.stop - piece.start
        if n < window + 1:
            continue
        p, v, e = position[piece], velocity[piece], effort[piece]
        centred = 0.5 * (e[:-1] + e[1:])  # the effort at t_n, n = 0 .. n - 2
        p, v = p[:-1], v[:-1]
        smooth = {
            'q': scipy.signal.savgol_filter(p, window, order, axis=0),
            'qd': scipy.signal.savgol_filter(v, window, order, axis=0),
            'qdd': scipy.signal.savgol_filter(v, window, order, deriv=1, delta=dt, axis=0),
            'tau': scipy.signal.savgol_filter(centred, window, order, axis=0),
        }
        keep = np.zeros(n - 1, dtype=bool)
        keep[half:n - 1 - half] = True
        if robot is not None:
            fast = np.abs(smooth['qd']) >= min_speeds(robot)
            slow += (~fast[keep]).sum(axis=0)
            keep &= fast.all(axis=1)
        # no sample within half a window of a velocity sign change
        sign = np.sign(v)
        event = np.zeros(n - 1, dtype=bool)
        event[:-1] = (sign[1:] != sign[:-1]).any(axis=1)
        if robot is not None:
            event |= ((p <= robot.lower + LIMIT_BAND) | (p >= robot.upper - LIMIT_BAND)
                      | (np.abs(v) > robot.velocity_limit)
                      | (np.maximum(np.abs(e[:-1]), np.abs(e[1:]))
                         >= (1.0 - 1e-9) * robot.effort_limit)).any(axis=1)
        keep &= np.convolve(event, np.ones(2 * half + 3), mode='same') == 0
        index = np.flatnonzero(keep)[::decimate]
        out['t'].append((stamps[piece][:-1][index] - stamps[0]) * 1e-9)
        for name, values in smooth.items():
            out[name].append(values[index])
    if out['t'] and not sum(len(t) for t in out['t']) and slow.any():
        joints = ', '.join(f'joint {k + 1}' for k in np.flatnonzero(slow == slow.max()))
        raise IdentificationError(
            f'no state where every joint moves faster than MIN_SPEED ({joints} '
            'barely moves): the motion does not excite friction (rank-deficient regressor): '
            'record an exciting motion (profile excitation)')
    if not out['t']:
        raise IdentificationError(
            f'{len(stamps)} joint states: no run of {window + 1} consecutive states one '
            f'period ({dt * 1e3:g} ms) apart: too short a record')
    return Samples(**{name: np.concatenate(values) for name, values in out.items()},
                   window=window, decimate=decimate)


def _correlation_factor(residual: np.ndarray, t: np.ndarray, lags: int) -> float:
    """1 + 2 sum_k (1 - k / (L + 1)) rho_k over lags k <= L (``lags``: those a filter
    window spans) (rho_k: the residuals' autocorrelation, joints averaged; pairs across
    a gap in time are left out); at least 1."""
    spacing = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    if spacing <= 0:
        return 1.0
    centred = residual - residual.mean(axis=0)
    power = (centred ** 2).sum(axis=0)
    if not (power > 0).all():
        return 1.0
    total = 0.0
    for k in range(1, lags + 1):
        near = (t[k:] - t[:-k]) <= 1.5 * k * spacing  # consecutive, not across a gap
        rho = ((centred[k:] * centred[:-k])[near].sum(axis=0) / power).mean()
        total += (1.0 - k / (lags + 1)) * rho
    return max(1.0, 1.0 + 2.0 * total)


def min_speeds(description: RobotDescription) -> np.ndarray:
    """MIN_SPEED of each joint's velocity limit (m/s | rad/s)."""
    return MIN_SPEED * np.asarray(description.velocity_limit, dtype=float)


def _scaled_condition(matrix: np.ndarray) -> tuple[float, np.ndarray]:
    norms = np.linalg.norm(matrix, axis=0)
    safe = np.where(norms > 0, norms, 1.0)
    singular = np.linalg.svd(matrix / safe, compute_uv=False)
    condition = float(singular[0] / singular[-1]) if singular[-1] > 0 else math.inf
    return condition, norms


def identify(prior: RobotDescription, samples: Samples,
             base: BaseParameters | None = None) -> Identification:
    """Weighted least squares for the base parameters of ``prior``'s arm (its geometry and
    gravity; its inertial values are not used here). IdentificationError when the record
    is too short or does not excite every base parameter (named)."""
    base = base or base_parameters(prior)
    if len(samples) < MIN_SAMPLES_PER_PARAMETER * base.rank:
        raise IdentificationError(
            f'{len(samples)} samples after filtering: too short a record (at least '
            f'{MIN_SAMPLES_PER_PARAMETER * base.rank} needed for {base.rank} base parameters)')
    regressor = make_regressor(prior)
    y = base.regressor(regressor(samples.q, samples.qd, samples.qdd))  # (N, 4, r)
    tau = samples.tau
    stacked = y.reshape(-1, base.rank)
    condition, norms = _scaled_condition(stacked)
    weak = np.flatnonzero(norms < _EXCITED * norms.max())
    if weak.size:
        raise IdentificationError(
            'the motion does not excite ' + ', '.join(base.names[j] for j in weak)
            + ' (rank-deficient regressor): record an exciting motion (profile excitation)')
    if not condition < 1e8:
        scaled = stacked / norms
        vector = np.linalg.svd(scaled)[2][-1]
        worst = np.argsort(-np.abs(vector))[:3]
        raise IdentificationError(
            f'the motion does not separate {", ".join(base.names[j] for j in worst)} '
            f'(condition number {condition:.3g}, rank-deficient regressor): record an '
            'exciting motion (profile excitation)')
    beta = np.linalg.lstsq(stacked, tau.reshape(-1), rcond=None)[0]
    count = len(samples)
    dof = max(count - base.rank, 1)
    residual = tau - y @ beta
    sigma = np.sqrt((residual ** 2).sum(axis=0) / dof)
    floor = 1e-12 * max(float(np.sqrt((tau ** 2).mean())), 1e-12)
    weights = 1.0 / np.maximum(sigma, floor)
    weighted = (y * weights[None, :, None]).reshape(-1, base.rank)
    target = (tau * weights).reshape(-1)
    beta = np.linalg.lstsq(weighted, target, rcond=None)[0]
    residual_w = target - weighted @ beta
    variance = float(residual_w @ residual_w) / max(weighted.shape[0] - base.rank, 1)
    factor = _correlation_factor(residual_w.reshape(-1, 4), samples.t,
                                 int(math.ceil(samples.window / samples.decimate)) + 1)
    covariance = factor * variance * np.linalg.inv(weighted.T @ weighted)
    condition, _ = _scaled_condition(weighted)
    residual = tau - y @ beta
    return Identification(base, beta, np.sqrt(np.diag(covariance)), condition,
                          np.sqrt((residual ** 2).mean(axis=0)), count)
