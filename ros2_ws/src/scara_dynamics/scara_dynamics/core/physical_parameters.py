"""A full, physically consistent parameter set from identified base parameters.

The base parameters fix 16 combinations of the 48 standard ones; the other 32
directions are invisible to the torques. The completion chooses them by staying
closest to the prior (the description the record was made with). A body is
physical when its pseudo-inertia
    J = [[tr(I^O)/2 1 - I^O, h], [h^T, m]]        (h = m c, I^O about the origin)
is positive definite: then m > 0 and the inertia about the centre of mass is
positive definite with principal moments obeying the triangle inequality (Wensing,
Kim and Slotine, 2017). J is linear in the link's parameters, so the problem
    min sum_k |J_k - J_k,prior|_F^2   subject to   K pi = beta,   J_k >= margin_k 1
is convex: the nearest point to the prior on the intersection of an affine set and
four positive-semidefinite cones, found by Dykstra's alternating projections (onto
the affine set: least-norm correction; onto a cone: eigenvalues clipped). When
the least-norm correction is already physical it is the answer at once; the last
step is the affine one, so K pi = beta holds to rounding. margin_k is 1 % of
the prior's lambda_min(J_k): no body comes out thinner than that. Friction
coefficients are base parameters of their own: taken as identified, and only a
value below zero (within noise of zero) is put at zero, which ``notes`` reports.
No rclpy import here.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scara_description.core.description import RobotDescription

from .base_parameters import BaseParameters
from .regressor import INERTIAL, split_link, standard_parameters

#: No body thinner than this share of its prior's thinnest direction (lambda_min(J_k)).
_MARGIN = 1e-2


class ConsistencyError(ValueError):
    """No physical body has these base parameters; the message says which link."""


def pseudo_inertia(link) -> np.ndarray:
    """J (4 x 4) of ten link parameters (m, h, I^O in Pinocchio's order)."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = link
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    out = np.empty((4, 4))
    out[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    out[:3, 3] = out[3, :3] = (hx, hy, hz)
    out[3, 3] = m
    return out


def lowest_eigenvalues(standard) -> np.ndarray:
    """lambda_min of the four links' pseudo-inertias."""
    standard = np.asarray(standard, dtype=float)
    return np.array([np.linalg.eigvalsh(pseudo_inertia(standard[10 * k:10 * k + 10]))[0]
                     for k in range(4)])


@dataclasses.dataclass(frozen=True)
class Completion:
    """The standard parameters chosen, the description they make, and what was done."""

    standard: np.ndarray
    description: RobotDescription
    notes: tuple[str, ...]


def complete(prior: RobotDescription, base: BaseParameters, beta, std=None) -> Completion:
    """The physical standard parameters closest to ``prior`` with K pi = beta."""
    beta = np.asarray(beta, dtype=float)
    prior_pi = standard_parameters(prior)
    k = base.K
    pi = prior_pi + np.linalg.pinv(k) @ (beta - k @ prior_pi)  # friction: pi_j = beta_j
    notes = []
    for j in range(INERTIAL, len(pi)):
        if pi[j] < 0.0:
            notes.append(f'{("viscous", "Coulomb")[(j - INERTIAL) // 4]} friction of joint '
                         f'{(j - INERTIAL) % 4 + 1} identified as {pi[j]:.3g}'
                         + (f' (std {std[base.columns.index(j)]:.3g})' if std is not None
                            and j in base.columns else '') + ': set to 0')
            pi[j] = 0.0
    rows = np.abs(k[:, INERTIAL:]).sum(axis=1) == 0  # the inertial base parameters
    k_in, beta_in = k[rows][:, :INERTIAL], beta[rows]
    margin = _MARGIN * lowest_eigenvalues(prior_pi)
    inertial, converged = _dykstra(prior_pi[:INERTIAL], k_in, beta_in, margin)
    if not converged:
        bad = int(np.argmin(lowest_eigenvalues(inertial) / margin)) + 1
        raise ConsistencyError(
            f'no physically consistent body has these base parameters (link {bad} would '
            'need a non-physical inertia): the record or its noise is not what a rigid arm '
            'makes')
    pi[:INERTIAL] = inertial
    description = describe(prior, pi)
    return Completion(pi, description, tuple(notes))


_UPPER = np.triu_indices(4)
#: Frobenius weights of J's ten distinct entries (an off-diagonal one counts twice)
_WEIGHTS = np.where(_UPPER[0] == _UPPER[1], 1.0, math.sqrt(2.0))


def _to_entries() -> np.ndarray:
    """E (40 x 40): the weighted distinct entries of the four J_k from pi (linear)."""
    rows = np.zeros((10, 10))
    for j in range(10):
        e = np.zeros(10)
        e[j] = 1.0
        rows[:, j] = pseudo_inertia(e)[_UPPER] * _WEIGHTS
    out = np.zeros((INERTIAL, INERTIAL))
    for k in range(4):
        out[10 * k:10 * k + 10, 10 * k:10 * k + 10] = rows
    return out


def _project_bodies(entries: np.ndarray, margin: np.ndarray) -> np.ndarray:
    """The nearest entries (Frobenius) with every J_k >= margin_k (eigenvalues clipped)."""
    out = entries.copy()
    for k in range(4):
        j = np.zeros((4, 4))
        j[_UPPER] = entries[10 * k:10 * k + 10] / _WEIGHTS
        j = j + np.triu(j, 1).T
        values, vectors = np.linalg.eigh(j)
        if values[0] < margin[k]:
            j = (vectors * np.maximum(values, margin[k])) @ vectors.T
            out[10 * k:10 * k + 10] = j[_UPPER] * _WEIGHTS
    return out


def _dykstra(prior_pi, k_in, beta_in, margin, iterations: int = 20000):
    """Dykstra's alternating projections: the point nearest the prior (in the entries of
    the J_k) on {K pi = beta} and {J_k >= margin}. Returns (pi, converged)."""
    e = _to_entries()
    e_inv = np.linalg.inv(e)
    a = k_in @ e_inv  # the constraint on the entries: a v = beta
    a_pinv = np.linalg.pinv(a)

    def affine(v):
        return v - a_pinv @ (a @ v - beta_in)

    x = e @ prior_pi
    p = np.zeros_like(x)
    q = np.zeros_like(x)
    for _ in range(iterations):
        y = affine(x + p)
        p = x + p - y
        x_new = _project_bodies(y + q, margin)
        q = y + q - x_new
        moved = np.abs(x_new - x).max()
        x = x_new
        if moved < 1e-15 * (1.0 + np.abs(x).max()):
            break
    v = affine(x)
    pi = e_inv @ v
    return pi, bool((lowest_eigenvalues(pi) > 0.5 * margin).all())


def describe(prior: RobotDescription, standard) -> RobotDescription:
    """``prior`` with the links and friction of a (physical) standard vector."""
    standard = np.asarray(standard, dtype=float)
    masses, coms, inertias = [], [], []
    for k in range(4):
        m, c, inertia = split_link(standard[10 * k:10 * k + 10])
        masses.append(m)
        coms += c.tolist()
        inertias += [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1],
                     inertia[0, 2], inertia[1, 2]]
    return prior.replace(**{
        'links.mass': masses, 'links.com': coms, 'links.inertia': [float(v) for v in inertias],
        'friction.viscous': standard[INERTIAL:INERTIAL + 4].tolist(),
        'friction.coulomb': standard[INERTIAL + 4:INERTIAL + 8].tolist()})
