"""A second route to the equations of motion: the Lagrangian, differentiated by sympy.

Independent of closed_form.py's planar derivation: the centres of mass come from
the full 3-D DH chain, the angular velocities from [w]x = Rdot R^T, the mass matrix
from the links' Jacobians and full inertia tensors, and tau = d/dt dL/dqd - dL/dq
symbolically (expanded through M(q), below).
This is the suite's Simscape: the same model reached another way.
"""
import numpy as np
import pytest
import sympy as sp
from scara_dynamics.core.closed_form import ClosedFormDynamics
from test_dynamics import random_robot, random_state


def symbolic_tau(robot):
    q = sp.symbols('q1:5')
    qd = sp.symbols('qd1:5')
    qdd = sp.symbols('qdd1:5')
    transform = sp.eye(4)
    mass_matrix, potential = sp.zeros(4, 4), 0
    gravity = sp.Matrix([float(v) for v in robot.gravity])
    for k in range(4):
        revolute = robot.joint_types[k] == 'revolute'
        theta = float(robot.dh_theta[k]) + (q[k] if revolute else 0)
        d = float(robot.dh_d[k]) + (0 if revolute else q[k])
        a, alpha = float(robot.dh_a[k]), float(robot.dh_alpha[k])
        ct, st = sp.cos(theta), sp.sin(theta)
        ca, sa = sp.cos(alpha), sp.sin(alpha)
        transform = transform * sp.Matrix([[ct, -st * ca, st * sa, a * ct],
                                           [st, ct * ca, -ct * sa, a * st],
                                           [0, sa, ca, d], [0, 0, 0, 1]])
        rotation = transform[:3, :3]
        centre = rotation * sp.Matrix(robot.com[k].tolist()) + transform[:3, 3]
        linear = centre.jacobian(q)  # v = linear qd
        angular = sp.zeros(3, 4)  # w = angular qd: column i from [dR/dq_i R^T]x
        for i in range(4):
            skew = rotation.diff(q[i]) * rotation.T
            angular[:, i] = sp.Matrix([skew[2, 1], skew[0, 2], skew[1, 0]])
        inertia = rotation * sp.Matrix(robot.inertia[k].tolist()) * rotation.T
        mass = float(robot.mass[k])
        mass_matrix += mass * linear.T * linear + angular.T * inertia * angular
        potential += -mass * (gravity.T * centre)[0]
    # L = qd^T M(q) qd / 2 - V(q), so d/dt dL/dqd_i - dL/dq_i is
    #   sum_j M_ij qdd_j + sum_jk (dM_ij/dq_k - dM_jk/dq_i / 2) qd_j qd_k + dV/dq_i
    # (M's derivatives, each symmetric pair once: a fifth of the time of L's momenta)
    slopes = [sp.zeros(4, 4) for _ in range(4)]
    for k in range(4):
        for i in range(4):
            for j in range(i, 4):
                slopes[k][i, j] = slopes[k][j, i] = sp.diff(mass_matrix[i, j], q[k])
    tau = []
    for i in range(4):
        value = sum(mass_matrix[i, j] * qdd[j] for j in range(4)) + sp.diff(potential, q[i])
        for j in range(4):
            for k in range(4):
                value += (slopes[k][i, j] - slopes[i][j, k] / 2) * qd[j] * qd[k]
        tau.append(value)
    return sp.lambdify((q, qd, qdd), tau, 'numpy', cse=True)


@pytest.mark.parametrize('trial', range(2))
def test_closed_form_equals_the_symbolic_lagrangian(trial):
    rng = np.random.default_rng(900 + trial)
    robot = random_robot(rng)
    tau = symbolic_tau(robot)
    model = ClosedFormDynamics(robot)
    for _ in range(20):
        q, qd, qdd = random_state(rng)
        expected = np.array(tau(q, qd, qdd), dtype=float)
        got = model.inverse_dynamics(q, qd, qdd)
        assert np.max(np.abs(got - expected)) <= 1e-9 * max(1.0, np.max(np.abs(expected))), \
            f'closed form {got}\nsympy       {expected}'
