"""The computed-torque law and its safe output.

    tau = M(q) (qdd_d + Kd e' + Kp e) + C(q, qd) qd + g(q) + tau_f(qd),   e = q_d - q
with the friction of the description, tau_f = viscous qd + coulomb sign(qd) (zero by
default). On a perfect model the closed loop is e'' + Kd e' + Kp e = 0 for every joint;
Kp = w^2, Kd = 2 w (critically damped, w = 20 rad/s) are the defaults. The
effort is saturated to the limits (flags say where). The safe output, used by
the watchdog, is zero effort or gravity compensation g(q).
No rclpy import here.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

SAFE_MODES = ('gravity', 'zero')


def critically_damped(omega: float) -> tuple[np.ndarray, np.ndarray]:
    """(Kp, Kd) = (w^2, 2 w) for every joint."""
    return np.full(4, omega * omega), np.full(4, 2.0 * omega)


class ControlOutput(NamedTuple):
    """One step of the law, every array in joint order."""

    error: np.ndarray
    error_rate: np.ndarray
    feedforward: np.ndarray  # M qdd_d + C qd + g
    feedback: np.ndarray  # M (Kd e' + Kp e)
    commanded: np.ndarray  # saturated feedforward + feedback
    saturated: np.ndarray  # bool


class ComputedTorqueLaw:
    """tau from (q, qd) and a setpoint with a dynamics backend (closed_form | pinocchio)."""

    def __init__(self, dynamics, kp, kd, effort_limit, friction=None) -> None:
        """``friction``: (viscous, coulomb), 4 each, or None (default: the description's)."""
        self.dynamics = dynamics
        if friction is None:
            description = getattr(dynamics, 'description', None)
            friction = ((description.viscous, description.coulomb) if description is not None
                        else (np.zeros(4), np.zeros(4)))
        self.viscous = np.array(friction[0], dtype=float)
        self.coulomb = np.array(friction[1], dtype=float)
        self.has_friction = bool(self.viscous.any() or self.coulomb.any())
        self.set_gains(kp, kd)
        self.effort_limit = np.array(effort_limit, dtype=float)
        self._limits = self.effort_limit.tolist()
        self._friction = list(zip(self.viscous.tolist(), self.coulomb.tolist()))
        #: the backend's fused (M qdd + C qd + g, M v) on floats, if it has one (closed_form)
        self._fused = getattr(dynamics, 'law_terms', None)

    def set_gains(self, kp, kd) -> None:
        """New gains per joint (Kp 1/s^2, Kd 1/s), in force from the next step."""
        self.kp = np.array(kp, dtype=float)
        self.kd = np.array(kd, dtype=float)
        self._kp_list, self._kd_list = self.kp.tolist(), self.kd.tolist()  # compute's floats

    def compute(self, q, qd, q_ref, qd_ref, qdd_ref) -> ControlOutput:
        if self._fused is not None:
            return self._compute_fused(q, qd, q_ref, qd_ref, qdd_ref)
        error = q_ref - q
        error_rate = qd_ref - qd
        mass = self.dynamics.mass_matrix(q)
        bias = self.dynamics.coriolis(q, qd) + self.dynamics.gravity(q)
        if self.has_friction:
            bias = bias + self.viscous * qd + self.coulomb * np.sign(qd)
        feedforward = mass @ qdd_ref + bias
        feedback = mass @ (self.kd * error_rate + self.kp * error)
        return self._saturate(error, error_rate, feedforward, feedback)

    def _compute_fused(self, q, qd, q_ref, qd_ref, qdd_ref) -> ControlOutput:
        """compute() on floats, with the backend's fused products: the same law, a few
        numpy calls instead of some thirty (it runs on every joint state)."""
        q, qd = q.tolist(), qd.tolist()
        error = [a - b for a, b in zip(q_ref.tolist(), q)]
        rate = [a - b for a, b in zip(qd_ref.tolist(), qd)]
        v = [kd * r + kp * e for kd, r, kp, e in zip(self._kd_list, rate, self._kp_list, error)]
        feedforward, feedback = self._fused(q, qd, qdd_ref.tolist(), v)
        if self.has_friction:
            feedforward = [f + c * x + s * (x > 0.0) - s * (x < 0.0)  # sign(qd), 0 at rest
                           for f, x, (c, s) in zip(feedforward, qd, self._friction)]
        effort = [a + b for a, b in zip(feedforward, feedback)]
        commanded = [lim if x > lim else -lim if x < -lim else x
                     for x, lim in zip(effort, self._limits)]
        rows = np.array((error, rate, feedforward, feedback, commanded))
        saturated = np.array([c != x for c, x in zip(commanded, effort)])
        return ControlOutput(rows[0], rows[1], rows[2], rows[3], rows[4], saturated)

    def _saturate(self, error, error_rate, feedforward, feedback) -> ControlOutput:
        effort = feedforward + feedback
        commanded = np.clip(effort, -self.effort_limit, self.effort_limit)
        return ControlOutput(error, error_rate, feedforward, feedback, commanded,
                             commanded != effort)

    def safe_effort(self, q, mode: str) -> np.ndarray:
        """The watchdog's output: g(q) (clamped) for ``gravity``, zeros for ``zero``."""
        if mode == 'zero' or q is None:
            return np.zeros(4)
        return np.clip(self.dynamics.gravity(q), -self.effort_limit, self.effort_limit)
