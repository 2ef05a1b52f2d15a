"""Analytic inverse kinematics of the PRRP SCARA: every solution, each flagged.

A tool pose (p, R) is reachable when R = Rx(pi/2) Rz(gamma) for some gamma and
|x - a1 - (a3 + a4) cos gamma| <= a2. Then (the seed's IK, corrected: DESIGN §1)
    gamma  = atan2(R31, R11)
    theta2 = +-acos((x - a1 - (a3 + a4) cos gamma) / a2)
    theta3 = gamma - theta2                (wrapped into (-pi, pi])
    b1     = z - a2 sin theta2 - (a3 + a4) sin gamma
    b4     = -(d2 + d3) - y
less the DH offsets. Two solutions in general, one at |cos theta2| = 1.
Any other arm of the class answers from its chain (``model.chain``: core.scara_ik's
closed forms, every solution, the same result and reasons), its rotation family the
turns about its axis u.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scara_description.core.rotations import wrap_angle

from .model import KinematicModel

#: Failure reasons of an IKResult.
OK = 'ok'
UNREACHABLE = 'unreachable'
ORIENTATION = 'orientation'
LIMITS = 'limits'


@dataclasses.dataclass(frozen=True)
class IKTolerances:
    """How far a pose may be from exact before it counts as out of reach."""

    #: Frobenius norm of R - Rx(pi/2) Rz(gamma) accepted as the arm's rotation family.
    orientation: float = 1e-6
    #: Distance (m) beyond the reach boundary |x - a1 - L cos gamma| = a2 still accepted
    #: (and clamped onto it).
    reach: float = 1e-9
    #: |cos theta2| within this of 1 gives the single branch-point solution.
    branch: float = 1e-12


DEFAULT_TOLERANCES = IKTolerances()


@dataclasses.dataclass(frozen=True)
class IKSolution:
    """One joint solution [b1, theta2, theta3, b4] and whether it is within the limits."""

    positions: np.ndarray
    within_limits: bool


@dataclasses.dataclass(frozen=True)
class IKResult:
    """All solutions, the chosen one, and why it failed when it did.

    ``solutions`` come in a fixed order: elbow branch theta2 = +acos first.
    ``reason`` is OK, UNREACHABLE, ORIENTATION or LIMITS; ``message`` says it in words.
    """

    success: bool
    reason: str
    message: str
    solutions: tuple[IKSolution, ...] = ()
    chosen: np.ndarray | None = None
    #: how far (m) the wrist circle misses the upper arm's reach (0 when reachable)
    reach_excess: float = 0.0
    #: Frobenius distance of R from the arm's rotation family
    orientation_error: float = 0.0


def joint_distance(model: KinematicModel, a: np.ndarray, b: np.ndarray) -> float:
    """Euclidean distance of joint vectors, revolute differences taken modulo 2 pi."""
    diff = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    diff = np.where(model.revolute, np.remainder(diff + math.pi, 2.0 * math.pi) - math.pi,
                    diff)
    return float(np.sqrt(np.dot(diff, diff)))


def orientation_residual(rotation: np.ndarray) -> tuple[float, float]:
    """(gamma, error): the nearest tool angle and ||R - Rx(pi/2) Rz(gamma)||_F."""
    r = rotation.tolist() if isinstance(rotation, np.ndarray) else rotation
    gamma = math.atan2(r[2][0], r[0][0])
    c, s = math.cos(gamma), math.sin(gamma)
    error = math.sqrt((r[0][0] - c) ** 2 + (r[0][1] + s) ** 2 + r[0][2] ** 2
                      + r[1][0] ** 2 + r[1][1] ** 2 + (r[1][2] + 1.0) ** 2
                      + (r[2][0] - s) ** 2 + (r[2][1] - c) ** 2 + r[2][2] ** 2)
    return gamma, error


def solve_position_gamma(model: KinematicModel, x: float, y: float, z: float, gamma: float,
                         tolerances: IKTolerances = DEFAULT_TOLERANCES
                         ) -> tuple[list[np.ndarray], float]:
    """Joint solutions for a tool position (m) and tool angle gamma (rad).

    Returns (solutions, reach_excess): an empty list with the excess (m) when out of reach.
    """
    if model.chain is not None:
        return model.chain.solve(x, y, z, gamma)
    forearm = model.forearm
    cg, sg = math.cos(gamma), math.sin(gamma)
    u = x - model.a1 - forearm * cg
    excess = abs(u) - model.a2
    if excess > tolerances.reach:
        return [], excess
    c2 = max(-1.0, min(1.0, u / model.a2))
    base = math.acos(c2)
    thetas = [base] if (1.0 - abs(c2) <= tolerances.branch) else [base, -base]
    b4 = -(model.y_offset + y) - model.b4_offset
    solutions = []
    for theta2 in thetas:
        q2 = wrap_angle(theta2 - model.theta2_offset)
        q3 = wrap_angle(gamma - theta2 - model.theta3_offset)
        b1 = z - model.a2 * math.sin(theta2) - forearm * sg - model.b1_offset
        solutions.append(np.array([b1, q2, q3, b4]))
    return solutions, max(excess, 0.0)


def inverse(model: KinematicModel, position, rotation, seed=None, ignore_limits: bool = False,
            tolerances: IKTolerances = DEFAULT_TOLERANCES) -> IKResult:
    """Every joint solution of the tool pose (position in m, 3x3 rotation) in frame 0.

    The chosen solution is, among those within the limits (all, with
    ``ignore_limits``), the one nearest ``seed`` (revolute distances modulo
    2 pi), or the first in order when there is no seed.
    """
    chain = model.chain
    if chain is not None:
        gamma, orientation_error = chain.orientation_residual(rotation)
    else:
        gamma, orientation_error = orientation_residual(rotation)
    if orientation_error > tolerances.orientation:
        family = ('the tool turns about u = (' + ', '.join(f'{v:.6g}' for v in chain.u)
                  + ') alone' if chain is not None else
                  'the tool z axis must be -y0 (rotation Rx(pi/2) Rz(gamma))')
        return IKResult(
            False, ORIENTATION,
            f'orientation is not reachable: {family}; it is off by {orientation_error:.3g} '
            f'(Frobenius norm, tolerance {tolerances.orientation:g})',
            orientation_error=orientation_error)
    x, y, z = position.tolist() if isinstance(position, np.ndarray) else map(float, position)
    raw, excess = solve_position_gamma(model, x, y, z, gamma, tolerances)
    if not raw:
        need = (f'the planar arm cannot reach the point at gamma = {gamma:.6g} rad'
                if chain is not None else
                f'the wrist at x = {x:.6g} m, gamma = {gamma:.6g} rad needs '
                f'|x - a1 - (a3 + a4) cos gamma| <= a2 = {model.a2:g} m')
        return IKResult(
            False, UNREACHABLE, f'position out of reach by {excess:.6g} m: {need}',
            reach_excess=excess, orientation_error=orientation_error)
    solutions = tuple(IKSolution(q, model.limits.contains(q)) for q in raw)
    candidates = [s.positions for s in solutions if ignore_limits or s.within_limits]
    if not candidates:
        violations = '; '.join(model.limits.violations(s.positions) for s in solutions)
        return IKResult(False, LIMITS, f'{len(solutions)} solution(s), none within the '
                        f'joint limits: {violations}', solutions,
                        orientation_error=orientation_error)
    if seed is not None and len(candidates) > 1:
        chosen = min(candidates, key=lambda q: joint_distance(model, q, seed))
    else:
        chosen = candidates[0]
    return IKResult(True, OK, '', solutions, chosen,
                    orientation_error=orientation_error)
