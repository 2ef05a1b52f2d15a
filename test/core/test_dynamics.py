"""Closed-form dynamics against Pinocchio, and the identities of a Lagrangian model."""
import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import CONFIG
from scara_description.core.description import from_parameters, load_description
from scara_dynamics.core.backends import make_dynamics
from scara_dynamics.core.closed_form import ClosedFormDynamics
from scara_dynamics.core.pinocchio_dynamics import PinocchioDynamics

ROBOT = load_description(str(CONFIG))
SEED = 4242


def random_robot(rng, base=None):
    """The default arm (or ``base``) with random physical inertial data: boxes of random
    size and mass, rotated arbitrarily (products of inertia), centres of mass offset in
    x, y, z; gravity in a random direction."""
    params = (base or ROBOT).to_parameters()
    mass, com, inertia = [], [], []
    for _ in range(4):
        m = rng.uniform(0.2, 5.0)
        x, y, z = rng.uniform(0.02, 0.4, size=3)
        box = m / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
        rotation = pin.exp3(rng.normal(size=3))
        tensor = rotation @ box @ rotation.T
        mass.append(m)
        com += list(rng.uniform(-0.15, 0.15, size=3))
        inertia += [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2],
                    tensor[1, 2]]
    params['robot.links.mass'] = mass
    params['robot.links.com'] = com
    params['robot.links.inertia'] = inertia
    params['robot.gravity'] = list(rng.normal(scale=5.0, size=3))
    return from_parameters(params)


def random_state(rng):
    q = rng.uniform([0.0, -math.pi, -math.pi, 0.0], [0.5, math.pi, math.pi, 0.2])
    return q, rng.uniform(-3, 3, size=4), rng.uniform(-10, 10, size=4)


def close(a, b, rel=1e-9):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.max(np.abs(b))))
    assert np.max(np.abs(a - b)) <= rel * scale, f'\nclosed form:\n{a}\npinocchio:\n{b}'


@pytest.mark.parametrize('trial', range(20))
def test_closed_form_equals_pinocchio(trial):
    rng = np.random.default_rng(SEED + trial)
    robot = random_robot(rng)
    ours, theirs = ClosedFormDynamics(robot), PinocchioDynamics(robot)
    for _ in range(10):
        q, qd, qdd = random_state(rng)
        close(ours.mass_matrix(q), theirs.mass_matrix(q))
        close(ours.gravity(q), theirs.gravity(q))
        close(ours.coriolis(q, qd), theirs.coriolis(q, qd))
        close(ours.inverse_dynamics(q, qd, qdd), theirs.inverse_dynamics(q, qd, qdd))
        tau = rng.uniform(-20, 20, size=4)
        close(ours.forward_dynamics(q, qd, tau), theirs.forward_dynamics(q, qd, tau))
        close(ours.kinetic_energy(q, qd), theirs.kinetic_energy(q, qd))
        close(ours.potential_energy(q), theirs.potential_energy(q))
        # Pinocchio's C is also built from Christoffel symbols (Mdot - 2C skew)
        close(ours.coriolis_matrix(q, qd), theirs.coriolis_matrix(q, qd))


def test_lagrangian_identities():
    rng = np.random.default_rng(SEED + 100)
    robot = random_robot(rng)
    model = ClosedFormDynamics(robot)
    h = 1e-6
    for _ in range(30):
        q, qd, _ = random_state(rng)
        m = model.mass_matrix(q)
        np.testing.assert_allclose(m, m.T, atol=0)
        assert np.linalg.eigvalsh(m)[0] > 0.0
        # Mdot by a central difference along qd; N = Mdot - 2C must be skew-symmetric
        mdot = (model.mass_matrix(q + h * qd) - model.mass_matrix(q - h * qd)) / (2 * h)
        n = mdot - 2.0 * model.coriolis_matrix(q, qd)
        np.testing.assert_allclose(n, -n.T, atol=1e-7)
        np.testing.assert_allclose(model.coriolis_matrix(q, qd) @ qd, model.coriolis(q, qd),
                                   atol=1e-12)
        # g = dV/dq by central differences
        grad = [(model.potential_energy(q + h * e) - model.potential_energy(q - h * e))
                / (2 * h) for e in np.eye(4)]
        np.testing.assert_allclose(model.gravity(q), grad, atol=1e-7)


def test_energy_rate_equals_power_without_gravity():
    # dE/dt = qd^T tau along a motion integrated with RK4 (no gravity, constant tau)
    rng = np.random.default_rng(SEED + 200)
    robot = random_robot(rng).replace(gravity=[0.0, 0.0, 0.0])
    model = ClosedFormDynamics(robot)
    tau = rng.uniform(-2, 2, size=4)
    q, qd = np.array([0.2, 0.3, -0.4, 0.1]), np.array([0.1, 0.5, -0.7, 0.05])
    dt, steps = 1e-4, 2000

    def f(x):
        return np.concatenate((x[4:], model.forward_dynamics(x[:4], x[4:], tau)))

    x = np.concatenate((q, qd))
    energy0, work = model.kinetic_energy(q, qd), 0.0
    for _ in range(steps):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        # power qd . tau integrated by Simpson's rule over the step
        work += dt / 6 * (x[4:] + 2 * (x + 0.5 * dt * k1)[4:] + 2 * (x + 0.5 * dt * k2)[4:]
                          + (x + dt * k3)[4:]) @ tau
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    gained = model.kinetic_energy(x[:4], x[4:]) - energy0
    assert gained == pytest.approx(work, rel=1e-6, abs=1e-9)


def test_design_sanity_figures():
    # DESIGN §1 with the default parameters at q = (0.08, 0.3, 0.2, 0.05).
    # M11 = m1 + m2 + m3 + m4 = 5 + 3 + 2 + 0.5 = 10.5 (every link rides on the rail).
    q = [0.08, 0.3, 0.2, 0.05]
    qd, qdd = [0.1, 0.5, -0.3, 0.05], [0.2, 1.0, -1.0, 0.1]
    for backend in ('closed_form', 'generated', 'pinocchio'):
        model = make_dynamics(ROBOT, backend)
        assert model.mass_matrix(q)[0, 0] == pytest.approx(10.5, abs=1e-12)
        np.testing.assert_allclose(model.inverse_dynamics(q, qd, qdd),
                                   [3.503139, 1.085694, 0.220279, -4.853325], atol=5e-7)
    # only the quill carries gravity: g = (0, 0, 0, -m4 |g|) = (0, 0, 0, -0.5 * 9.80665)
    np.testing.assert_allclose(make_dynamics(ROBOT).gravity(q), [0, 0, 0, -4.903325],
                               atol=1e-12)


def test_unknown_backend_is_named():
    with pytest.raises(ValueError, match="unknown backend 'mujoco'"):
        make_dynamics(ROBOT, 'mujoco')
