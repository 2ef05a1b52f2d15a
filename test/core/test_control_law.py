"""The computed-torque law: on a perfect model the closed loop is e'' + Kd e' + Kp e = 0."""
import numpy as np
import pinocchio as pin
import pytest
from conftest import CONFIG
from scara_control.core.control_law import ComputedTorqueLaw, critically_damped
from scara_description.core.description import load_description
from scara_dynamics.core.backends import make_dynamics
from scara_kinematics.core.pinocchio_model import build_pinocchio_model
from test_dynamics import random_robot, random_state

ROBOT = load_description(str(CONFIG))
BIG = np.full(4, 1e9)  # no saturation


def plant_acceleration(robot, q, qd, tau):
    """The true arm's qdd by Pinocchio's aba (a second route to the law's closed form)."""
    model = build_pinocchio_model(robot)
    return pin.aba(model, model.createData(), q, qd, tau)


@pytest.mark.parametrize('backend', ['closed_form', 'generated', 'pinocchio'])
@pytest.mark.parametrize('trial', range(5))
def test_error_dynamics_are_exact_on_a_perfect_model(backend, trial):
    rng = np.random.default_rng(100 + trial)
    robot = random_robot(rng)
    kp, kd = rng.uniform(10, 500, size=4), rng.uniform(1, 50, size=4)
    law = ComputedTorqueLaw(make_dynamics(robot, backend), kp, kd, BIG)
    q, qd, _ = random_state(rng)
    q_ref, qd_ref, qdd_ref = random_state(rng)
    out = law.compute(q, qd, q_ref, qd_ref, qdd_ref)
    qdd = plant_acceleration(robot, q, qd, out.commanded)
    e, ed = q_ref - q, qd_ref - qd
    # e'' = qdd_ref - qdd must equal -(Kd e' + Kp e)
    scale = 1.0 + float(np.max(np.abs(qdd)))
    np.testing.assert_allclose(qdd_ref - qdd, -(kd * ed + kp * e), rtol=0, atol=1e-9 * scale)
    np.testing.assert_array_equal(out.error, e)
    np.testing.assert_array_equal(out.error_rate, ed)
    assert not out.saturated.any()


@pytest.mark.parametrize('backend', ['closed_form', 'generated', 'pinocchio'])
@pytest.mark.parametrize('trial', range(5))
def test_each_term_is_pinocchios_with_friction(backend, trial):
    """feedforward = rnea(q, qd, qdd_d) + viscous qd + coulomb sign(qd), feedback =
    crba(q) (Kd e' + Kp e): Pinocchio's two algorithms against the law's own route (the
    closed form's fused products, on floats), one joint at rest (sign 0)."""
    rng = np.random.default_rng(200 + trial)
    robot = random_robot(rng)
    viscous, coulomb = rng.uniform(0, 2, size=4), rng.uniform(0, 3, size=4)
    kp, kd = rng.uniform(10, 500, size=4), rng.uniform(1, 50, size=4)
    law = ComputedTorqueLaw(make_dynamics(robot, backend), kp, kd, BIG, (viscous, coulomb))
    q, qd, _ = random_state(rng)
    qd[trial % 4] = 0.0
    q_ref, qd_ref, qdd_ref = random_state(rng)
    out = law.compute(q, qd, q_ref, qd_ref, qdd_ref)
    model = build_pinocchio_model(robot)
    data = model.createData()
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    feedforward = pin.rnea(model, data, q, qd, qdd_ref) + viscous * qd + coulomb * np.sign(qd)
    feedback = mass @ (kd * (qd_ref - qd) + kp * (q_ref - q))
    np.testing.assert_allclose(out.feedforward, feedforward, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out.feedback, feedback, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out.commanded, feedforward + feedback, rtol=1e-12, atol=1e-9)


def test_on_the_reference_the_plant_gets_exactly_the_reference_acceleration():
    law = ComputedTorqueLaw(make_dynamics(ROBOT), *critically_damped(20.0), BIG)
    q, qd, qdd = (np.array([0.08, 0.3, 0.2, 0.05]), np.array([0.1, 0.5, -0.3, 0.05]),
                  np.array([0.2, 1.0, -1.0, 0.1]))
    out = law.compute(q, qd, q, qd, qdd)
    np.testing.assert_array_equal(out.feedback, np.zeros(4))
    # tau is the inverse dynamics: the DESIGN figure
    np.testing.assert_allclose(out.commanded, [3.503139, 1.085694, 0.220279, -4.853325],
                               atol=1e-6)
    np.testing.assert_allclose(plant_acceleration(ROBOT, q, qd, out.commanded), qdd,
                               atol=1e-12)


def test_default_gains_are_critically_damped_at_20_rad_s():
    kp, kd = critically_damped(20.0)
    np.testing.assert_array_equal(kp, [400.0] * 4)
    np.testing.assert_array_equal(kd, [40.0] * 4)
    # characteristic polynomial s^2 + Kd s + Kp = (s + 20)^2: a double root
    assert np.allclose(np.roots([1.0, kd[0], kp[0]]), [-20.0, -20.0])


def test_saturation_clips_and_flags():
    law = ComputedTorqueLaw(make_dynamics(ROBOT), *critically_damped(20.0),
                            ROBOT.effort_limit)
    q = np.array([0.1, 0.0, 0.0, 0.1])
    error = np.array([0.4, 0.0, 0.0, 0.0])
    out = law.compute(q, np.zeros(4), q + error, np.zeros(4), np.zeros(4))
    # at rest: tau = M(q) Kp e + g(q), M by Pinocchio's crba. The rail's 0.4 m error asks
    # 400 * 0.4 * M11 = 1680 N (> 200 N) and, through M21 and M31, too much of joints 2, 3
    model = build_pinocchio_model(ROBOT)
    data = model.createData()
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    tau = mass @ (400.0 * error) + pin.computeGeneralizedGravity(model, data, q)
    limit = ROBOT.effort_limit
    np.testing.assert_allclose(out.commanded, np.clip(tau, -limit, limit), atol=1e-9)
    assert out.saturated.tolist() == (np.abs(tau) > limit).tolist()
    assert out.saturated[0] and not out.saturated[3]


def test_safe_effort_is_gravity_or_zero():
    dynamics = make_dynamics(ROBOT)
    law = ComputedTorqueLaw(dynamics, *critically_damped(20.0), ROBOT.effort_limit)
    q = np.array([0.1, 0.4, -0.2, 0.1])
    # only the quill carries gravity: m4 g = 0.5 * 9.80665 N, upwards (negative b4)
    np.testing.assert_allclose(law.safe_effort(q, 'gravity'), [0, 0, 0, -0.5 * 9.80665],
                               atol=1e-12)
    np.testing.assert_array_equal(law.safe_effort(q, 'zero'), np.zeros(4))
    np.testing.assert_array_equal(law.safe_effort(None, 'gravity'), np.zeros(4))
