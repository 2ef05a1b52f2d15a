"""Closed-form inverse kinematics of any arm of the SCARA class (core.scara_class), from
its DH chain alone. No rclpy here.

Every revolute axis is parallel to u and the lift runs along u, so the tool's rotation
is a turn about u by psi = sum of s_k q_k over the revolute joints (s_k = +1 or -1 as
joint k's axis is u or -u), and its height along u moves with the lift alone:
    u . p(q) = u . p(0) + s_lift q_lift.
The lift commutes with every other joint (a translation along u with turns about u and
slides across it), so what is left is a planar chain of three joints: two revolute
joints and a rail, or three revolute joints. Written as a product of exponentials on
the chain at q = 0, G = T g0^-1 = e^(xi_1 q_1) e^(xi_2 q_2) e^(xi_3 q_3) (in the
plane), each case is two small problems with every solution in closed form:
  - three revolute joints a, b, c (centres c_a, c_b, c_c at q = 0): G fixes c_c's image,
    W = G c_c = e^(xi_a q_a) e^(xi_b q_b) c_c, so |W - c_a| = |e^(xi_b q_b) c_c - c_a|
    (the law of cosines in q_b: two branches, one where they meet), then q_a turns
    e^(xi_b q_b) c_c onto W, and q_c makes up psi;
  - a rail r and two revolute joints a, b in any order: the rail's slide d enters a
    distance |... - c_a| = |c_b - c_a| (or its kin) as a quadratic in d (two roots, one
    where they meet), then q_a turns one point onto another and q_b makes up psi.
Each solution is checked against the chain's FK; revolute angles are wrapped to
(-pi, pi].
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scara_description.core.description import RobotDescription
from scara_description.core.scara_class import classify

from .dh import dh_chain, joint_frames

#: Below this, a discriminant is taken as zero (a branch point: the two solutions meet).
BRANCH_TOL = 1e-12
#: A solution's FK must land within this of the target (m, and rad of rotation).
CHECK_TOL = 1e-8


@dataclasses.dataclass(frozen=True)
class PlanarChain:
    """The arm seen along u: per joint its role, sign, centre (revolute) or direction
    (rail) in plane coordinates at q = 0, and the tool at q = 0."""

    u: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    roles: tuple[str, ...]
    signs: tuple[int, ...]
    points: tuple  # revolute: centre (2,); rail: direction (2,); lift: None
    tool0: np.ndarray  # 4x4, q = 0
    lift: int


def planar_chain(description: RobotDescription) -> PlanarChain:
    place = classify(description.joint_types, description.dh_convention, description.dh_a,
                     description.dh_d, description.dh_alpha, description.dh_theta,
                     description.joint_names)
    u = np.array(place.u)
    e1 = np.cross(u, [1.0, 0.0, 0.0])
    if np.linalg.norm(e1) < 0.5:
        e1 = np.cross(u, [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    zero = np.zeros(4)
    frames = joint_frames(description, zero)
    points = []
    for k, role in enumerate(place.roles):
        origin, axis = frames[k][:3, 3], frames[k][:3, 2]
        if role == 'revolute':
            points.append(np.array([origin @ e1, origin @ e2]))
        elif role == 'rail':
            points.append(np.array([axis @ e1, axis @ e2]))
        else:
            points.append(None)
    return PlanarChain(u, e1, e2, place.roles, place.signs, tuple(points),
                       dh_chain(description, zero)[-1], place.roles.index('lift'))


def _rot(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _turn(centre, angle, point):
    return centre + _rot(angle) @ (point - centre)


def _angle_between(a: np.ndarray, b: np.ndarray) -> float:
    """The turn taking direction a onto direction b (both nonzero)."""
    return math.atan2(a[0] * b[1] - a[1] * b[0], a @ b)


def _wrap(angle: float) -> float:
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def _quadratic(a: float, b: float, c: float) -> list[float]:
    """Real roots of a x^2 + b x + c (a != 0); one at a double root."""
    disc = b * b - 4.0 * a * c
    scale = max(b * b, abs(4.0 * a * c), 1e-300)
    if disc < -BRANCH_TOL * scale:
        return []
    if disc <= BRANCH_TOL * scale:
        return [-b / (2.0 * a)]
    root = math.sqrt(disc)
    return [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)]


def _circle_angles(centre, point, pivot, radius_to) -> list[float]:
    """Turns t of ``point`` about ``pivot`` with |turned - centre| = radius_to."""
    v = point - pivot
    w = pivot - centre
    # |w + R(t) v|^2 = |w|^2 + |v|^2 + 2 (w . R(t) v) = radius_to^2, where
    # w . R(t) v = cos t (w . v) + sin t (w1 v0 - w0 v1) = amplitude cos(t - base)
    a, b = float(w @ v), float(w[1] * v[0] - w[0] * v[1])
    rhs = (radius_to ** 2 - w @ w - v @ v) / 2.0
    amplitude = math.hypot(a, b)
    if amplitude < 1e-15:
        return []
    ratio = rhs / amplitude
    if abs(ratio) > 1.0 + BRANCH_TOL:
        return []
    base = math.atan2(b, a)
    spread = math.acos(max(-1.0, min(1.0, ratio)))
    if spread <= math.sqrt(BRANCH_TOL):
        return [base]
    return [base - spread, base + spread]


def inverse_all(description: RobotDescription, target: np.ndarray,
                chain: PlanarChain | None = None) -> list[np.ndarray]:
    """Every joint vector whose tool pose (DH frame 4 in frame 0) is ``target`` (4x4):
    [] when the pose is out of reach (a rotation not about u, or no planar solution)."""
    return inverse_with_reach(description, target, chain)[0]


def inverse_with_reach(description: RobotDescription, target: np.ndarray,
                       chain: PlanarChain | None = None) -> tuple[list[np.ndarray], float]:
    """(inverse_all's solutions, how far (m) the planar arm misses the target's point):
    the excess is 0 with solutions, > 0 without (inf for a rotation not about u)."""
    chain = chain or planar_chain(description)
    u, e1, e2 = chain.u, chain.e1, chain.e2
    turn = target[:3, :3] @ chain.tool0[:3, :3].T
    if np.linalg.norm(turn @ u - u) > CHECK_TOL:
        return [], math.inf  # the tool can only turn about u
    psi = math.atan2(e2 @ turn @ e1, e1 @ turn @ e1)
    q = np.zeros(4)
    q[chain.lift] = chain.signs[chain.lift] * float(u @ (target[:3, 3] - chain.tool0[:3, 3]))
    # the planar motion G = T g0^-1, the lift taken out: a point x of the plane -> G x
    offset = target[:3, 3] - turn @ chain.tool0[:3, 3] - q[chain.lift] * chain.signs[
        chain.lift] * u
    shift = np.array([offset @ e1, offset @ e2])
    spin = _rot(psi)

    def moved(point):
        return spin @ point + shift

    planar = [k for k in range(4) if k != chain.lift]
    roles = [chain.roles[k] for k in planar]
    solutions = []
    for values in _planar_solutions(chain, planar, roles, psi, moved):
        candidate = q.copy()
        candidate[planar] = values
        solutions.append(candidate)
    solutions = _checked(description, target, solutions)
    if solutions:
        return solutions, 0.0
    return [], max(_reach_excess(chain, planar, roles, psi, moved), 0.0)


def _perpendicular(direction: np.ndarray, vector: np.ndarray) -> float:
    """Distance of ``vector``'s tip from the line through 0 along ``direction``."""
    unit = direction / np.linalg.norm(direction)
    return abs(float(unit[0] * vector[1] - unit[1] * vector[0]))


