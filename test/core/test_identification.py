"""Identification: the regressor and its Pinocchio twin, the base parameters, the
physically consistent completion, the excitation, and the estimate from a closed
loop run offline with the cores (the same tick order as the nodes; the loop over
DDS is test/nodes/test_identification_loop.py)."""
import math

import numpy as np
import pytest
from conftest import CONFIG
from scara_testing.offline_run import closed_loop
from scara_control.core.excitation import condition_number
from scara_control.core.profiles import ProfileError, checked_profile
from scara_description.core.description import load_description
from scara_dynamics.core.base_parameters import base_parameters
from scara_dynamics.core.closed_form import ClosedFormDynamics
from scara_dynamics.core.identification import IdentificationError, identify, prepare
from scara_dynamics.core.physical_parameters import complete, lowest_eigenvalues
from scara_dynamics.core.regressor import (Regressor, pinocchio_regressor, standard_parameters)

PRIOR = load_description(str(CONFIG))
TRUTH = PRIOR.replace(**{
    'links.mass': [6.0, 3.6, 1.7, 0.6],
    'links.com': [0, 0, 0, -0.17, 0.01, 0, -0.1, -0.005, 0, 0, 0, -0.08],
    'friction.viscous': [2.0, 0.3, 0.2, 1.0], 'friction.coulomb': [1.0, 0.2, 0.1, 0.5]})
RNG = np.random.default_rng(7)


def random_states(n, robot=PRIOR, rng=RNG):
    q = robot.lower + (robot.upper - robot.lower) * rng.random((n, 4))
    qd = robot.velocity_limit * rng.uniform(-1, 1, (n, 4))
    return q, qd, rng.uniform(-5, 5, (n, 4))


@pytest.mark.parametrize('gravity', [PRIOR.gravity.tolist(), [1.5, -9.0, 2.0]])
def test_the_closed_form_regressor_equals_pinocchios_and_gives_the_closed_form_torque(gravity):
    robot = TRUTH.replace(gravity=gravity, **{'dh.theta': [0.0, 0.3, -0.2, 0.0]})
    regressor, dynamics = Regressor(robot), ClosedFormDynamics(robot)
    pi = standard_parameters(robot)
    for q, qd, qdd in zip(*random_states(20, robot)):
        y = regressor(q, qd, qdd)
        np.testing.assert_allclose(y, pinocchio_regressor(robot, q, qd, qdd), atol=1e-12)
        friction = robot.viscous * qd + robot.coulomb * np.sign(qd)
        np.testing.assert_allclose(y @ pi, dynamics.inverse_dynamics(q, qd, qdd) + friction,
                                   atol=1e-11)
    # the batch form is the same as one sample at a time
    q, qd, qdd = random_states(5, robot)
    np.testing.assert_allclose(regressor(q, qd, qdd),
                               [regressor(*row) for row in zip(q, qd, qdd)], atol=1e-15)


def test_sixteen_base_parameters_give_every_torque():
    base = base_parameters(PRIOR)
    # 8 inertial combinations (docstring of core.base_parameters) and 8 friction
    assert base.rank == 16
    assert sum(name.startswith(('fv', 'fc')) for name in base.names) == 8
    assert 'm4' in base.names  # the quill's weight shows it alone
    q, qd, qdd = random_states(200, rng=np.random.default_rng(99))  # not the QR's states
    y = Regressor(PRIOR)(q, qd, qdd)
    for robot in (PRIOR, TRUTH):
        pi = standard_parameters(robot)
        np.testing.assert_allclose(base.regressor(y) @ base.of(pi), y @ pi, atol=1e-11)
    # and no fewer will do: the base regressor has full column rank
    stacked = base.regressor(y).reshape(-1, base.rank)
    assert np.linalg.matrix_rank(stacked) == 16


