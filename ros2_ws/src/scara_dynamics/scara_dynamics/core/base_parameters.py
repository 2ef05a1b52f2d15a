"""The base parameters: the combinations of the 48 standard ones that the torques see.

tau = Y pi, but Y (core.regressor) has 48 columns and rank 16 for this arm, so
only 16 combinations beta = K pi can ever be learned from motion. They are found
numerically: a QR decomposition with column pivoting of Y stacked over random
states, Y P = Q R, keeps the first r = rank pivoted columns (the independent
ones, pi_b) and writes the others (pi_d) through them:
    Y P = Y_b [1 | R1^-1 R2],   beta = pi_b + R1^-1 R2 pi_d,   K = [1 | R1^-1 R2] P^T.

Why 16, with gravity along -y0 (the arm plane horizontal):
- link 1 only translates along the rail: of its ten parameters only m1 enters,
  and only in the total mass m1 + m2 + m3 + m4 that the rail drives;
- links 2, 3, 4 turn about axes parallel to -y0 (the quill slides along it), so
  only their planar first moments (m cx, m cy) and the moments Izz^O about those
  axes enter; m cz, Ixx, Ixy, Iyy, Ixz, Iyz never do (in the horizontal plane
  gravity cannot show them either);
- the quill turns with the forearm, so its planar parameters add to the forearm's
  (pu = a3 m3 + m cx3 + (a3 + a4) m4 + m cx4, pv = m cy3 + m cy4, and k33 holds
  Izz3^O + Izz4^O); the elbow carries m3 + m4 at a2, so m2's and (m3 + m4)'s
  share of the shoulder moment is one combination m cx2 + a2 (m2 + m3 + m4);
- gravity acts on the quill alone (tau4 = m4 (qdd4 + 9.81)), which identifies m4
  by itself; the total mass comes from the rail.
That leaves 8 inertial combinations (the total mass, m cx2 + a2 (m2 + m3 + m4),
m cy2, pu, pv, the shoulder's and the forearm's moments about their axes, m4) and
the 8 friction coefficients. A gravity with a component in the arm plane would
change none of this: it multiplies the same first moments.
No rclpy import here.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.linalg
from scara_description.core.description import RobotDescription

from .regressor import NUM_STANDARD, STANDARD_NAMES, make_regressor

_SAMPLES = 400
_RANK_TOLERANCE = 1e-9  # relative to the largest |R_ii|
_ROUND = 1e-12


@dataclasses.dataclass(frozen=True)
class BaseParameters:
    """beta = K pi. ``columns`` are the standard parameters kept (pivot order);
    ``names`` writes each beta as its combination."""

    K: np.ndarray  # (r, 48)
    columns: tuple[int, ...]
    names: tuple[str, ...]

    @property
    def rank(self) -> int:
        return len(self.columns)

    def of(self, standard) -> np.ndarray:
        """beta of a standard parameter vector."""
        return self.K @ np.asarray(standard, dtype=float)

    def regressor(self, y: np.ndarray) -> np.ndarray:
        """The base regressor Y_b: the kept columns of Y (tau = Y_b beta)."""
        return y[..., list(self.columns)]


def _combination(row: np.ndarray) -> str:
    terms = []
    for j in np.flatnonzero(np.abs(row) > 1e-9):
        coefficient = row[j]
        sign = '-' if coefficient < 0 else '+'
        size = abs(coefficient)
        text = STANDARD_NAMES[j] if abs(size - 1.0) < 1e-9 else f'{size:.6g} {STANDARD_NAMES[j]}'
        terms.append((sign, text))
    head = ('-' if terms[0][0] == '-' else '') + terms[0][1]
    return ' '.join([head] + [f'{sign} {text}' for sign, text in terms[1:]])


def base_parameters(description: RobotDescription, seed: int = 0) -> BaseParameters:
    """The base parameters of this arm, from Y over random states (rank-revealing QR)."""
    rng = np.random.default_rng(seed)
    span = description.upper - description.lower
    q = description.lower + span * rng.random((_SAMPLES, 4))
    qd = description.velocity_limit * rng.uniform(-1.0, 1.0, (_SAMPLES, 4))
    qdd = rng.uniform(-5.0, 5.0, (_SAMPLES, 4))
    y = make_regressor(description)(q, qd, qdd).reshape(-1, NUM_STANDARD)
    _, r, pivots = scipy.linalg.qr(y, mode='economic', pivoting=True)
    diagonal = np.abs(np.diag(r))
    rank = int(np.sum(diagonal > _RANK_TOLERANCE * diagonal[0]))
    # keep the independent columns in index order: the same beta, easier to read
    kept = np.sort(pivots[:rank])
    dependent = np.sort(pivots[rank:])
    # pi_d's columns through the kept ones: Y_d = Y_b D, least squares (exact)
    d = np.linalg.lstsq(y[:, kept], y[:, dependent], rcond=None)[0]
    d[np.abs(d) < _ROUND] = 0.0
    k = np.zeros((rank, NUM_STANDARD))
    k[np.arange(rank), kept] = 1.0
    k[:, dependent] = d
    return BaseParameters(k, tuple(int(c) for c in kept), tuple(_combination(row) for row in k))