def _reach_excess(chain, planar, roles, psi, moved) -> float:
    """How far the target's point lies outside what the planar arm reaches (m): the
    distance each case of _planar_solutions needs, less the nearest the arm gets."""
    p = [chain.points[k] for k in planar]
    revolute = [i for i, r in enumerate(roles) if r == 'revolute']
    if len(revolute) == 3:  # |W - c_a| must lie in [|l1 - l2|, l1 + l2]
        c_a, c_b, c_c = p
        reach = float(np.linalg.norm(moved(c_c) - c_a))
        l1, l2 = float(np.linalg.norm(c_b - c_a)), float(np.linalg.norm(c_c - c_b))
        return max(reach - (l1 + l2), abs(l1 - l2) - reach)
    rail = roles.index('rail')
    a, b = revolute
    c_a, c_b, r = p[a], p[b], p[rail]
    w = moved(c_b)
    length = float(np.linalg.norm(c_b - c_a))
    if rail == 0:  # |w - d r - c_a| = |c_b - c_a| for some d
        return _perpendicular(r, w - c_a) - length
    if rail == 1:  # |c_b - c_a + d r| = |w - c_a| for some d
        return _perpendicular(r, c_b - c_a) - float(np.linalg.norm(w - c_a))
    return _perpendicular(_rot(psi) @ r, w - c_a) - length


