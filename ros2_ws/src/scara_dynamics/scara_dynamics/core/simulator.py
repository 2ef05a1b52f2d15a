"""The torque-driven simulated arm: forward dynamics (Pinocchio's aba) integrated in time.

State x = (q, qd) in joint order. One ``step(dt)`` advances it under the
applied effort (set by ``set_effort``, clamped to the effort limits) with
fixed-step RK4 or semi-implicit Euler, in ``substeps`` equal parts. Friction
tau_f = -viscous qd - coulomb sign(qd) is added to the effort. Joint limits
are hard stops: a joint past a limit is put back on it and its velocity into
the stop is zeroed. The state is never non-finite: a step that would produce
NaN or inf is refused and the state kept (``step`` returns False).
No rclpy import here.
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pinocchio as pin
from scara_description.core.description import RobotDescription
from scara_kinematics.core.pinocchio_model import build_pinocchio_model

INTEGRATORS = ('rk4', 'semi_implicit')


@dataclasses.dataclass(frozen=True)
class SimulatorSettings:
    """How the simulator integrates; friction per joint (N*s/m | N*m*s/rad, N | N*m)."""

    integrator: str = 'rk4'
    substeps: int = 1
    viscous: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    coulomb: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.integrator not in INTEGRATORS:
            raise ValueError(f'integrator {self.integrator!r}: expected one of '
                             f'{" | ".join(INTEGRATORS)}')
        if int(self.substeps) != self.substeps or self.substeps < 1:
            raise ValueError(f'substeps = {self.substeps}: expected an integer >= 1')
        for name in ('viscous', 'coulomb'):
            values = np.asarray(getattr(self, name), dtype=float)
            if values.shape != (4,) or not np.isfinite(values).all() or (values < 0).any():
                raise ValueError(f'{name} = {list(getattr(self, name))}: expected 4 finite '
                                 'values >= 0 in joint order')


class JointSimulator:
    """The simulated PRRP SCARA. ``q``, ``qd`` and ``effort`` are the state and input."""

    def __init__(self, description: RobotDescription,
                 settings: SimulatorSettings = SimulatorSettings()) -> None:
        self.description = description
        self.settings = settings
        self.model = build_pinocchio_model(description)
        self.data = self.model.createData()
        self.lower = np.array(description.lower, dtype=float)
        self.upper = np.array(description.upper, dtype=float)
        self.effort_limit = np.array(description.effort_limit, dtype=float)
        self._floor = -self.effort_limit
        self._lower, self._upper = self.lower.tolist(), self.upper.tolist()
        self.viscous = np.array(settings.viscous, dtype=float)
        self.coulomb = np.array(settings.coulomb, dtype=float)
        self.has_friction = bool(self.viscous.any() or self.coulomb.any())
        # the hot path calls aba directly when there is no friction to add
        self._accelerate = self.acceleration if self.has_friction else functools.partial(
            pin.aba, self.model, self.data)
        self.x = np.zeros(8)
        self.effort = np.zeros(4)
        self.reset(description.initial_positions)

    @property
    def q(self) -> np.ndarray:
        return self.x[:4]

    @property
    def qd(self) -> np.ndarray:
        return self.x[4:]

    def reset(self, q, qd=(0.0, 0.0, 0.0, 0.0)) -> None:
        """Put the arm at (q, qd) (q clamped to the limits) with zero effort."""
        self.x = np.concatenate((np.clip(np.asarray(q, dtype=float), self.lower, self.upper),
                                 np.asarray(qd, dtype=float)))
        self.effort = np.zeros(4)

    def set_effort(self, effort) -> np.ndarray:
        """Apply ``effort`` (joint order; N | N*m), clamped to the limits; returns it."""
        # minimum/maximum: np.clip's wrapper costs 4x as much on 4 values
        self.effort = np.minimum(np.maximum(np.asarray(effort, dtype=float), self._floor),
                                 self.effort_limit)
        return self.effort

    def acceleration(self, q, qd, effort) -> np.ndarray:
        """qdd = M(q)^-1 (tau + tau_friction - C(q, qd) qd - g(q)), by aba."""
        if self.has_friction:
            effort = effort - self.viscous * qd - self.coulomb * np.sign(qd)
        return pin.aba(self.model, self.data, q, qd, effort)

    def required_effort(self, q, qd, qdd) -> np.ndarray:
        """The effort a prescribed motion needs (kinematic mode): rnea plus friction."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        tau = pin.rnea(self.model, self.data, q, qd, np.asarray(qdd, dtype=float)).copy()
        if self.has_friction:
            tau += self.viscous * qd + self.coulomb * np.sign(qd)
        return tau

    def _acceleration_list(self, q: list[float], qd: list[float]) -> list[float]:
        return self._accelerate(np.array(q), np.array(qd), self.effort).tolist()

    def _rk4(self, x: list[float], h: float) -> list[float]:
        """One RK4 step of the state as 8 floats: Python's arithmetic on the stages (numpy's
        calls on 4-vectors cost more than the sums), Pinocchio's aba for qdd."""
        f = self._acceleration_list
        q1, q2, q3, q4, v1, v2, v3, v4 = x
        half = 0.5 * h
        a1, a2, a3, a4 = f(x[:4], x[4:])
        b = [v1 + half * a1, v2 + half * a2, v3 + half * a3, v4 + half * a4]
        p = f([q1 + half * v1, q2 + half * v2, q3 + half * v3, q4 + half * v4], b)
        c = [v1 + half * p[0], v2 + half * p[1], v3 + half * p[2], v4 + half * p[3]]
        r = f([q1 + half * b[0], q2 + half * b[1], q3 + half * b[2], q4 + half * b[3]], c)
        e = [v1 + h * r[0], v2 + h * r[1], v3 + h * r[2], v4 + h * r[3]]
        s = f([q1 + h * c[0], q2 + h * c[1], q3 + h * c[2], q4 + h * c[3]], e)
        w = h / 6.0
        return [q1 + w * (v1 + 2.0 * (b[0] + c[0]) + e[0]),
                q2 + w * (v2 + 2.0 * (b[1] + c[1]) + e[1]),
                q3 + w * (v3 + 2.0 * (b[2] + c[2]) + e[2]),
                q4 + w * (v4 + 2.0 * (b[3] + c[3]) + e[3]),
                v1 + w * (a1 + 2.0 * (p[0] + r[0]) + s[0]),
                v2 + w * (a2 + 2.0 * (p[1] + r[1]) + s[1]),
                v3 + w * (a3 + 2.0 * (p[2] + r[2]) + s[2]),
                v4 + w * (a4 + 2.0 * (p[3] + r[3]) + s[3])]

    def _semi_implicit(self, x: list[float], h: float) -> list[float]:
        a = self._acceleration_list(x[:4], x[4:])
        qd = [v + h * acc for v, acc in zip(x[4:], a)]
        return [q + h * v for q, v in zip(x[:4], qd)] + qd

    def step(self, dt: float) -> bool:
        """Advance by ``dt`` seconds; False (state kept) if the step went non-finite."""
        substeps = self.settings.substeps
        h = dt / substeps
        advance = self._rk4 if self.settings.integrator == 'rk4' else self._semi_implicit
        values = self.x.tolist()
        lo, hi = self._lower, self._upper
        for _ in range(substeps):
            values = advance(values, h)
            if not math.isfinite(sum(values)):  # any NaN or inf makes the sum non-finite
                return False
            if not (lo[0] <= values[0] <= hi[0] and lo[1] <= values[1] <= hi[1]
                    and lo[2] <= values[2] <= hi[2] and lo[3] <= values[3] <= hi[3]):
                values = self._stop(values)
        self.x = np.array(values)
        return True

    def _stop(self, values: list[float]) -> list[float]:
        """Hard stops: clamp q to the limits, zero the velocity that pushes into them."""
        for k, (lo, hi) in enumerate(zip(self._lower, self._upper)):
            if values[k] < lo:
                values[k], values[k + 4] = lo, max(values[k + 4], 0.0)
            elif values[k] > hi:
                values[k], values[k + 4] = hi, min(values[k + 4], 0.0)
        return values

    def energy(self) -> float:
        """Kinetic plus potential energy of the current state (J), by Pinocchio."""
        q, qd = self.x[:4], self.x[4:]
        return float(pin.computeKineticEnergy(self.model, self.data, q, qd)
                     + pin.computePotentialEnergy(self.model, self.data, q))
