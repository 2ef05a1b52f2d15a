"""The Euler-Lagrange model of any arm of the SCARA class, generated from its description:
derived by sympy from the DH chain (either convention), compiled to numpy, cached per
description. No rclpy here.

With link k's centre of mass c_k(q) (com in frame k) and its angular velocity
omega_k = Jw_k qd (the axes of joints 1..k: revolute ones only),
    M(q) = sum_k m_k Jv_k^T Jv_k + Jw_k^T (R_k I_k R_k^T) Jw_k,   Jv_k = dc_k/dq,
    C(q, qd) qd = (sum_j dM/dq_j qd_j) qd - 1/2 [qd^T (dM/dq_i) qd]_i,
    g(q) = -sum_k m_k Jv_k^T g_0,
the Lagrangian's equations M qdd + C qd + g = tau written through the Jacobians (the
seed's hand-derived closed form, closed_form.py, is this model on the seed; the tests
show it, and show Pinocchio's RNEA and CRBA equal to it on other arms). The numbers of
the description are in the expressions before they are differentiated, so what is
compiled is the arm's own model, common subexpressions shared. sympy is imported when a
model is first derived (about 0.6 s for one of these arms, then ~40 us a tau here).
"""
from __future__ import annotations

import hashlib
import json
import math

import numpy as np
from scara_description.core.description import REVOLUTE, RobotDescription
from scara_description.core.scara_class import MODIFIED


def _sympy():
    """sympy, imported when a model is derived (a node that never asks pays nothing)."""
    import sympy

    return sympy


def _number(value: float):
    """A float of the description as sympy takes it: 0 and +-1 exactly (cos(pi/2) and
    the like then come out as zeros that the derivatives drop)."""
    sp = _sympy()
    value = float(value)
    for exact in (0.0, 1.0, -1.0):
        if abs(value - exact) < 1e-15:
            return sp.Integer(int(exact))
    return sp.Float(value, 17)


def _cos_sin(angle):
    if isinstance(angle, (int, float)):  # a constant of the table
        return _number(math.cos(angle)), _number(math.sin(angle))
    sp = _sympy()
    return sp.cos(angle), sp.sin(angle)


def _rx(alpha):
    c, s = _cos_sin(alpha)
    return _sympy().Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _rz(theta):
    c, s = _cos_sin(theta)
    return _sympy().Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _move(x=0, y=0, z=0):
    return _sympy().Matrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])


def derive(description: RobotDescription):
    """(q, qd, M, C qd, g) as sympy expressions of q = q1..q4, qd = qd1..qd4."""
    sp = _sympy()
    q = sp.symbols('q1:5', real=True)
    qd = sp.symbols('qd1:5', real=True)
    modified = description.dh_convention == MODIFIED
    current = sp.eye(4)
    axes = []  # joint k's axis in frame 0, for the links after it
    links = []
    for k in range(4):
        revolute = description.joint_types[k] == REVOLUTE
        theta = (_number(description.dh_theta[k]) + q[k] if revolute
                 else float(description.dh_theta[k]))
        d = _number(description.dh_d[k]) + (0 if revolute else q[k])
        a, alpha = _number(description.dh_a[k]), float(description.dh_alpha[k])
        if modified:
            current = current * _rx(alpha) * _move(x=a)
            axes.append(current[:3, 2] if revolute else None)
            current = current * _rz(theta) * _move(z=d)
        else:
            axes.append(current[:3, 2] if revolute else None)
            current = current * _rz(theta) * _move(z=d) * _move(x=a) * _rx(alpha)
        links.append(current)
    gravity = sp.Matrix([_number(v) for v in description.gravity])
    mass_matrix = sp.zeros(4, 4)
    gravity_torque = sp.zeros(4, 1)
    for k, transform in enumerate(links):
        rotation = transform[:3, :3]
        centre = rotation * sp.Matrix([_number(v) for v in description.com[k]]) \
            + transform[:3, 3]
        jv = centre.jacobian(q)
        jw = sp.zeros(3, 4)
        for j in range(k + 1):
            if axes[j] is not None:
                jw[:, j] = axes[j]
        inertia = rotation * sp.Matrix([[_number(v) for v in row]
                                        for row in description.inertia[k]]) * rotation.T
        mass = _number(description.mass[k])
        mass_matrix += mass * jv.T * jv + jw.T * inertia * jw
        gravity_torque += -mass * jv.T * gravity
    derivatives = [mass_matrix.diff(q[j]) for j in range(4)]
    velocity = sp.Matrix(qd)
    rate = sum((derivatives[j] * qd[j] for j in range(4)), sp.zeros(4, 4))
    coriolis = rate * velocity - sp.Matrix(
        [(velocity.T * derivatives[i] * velocity)[0] / 2 for i in range(4)])
    return q, qd, mass_matrix, coriolis, gravity_torque


def _key(description: RobotDescription) -> str:
    """What the model depends on: the chain and the inertial set (not limits, friction)."""
    params = description.to_parameters()
    used = {k: v for k, v in params.items() if k.startswith(('robot.dh.', 'robot.links.',
                                                             'robot.gravity',
                                                             'robot.joint_types'))}
    return hashlib.sha256(json.dumps(used, sort_keys=True).encode()).hexdigest()


#: compiled models by _key: a description of the same chain and inertias shares one
_COMPILED: dict[str, tuple] = {}


def _compiled(description: RobotDescription) -> tuple:
    key = _key(description)
    if key not in _COMPILED:
        sp = _sympy()
        q, qd, mass_matrix, coriolis, gravity = derive(description)
        _COMPILED[key] = (sp.lambdify([q], mass_matrix, 'numpy', cse=True),
                          sp.lambdify([q, qd], coriolis, 'numpy', cse=True),
                          sp.lambdify([q], gravity, 'numpy', cse=True))
    return _COMPILED[key]


class GeneratedDynamics:
    """M, C qd, g, tau and qdd of the arm, from its generated model (compiled once per
    description: a second description of the same chain and inertias shares it)."""

    name = 'generated'

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        self._mass, self._coriolis, self._gravity = _compiled(description)

    def mass_matrix(self, q) -> np.ndarray:
        return np.array(self._mass(tuple(q)), dtype=float)

    def coriolis(self, q, qd) -> np.ndarray:
        """C(q, qd) qd (N, N m)."""
        return np.array(self._coriolis(tuple(q), tuple(qd)), dtype=float).reshape(4)

    def gravity(self, q) -> np.ndarray:
        return np.array(self._gravity(tuple(q)), dtype=float).reshape(4)

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        return (self.mass_matrix(q) @ np.asarray(qdd, dtype=float) + self.coriolis(q, qd)
                + self.gravity(q))

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        return np.linalg.solve(self.mass_matrix(q), np.asarray(tau, dtype=float)
                               - self.coriolis(q, qd) - self.gravity(q))

    def kinetic_energy(self, q, qd) -> float:
        qd = np.asarray(qd, dtype=float)
        return 0.5 * float(qd @ self.mass_matrix(q) @ qd)
