"""The simulator core: energy, free fall, hard stops, friction, clamping, no NaN ever."""
import math

import numpy as np
import pytest
from conftest import CONFIG
from scara_description.core.description import load_description
from scara_dynamics.core.closed_form import ClosedFormDynamics
from scara_dynamics.core.simulator import JointSimulator, SimulatorSettings

ROBOT = load_description(str(CONFIG))
G = 9.80665
# gravity off and limits far away: nothing but the arm's own motion
FREE = ROBOT.replace(gravity=[0.0, 0.0, 0.0],
                     **{'limits.lower': [-50.0, -1e3, -1e3, -50.0],
                        'limits.upper': [50.0, 1e3, 1e3, 50.0]})


def energy(robot, q, qd):
    """Kinetic + potential energy by the closed form (the simulator uses Pinocchio)."""
    model = ClosedFormDynamics(robot)
    return model.kinetic_energy(q, qd) + model.potential_energy(q)


def test_rk4_conserves_energy_over_10_s_at_1_khz():
    sim = JointSimulator(FREE)
    sim.reset([0.1, 0.3, -0.4, 0.05], [0.2, 1.5, -2.0, 0.1])
    start = energy(FREE, sim.q, sim.qd)
    worst = 0.0
    for _ in range(10_000):
        assert sim.step(1e-3)
        worst = max(worst, abs(energy(FREE, sim.q, sim.qd) - start) / start)
    assert worst <= 1e-6, f'relative energy drift {worst:.3g}'
    assert abs(sim.q[1]) > 1.0  # it did move: theta2 went well past its start


def test_semi_implicit_energy_stays_bounded():
    sim = JointSimulator(FREE, SimulatorSettings(integrator='semi_implicit'))
    sim.reset([0.1, 0.3, -0.4, 0.05], [0.2, 1.5, -2.0, 0.1])
    start = energy(FREE, sim.q, sim.qd)
    drift = 0.0
    for _ in range(10_000):
        sim.step(1e-3)
        drift = max(drift, abs(energy(FREE, sim.q, sim.qd) - start) / start)
    # first order: far looser than RK4, yet no blow-up over 10 s
    assert 1e-6 < drift <= 1e-2


@pytest.mark.parametrize('substeps', [1, 4])
def test_quill_free_fall_matches_the_closed_form(substeps):
    # gravity -9.80665 along y0 and the quill moves along -y0: b4'' = +g, b4(t) = g t^2 / 2
    # (M44 = m4 and the quill is uncoupled). RK4 is exact on a quadratic.
    sim = JointSimulator(ROBOT, SimulatorSettings(substeps=substeps))
    sim.reset([0.2, 0.3, 0.2, 0.0])
    for k in range(1, 151):
        sim.step(1e-3)
        t = k * 1e-3
        assert sim.q[3] == pytest.approx(0.5 * G * t * t, abs=1e-12)
        assert sim.qd[3] == pytest.approx(G * t, abs=1e-12)
    np.testing.assert_allclose(sim.q[:3], [0.2, 0.3, 0.2], atol=1e-12)


def test_hard_stops_hold_with_zero_velocity():
    sim = JointSimulator(ROBOT)
    sim.reset([0.1, 2.8, 0.0, 0.0])
    # quill falls to its upper stop (0.2 m reached after sqrt(0.4 / g) = 0.2 s);
    # the rail is pushed down into 0 and theta2 up into 2.9 at full effort
    sim.set_effort([-200.0, 50.0, 0.0, 0.0])
    for _ in range(1000):
        sim.step(1e-3)
        assert np.all(sim.q >= ROBOT.lower) and np.all(sim.q <= ROBOT.upper)  # exactly
        assert np.isfinite(sim.x).all()
    np.testing.assert_array_equal(sim.q[[0, 1, 3]], [0.0, 2.9, 0.2])
    np.testing.assert_array_equal(sim.qd[[0, 1, 3]], [0.0, 0.0, 0.0])


def test_effort_is_clamped_to_the_limits():
    sim = JointSimulator(ROBOT)
    applied = sim.set_effort([1e6, -1e6, 10.0, -1e3])
    np.testing.assert_array_equal(applied, [200.0, -50.0, 10.0, -100.0])


def test_a_step_that_goes_non_finite_keeps_the_state():
    sim = JointSimulator(ROBOT)
    before = sim.x.copy()
    sim.set_effort([0.0, math.inf, 0.0, 0.0])  # clamped to the limit, still finite
    assert sim.step(1e-3)
    sim.reset(before[:4])
    sim.effort = np.array([0.0, math.nan, 0.0, 0.0])  # bypassing set_effort on purpose
    assert not sim.step(1e-3)
    np.testing.assert_array_equal(sim.x, np.concatenate([before[:4], np.zeros(4)]))


def test_viscous_friction_decays_the_quill_exponentially():
    # gravity off, quill only: m4 v' = -c v, v(t) = v0 exp(-c t / m4)
    c, v0, m4 = 0.25, 0.3, float(FREE.mass[3])
    sim = JointSimulator(FREE, SimulatorSettings(viscous=(0.0, 0.0, 0.0, c)))
    sim.reset([0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, v0])
    for _ in range(1000):
        sim.step(1e-3)
    assert sim.qd[3] == pytest.approx(v0 * math.exp(-c / m4), rel=1e-9)
    assert sim.q[3] == pytest.approx(v0 * m4 / c * (1 - math.exp(-c / m4)), rel=1e-9)


def test_coulomb_friction_opposes_the_motion():
    # quill sliding at v0 against Coulomb friction F, gravity off: v = v0 - F t / m4
    F, v0, m4 = 0.1, 0.5, float(FREE.mass[3])
    sim = JointSimulator(FREE, SimulatorSettings(coulomb=(0.0, 0.0, 0.0, F)))
    sim.reset([0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, v0])
    for _ in range(500):
        sim.step(1e-3)
    assert sim.qd[3] == pytest.approx(v0 - F * 0.5 / m4, rel=1e-9)


def test_required_effort_is_the_inverse_dynamics_plus_friction():
    settings = SimulatorSettings(viscous=(1.0, 0.5, 0.2, 2.0), coulomb=(3.0, 0.1, 0.0, 1.0))
    sim = JointSimulator(ROBOT, settings)
    model = ClosedFormDynamics(ROBOT)
    q, qd, qdd = [0.08, 0.3, 0.2, 0.05], [0.1, 0.5, -0.3, 0.05], [0.2, 1.0, -1.0, 0.1]
    friction = np.array(settings.viscous) * qd + np.array(settings.coulomb) * np.sign(qd)
    np.testing.assert_allclose(sim.required_effort(q, qd, qdd),
                               model.inverse_dynamics(q, qd, qdd) + friction, atol=1e-12)
    # and the DESIGN figure without friction
    np.testing.assert_allclose(JointSimulator(ROBOT).required_effort(q, qd, qdd),
                               [3.503139, 1.085694, 0.220279, -4.853325], atol=1e-6)


@pytest.mark.parametrize('bad', [dict(integrator='euler'), dict(substeps=0),
                                 dict(viscous=(1.0, -1.0, 0.0, 0.0)),
                                 dict(coulomb=(0.0, 0.0, math.nan, 0.0))])
def test_bad_settings_are_refused(bad):
    with pytest.raises(ValueError):
        SimulatorSettings(**bad)


def test_starts_at_the_initial_positions_at_rest():
    sim = JointSimulator(ROBOT)
    np.testing.assert_array_equal(sim.q, ROBOT.initial_positions)
    np.testing.assert_array_equal(sim.qd, np.zeros(4))