def _planar_solutions(chain, planar, roles, psi, moved):
    s = [chain.signs[k] for k in planar]
    p = [chain.points[k] for k in planar]
    revolute = [i for i, r in enumerate(roles) if r == 'revolute']
    if len(revolute) == 3:  # a, b, c
        c_a, c_b, c_c = p
        w = moved(c_c)
        for t_b in _circle_angles(c_a, c_c, c_b, float(np.linalg.norm(w - c_a))):
            elbow = _turn(c_b, t_b, c_c)
            if np.linalg.norm(elbow - c_a) < 1e-15:
                continue
            t_a = _angle_between(elbow - c_a, w - c_a)
            t_c = psi - t_a - t_b
            yield [s[0] * t_a, s[1] * t_b, s[2] * t_c]
        return
    rail = roles.index('rail')
    a, b = revolute  # the revolute joints in chain order
    c_a, c_b = p[a], p[b]
    r = p[rail]
    if rail == 0:  # d r, then a, then b: G c_b = c_a + R(t_a)(c_b - c_a) + d r
        w = moved(c_b)
        for d in _quadratic(r @ r, -2.0 * r @ (w - c_a),
                            (w - c_a) @ (w - c_a) - (c_b - c_a) @ (c_b - c_a)):
            t_a = _angle_between(c_b - c_a, w - d * r - c_a)
            yield _rail_values(rail, d, s[a] * t_a, s[b] * (psi - t_a))
    elif rail == 1:  # a, then d r, then b: G c_b = c_a + R(t_a)(c_b + d r - c_a)
        w = moved(c_b)
        v = c_b - c_a
        for d in _quadratic(r @ r, 2.0 * r @ v, v @ v - (w - c_a) @ (w - c_a)):
            t_a = _angle_between(v + d * r, w - c_a)
            yield _rail_values(rail, d, s[a] * t_a, s[b] * (psi - t_a))
    else:  # a, then b, then d r: G (c_b - d r) = e^(xi_a t_a) c_b
        w = moved(c_b)
        rr = _rot(psi) @ r  # G's turn applied to the rail's direction
        for d in _quadratic(rr @ rr, -2.0 * rr @ (w - c_a),
                            (w - c_a) @ (w - c_a) - (c_b - c_a) @ (c_b - c_a)):
            t_a = _angle_between(c_b - c_a, w - d * rr - c_a)
            yield _rail_values(rail, d, s[a] * t_a, s[b] * (psi - t_a))


def _rail_values(rail: int, d: float, first: float, second: float) -> list[float]:
    values = [first, second]
    values.insert(rail, d)
    return values


def _checked(description, target, solutions) -> list[np.ndarray]:
    kept = []
    revolute = description.is_revolute
    for q in solutions:
        q = np.array(q, dtype=float)
        q[revolute] = [_wrap(v) for v in q[revolute]]
        pose = dh_chain(description, q)[-1]
        if (np.linalg.norm(pose[:3, 3] - target[:3, 3]) > CHECK_TOL
                or np.linalg.norm(pose[:3, :3] - target[:3, :3]) > CHECK_TOL):
            continue
        if any(np.allclose(q, other, atol=1e-9) for other in kept):
            continue
        kept.append(q)
    return kept
