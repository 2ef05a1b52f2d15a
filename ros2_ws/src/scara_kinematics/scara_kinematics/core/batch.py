"""Vectorised FK, IK and Jacobians over N x 4 arrays (workspace studies; no loop per row).

The seed's PRRP in closed form; any other arm of the class from its chain (dh's batched
product; its IK row by row, core.scara_ik's closed forms)."""
from __future__ import annotations

import numpy as np

from .dh import chain_jacobian_batch, dh_chain_batch
from .model import KinematicModel


def _angles(model: KinematicModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    theta2 = q[:, 1] + model.theta2_offset
    return theta2, theta2 + q[:, 2] + model.theta3_offset


def forward_batch(model: KinematicModel, q) -> tuple[np.ndarray, np.ndarray]:
    """Tool positions (N, 3) in m and tool angles gamma (N,) in rad for q (N, 4).

    The rotation of row i is Rx(pi/2) Rz(gamma[i]) (``rotations.arm_rotation``).
    """
    q = np.asarray(q, dtype=float)
    if model.chain is not None:
        tool = dh_chain_batch(model.description, q)[-1]
        chain = model.chain
        gamma = chain.gamma0 + q[:, chain.revolute] @ chain.signs[chain.revolute]
        return tool[:, :3, 3].copy(), gamma
    theta2, gamma = _angles(model, q)
    forearm = model.forearm
    position = np.empty((q.shape[0], 3))
    position[:, 0] = model.a1 + model.a2 * np.cos(theta2) + forearm * np.cos(gamma)
    position[:, 1] = -(model.y_offset + model.b4_offset) - q[:, 3]
    position[:, 2] = (q[:, 0] + model.b1_offset + model.a2 * np.sin(theta2)
                      + forearm * np.sin(gamma))
    return position, gamma


def inverse_batch(model: KinematicModel, position, gamma, reach_tolerance: float = 1e-9
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Both IK branches for N tool positions (N, 3) and tool angles (N,).

    Returns (solutions (N, 2, 4), reachable (N,), within_limits (N, 2)). Branch 0
    is theta2 = +acos, branch 1 is -acos (equal at the branch point); rows out of
    reach hold NaN.
    """
    position = np.asarray(position, dtype=float)
    gamma = np.asarray(gamma, dtype=float)
    if model.chain is not None:
        return _inverse_rows(model, position, gamma)
    forearm = model.forearm
    u = position[:, 0] - model.a1 - forearm * np.cos(gamma)
    reachable = np.abs(u) - model.a2 <= reach_tolerance
    c2 = np.clip(u / model.a2, -1.0, 1.0)
    base = np.where(reachable, np.arccos(c2), np.nan)
    theta2 = np.stack((base, -base), axis=1)  # (N, 2)
    two_pi = 2.0 * np.pi
    solutions = np.empty((position.shape[0], 2, 4))
    solutions[:, :, 0] = (position[:, 2, None] - model.a2 * np.sin(theta2)
                          - forearm * np.sin(gamma)[:, None] - model.b1_offset)
    solutions[:, :, 1] = np.pi - np.remainder(np.pi - (theta2 - model.theta2_offset), two_pi)
    solutions[:, :, 2] = np.pi - np.remainder(
        np.pi - (gamma[:, None] - theta2 - model.theta3_offset), two_pi)
    b4 = -(model.y_offset + model.b4_offset) - position[:, 1]
    solutions[:, :, 3] = np.where(reachable, b4, np.nan)[:, None]
    within = reachable[:, None] & ~model.limits.outside(solutions).any(axis=2)
    return solutions, reachable, within


def jacobian_batch(model: KinematicModel, q) -> np.ndarray:
    """Geometric Jacobians (N, 6, 4) in frame 0 for q (N, 4)."""
    q = np.asarray(q, dtype=float)
    if model.chain is not None:
        return chain_jacobian_batch(model.description, q)
    theta2, gamma = _angles(model, q)
    forearm = model.forearm
    lsg = forearm * np.sin(gamma)
    lcg = forearm * np.cos(gamma)
    j = np.zeros((q.shape[0], 6, 4))
    j[:, 0, 1] = -model.a2 * np.sin(theta2) - lsg
    j[:, 0, 2] = -lsg
    j[:, 1, 3] = -1.0
    j[:, 2, 0] = 1.0
    j[:, 2, 1] = model.a2 * np.cos(theta2) + lcg
    j[:, 2, 2] = lcg
    j[:, 4, 1] = -1.0
    j[:, 4, 2] = -1.0
    return j


def _inverse_rows(model: KinematicModel, position, gamma):
    """inverse_batch of an arm of the chain: its (at most two) solutions row by row, the
    second equal to the first where there is one alone."""
    solutions = np.full((position.shape[0], 2, 4), np.nan)
    reachable = np.zeros(position.shape[0], dtype=bool)
    for i, (point, angle) in enumerate(zip(position, gamma)):
        found, _ = model.chain.solve(*point.tolist(), float(angle))
        if found:
            reachable[i] = True
            solutions[i, 0] = found[0]
            solutions[i, 1] = found[-1]
    within = reachable[:, None] & ~model.limits.outside(solutions).any(axis=2)
    return solutions, reachable, within
