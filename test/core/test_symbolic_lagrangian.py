"""A second route to the equations of motion: the Lagrangian, differentiated by sympy.

Independent of closed_form.py's planar derivation: the centres of mass come from
the full 3-D DH chain, the angular velocities from [w]x = Rdot R^T, the rotational
energy from the full inertia tensor, and tau = d/dt dL/dqd - dL/dq symbolically.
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
    kinetic, potential = 0, 0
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
        velocity = centre.jacobian(q) * sp.Matrix(qd)
        rotation_dot = sum((rotation.diff(q[i]) * qd[i] for i in range(4)), sp.zeros(3, 3))
        omega_skew = rotation_dot * rotation.T
        omega = sp.Matrix([omega_skew[2, 1], omega_skew[0, 2], omega_skew[1, 0]])
        inertia = rotation * sp.Matrix(robot.inertia[k].tolist()) * rotation.T
        mass = float(robot.mass[k])
        kinetic += mass / 2 * (velocity.T * velocity)[0] + (omega.T * inertia * omega)[0] / 2
        potential += -mass * (gravity.T * centre)[0]
    lagrangian = kinetic - potential
    tau = []
    for i in range(4):
        momentum = sp.diff(lagrangian, qd[i])
        rate = sum(sp.diff(momentum, q[j]) * qd[j] + sp.diff(momentum, qd[j]) * qdd[j]
                   for j in range(4))
        tau.append(rate - sp.diff(lagrangian, q[i]))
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