@pytest.mark.parametrize('masses, coms', [
    ([6.0, 3.6, 1.7, 0.6], [0, 0, 0, -0.17, 0.01, 0, -0.1, -0.005, 0, 0, 0, -0.08]),
    ([5.0, 3.0, 2.0, 2.5], [0, 0, 0, -0.2, 0, 0, -0.125, 0, 0, -0.2, 0, -0.1]),
])
def test_the_completion_is_physical_reproduces_beta_and_is_no_farther_than_the_truth(
        masses, coms):
    truth = PRIOR.replace(**{'links.mass': masses, 'links.com': coms})
    base = base_parameters(PRIOR)
    beta = base.of(standard_parameters(truth))
    done = complete(PRIOR, base, beta)
    np.testing.assert_allclose(base.of(done.standard), beta, rtol=1e-9, atol=1e-12)
    assert (lowest_eigenvalues(done.standard) > 0).all()
    assert (done.description.mass > 0).all()  # and the description validated it
    # the truth is one physical set with this beta, so the nearest to the prior
    # (Frobenius distance of the pseudo-inertias) is at most as far
    from scara_dynamics.core.physical_parameters import pseudo_inertia

    def distance(pi):
        prior = standard_parameters(PRIOR)
        return math.sqrt(sum(np.sum((pseudo_inertia(pi[10 * k:10 * k + 10])
                                     - pseudo_inertia(prior[10 * k:10 * k + 10])) ** 2)
                             for k in range(4)))
    assert distance(done.standard) <= distance(standard_parameters(truth)) + 1e-9


def test_the_excitation_stays_inside_the_limits_rests_at_its_period_ends_and_is_consistent():
    profile = checked_profile('excitation', PRIOR, 1e-3)  # refused if it left a limit
    assert profile.period == pytest.approx(10.0)
    t = profile.approach + np.arange(0, 2 * profile.period + 1e-9, 1e-3)
    q, qd, qdd = (np.array(x) for x in zip(*(profile.sample(s) for s in t)))
    assert (q >= PRIOR.lower).all() and (q <= PRIOR.upper).all()
    assert (np.abs(qd) <= PRIOR.velocity_limit).all()
    assert (np.abs(qdd) <= profile.acceleration_limit).all()
    for n in (0, 1, 2):  # at rest at t = approach + n T, the same point each time
        state = profile.sample(profile.approach + n * profile.period)
        np.testing.assert_allclose(state[1:], 0.0, atol=1e-12)
        np.testing.assert_allclose(state[0], profile.sample(profile.approach)[0], atol=1e-12)
    # velocity and acceleration are the derivatives of the position (central differences)
    np.testing.assert_allclose(np.gradient(q, 1e-3, axis=0)[1:-1], qd[1:-1], atol=1e-4)
    np.testing.assert_allclose(np.gradient(qd, 1e-3, axis=0)[1:-1], qdd[1:-1], atol=1e-3)
    # the approach joins the series at rest from the start positions
    np.testing.assert_allclose(profile.sample(0.0)[0], PRIOR.initial_positions, atol=1e-12)
    # well conditioned for identification (the design reached 3.3)
    assert condition_number(base_parameters(PRIOR), Regressor(PRIOR), q, qd, qdd) < 5.0


def test_an_excitation_that_would_leave_a_limit_is_refused():
    with pytest.raises(ProfileError, match='leaves the limits of joint1'):
        checked_profile('excitation', PRIOR.replace(**{'limits.upper': [0.5, 2.9, 2.9, 0.2]}),
                        1e-3, q0=[0.6, 0.0, 0.0, 0.0])
    with pytest.raises(ProfileError, match='excitation.harmonics = 9'):
        checked_profile('excitation', PRIOR, 1e-3, harmonics=9)


def record(seconds, noise=(None, None, None), base_frequency=0.2):
    profile = checked_profile('excitation', PRIOR, 1e-3, base_frequency=base_frequency)
    return closed_loop(TRUTH, PRIOR, profile, seconds, noise=noise, seed=3)


def held_out_error(result):
    """max over joints of RMS(tau_identified - tau_true) / RMS(tau_true), random states."""
    q, qd, qdd = random_states(5000, rng=np.random.default_rng(11))
    regressor = Regressor(PRIOR)
    truth = regressor(q, qd, qdd) @ standard_parameters(TRUTH)
    error = result.predict(regressor, q, qd, qdd) - truth
    return float(np.max(np.sqrt((error ** 2).mean(0)) / np.sqrt((truth ** 2).mean(0))))


def test_noise_free_identification_predicts_held_out_torques_within_1e_4():
    samples = prepare(*record(16.0), PRIOR)
    result = identify(PRIOR, samples)
    assert held_out_error(result) < 1e-4
    np.testing.assert_allclose(result.beta, result.base.of(standard_parameters(TRUTH)),
                               rtol=5e-3, atol=1e-4)


def test_with_noise_every_base_parameter_is_within_4_sigma_and_torques_within_2_percent():
    noise = (np.array([1e-5, 1e-4, 1e-4, 1e-5]), np.array([1e-4, 1e-3, 1e-3, 1e-4]),
             0.01 * PRIOR.effort_limit)
    samples = prepare(*record(31.0, noise), PRIOR)
    result = identify(PRIOR, samples)
    z = (result.beta - result.base.of(standard_parameters(TRUTH))) / result.std
    assert np.abs(z).max() < 4.0, dict(zip(result.base.names, np.round(z, 2)))
    assert held_out_error(result) < 0.02


def test_a_motion_that_cannot_show_the_parameters_is_refused_naming_them():
    hold = checked_profile('hold', PRIOR, 1e-3)
    stamps, q, qd, effort = closed_loop(TRUTH, PRIOR, hold, 3.0)
    with pytest.raises(IdentificationError, match='barely moves'):
        prepare(stamps, q, qd, effort, PRIOR)
    # a sine that leaves the quill still cannot show the quill's friction
    sine = checked_profile('sine', PRIOR, 1e-3, amplitude=[0.05, 0.5, 0.5, 0.0])
    stamps, q, qd, effort = closed_loop(PRIOR, PRIOR, sine, 6.0)  # the quill stays put
    with pytest.raises(IdentificationError, match=r'\(joint 4 barely moves\)'):
        prepare(stamps, q, qd, effort, PRIOR)
    # without the speed floor the quill's friction columns are zero: named as such
    qd[:, 3] = 0.0
    with pytest.raises(IdentificationError, match='does not excite fv4, fc4'):
        identify(PRIOR, prepare(stamps, q, qd, effort))


def test_gaps_in_the_record_cut_it_and_too_short_a_record_is_named():
    stamps, q, qd, effort = record(6.0)
    keep = np.ones(len(stamps), dtype=bool)
    keep[3000:3010] = False  # ten states lost
    whole = prepare(stamps, q, qd, effort)
    cut = prepare(stamps[keep], q[keep], qd[keep], effort[keep])
    assert len(cut) < len(whole)  # the filter's edges around the gap are dropped
    with pytest.raises(IdentificationError, match='too short a record'):
        prepare(stamps[:40], q[:40], qd[:40], effort[:40])
    with pytest.raises(IdentificationError, match='too short a record'):
        identify(PRIOR, prepare(stamps[:300], q[:300], qd[:300], effort[:300]))


def test_on_the_cobra_600_a_hidden_inertial_set_is_recovered():
    """Identification on an arm that is not the seed (the RRPR Cobra 600 preset): its
    regressor (Pinocchio's moved to the DH frames) gives the generated model's torques,
    and a noise-free excitation run of a hidden inertial set, closed in the loop offline,
    gives back its base parameters and its torques on held-out states."""
    from scara_description.arms import arm_file
    from scara_dynamics.core.backends import make_dynamics
    from scara_dynamics.core.regressor import make_regressor

    prior = load_description(str(CONFIG), arm_file('cobra600', CONFIG.parent / 'arms'))
    truth = prior.replace(**{
        'links.mass': [9.0, 4.2, 1.9, 0.7],
        'links.com': [-0.15, 0.01, 0.0, -0.12, -0.01, 0.02, 0.0, 0.0, -0.08, 0.0, 0.005, 0.01],
        'friction.viscous': [1.0, 0.5, 4.0, 0.05], 'friction.coulomb': [0.5, 0.3, 2.0, 0.02]})
    regressor, dynamics = make_regressor(truth), make_dynamics(truth)
    pi = standard_parameters(truth)
    rng = np.random.default_rng(35)
    for q, qd, qdd in zip(*random_states(20, truth, rng)):
        friction = truth.viscous * qd + truth.coulomb * np.sign(qd)
        np.testing.assert_allclose(regressor(q, qd, qdd) @ pi,
                                   dynamics.inverse_dynamics(q, qd, qdd) + friction,
                                   atol=1e-9)
    # three harmonics: the four joints reverse less often than with five (a reversal's
    # window is dropped), so 16 s keep some 400 samples for the 16 base parameters
    profile = checked_profile('excitation', prior, 1e-3, base_frequency=0.2, harmonics=3,
                              acceleration=[8.0, 10.0, 1.5, 10.0])
    samples = prepare(*closed_loop(truth, prior, profile, 16.0, seed=4), prior)
    result = identify(prior, samples)
    np.testing.assert_allclose(result.beta, result.base.of(pi), rtol=5e-3, atol=1e-4)
    q, qd, qdd = random_states(2000, truth, np.random.default_rng(12))
    expected = make_regressor(prior)(q, qd, qdd) @ pi
    error = result.predict(make_regressor(prior), q, qd, qdd) - expected
    assert np.max(np.sqrt((error ** 2).mean(0)) / np.sqrt((expected ** 2).mean(0))) < 1e-4
