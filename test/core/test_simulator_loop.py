"""SimulatorLoop without ROS: which effort a tick applies, how many periods it integrates
(also after a stall), and the kinematic mode's setpoint-or-rest. A second simulator,
stepped by hand, or Pinocchio gives each expected value."""
import re

import numpy as np
import pinocchio as pin
import pytest
from conftest import CONFIG
from scara_control.core.profiles import make_profile
from scara_description.core.description import load_description
from scara_dynamics.core.simulator import JointSimulator
from scara_dynamics.core.simulator_loop import CATCH_UP_LIMIT, SimulatorLoop
from scara_kinematics.core.pinocchio_model import build_pinocchio_model
from scara_runtime.messages.checks import InputError

ROBOT = load_description(str(CONFIG))
MS = 1_000_000
TIMEOUT = 100 * MS
EFFORT = np.array([5.0, 1.0, -0.5, 2.0])


def loop(mode='dynamic', action='hold') -> SimulatorLoop:
    return SimulatorLoop(JointSimulator(ROBOT), mode, MS, TIMEOUT, action)


def stepped(effort, steps: int) -> JointSimulator:
    """The reference: a fresh simulator under ``effort`` for ``steps`` periods of 1 ms."""
    sim = JointSimulator(ROBOT)
    sim.set_effort(effort)
    for _ in range(steps):
        sim.step(1e-3)
    return sim


def test_a_fresh_command_is_applied_for_one_period_per_tick():
    sim = loop()
    sim.on_command(EFFORT.tolist(), monotonic_ns=0)
    tick = sim.tick(1, stamp_ns=MS, monotonic_ns=MS)
    np.testing.assert_array_equal(tick.effort, EFFORT)
    expected = stepped(EFFORT, 1)
    np.testing.assert_array_equal(tick.q, expected.q)
    np.testing.assert_array_equal(tick.qd, expected.qd)


def test_with_zero_a_command_older_than_the_timeout_counts_as_zero():
    sim = loop(action='zero')
    sim.on_command(EFFORT.tolist(), monotonic_ns=0)
    tick = sim.tick(1, stamp_ns=MS, monotonic_ns=TIMEOUT + 1)
    assert tick.stream == 'lost'
    np.testing.assert_array_equal(tick.effort, np.zeros(4))
    np.testing.assert_array_equal(tick.q, stepped(np.zeros(4), 1).q)


def test_before_the_first_command_the_effort_is_zero_even_with_hold():
    tick = loop().tick(1, stamp_ns=MS, monotonic_ns=TIMEOUT + 1)
    assert tick.stream == ''
    np.testing.assert_array_equal(tick.effort, np.zeros(4))


def moving(action: str):
    """A loop whose arm followed the suite's default sine for 0.4 s (computed torque on
    Pinocchio's model: at speed then, qd is read off it), then lost its command stream."""
    sim = loop(action=action)
    model = build_pinocchio_model(ROBOT)
    data = model.createData()
    profile = make_profile('sine', ROBOT)
    for k in range(1, 401):
        q, qd = sim.simulator.q, sim.simulator.qd
        q_ref, qd_ref, qdd_ref = profile.sample(k * 1e-3)
        qdd = qdd_ref + 400.0 * (q_ref - q) + 40.0 * (qd_ref - qd)
        sim.on_command(pin.rnea(model, data, q, qd, qdd).tolist(), monotonic_ns=(k - 1) * MS)
        sim.tick(k, stamp_ns=k * MS, monotonic_ns=k * MS)
    return sim


def test_hold_brakes_the_arm_where_the_stream_was_lost_and_lets_go_when_it_is_back():
    sim = moving('hold')
    lost_at, speed = sim.simulator.q.copy(), sim.simulator.qd.copy()
    assert np.abs(speed).max() > 0.3  # it was moving
    ticks = [sim.tick(k, stamp_ns=k * MS, monotonic_ns=k * MS + TIMEOUT + 1)
             for k in range(401, 3401)]  # 3 s without a command
    assert [t.stream for t in ticks[:2]] == ['lost', '']
    assert np.all(np.abs([t.effort for t in ticks]) <= ROBOT.effort_limit)
    # it stops as fast as the effort limits let it: joint 2 (inertia M22 about its axis,
    # Pinocchio's, at the cut) decelerates at most (limit / M22) from v, which takes
    # v^2 / (2 a) of travel; the others, scaled alike, stop on the same path
    model = build_pinocchio_model(ROBOT)
    m22 = pin.crba(model, model.createData(), lost_at)[1, 1]
    travel = speed[1] ** 2 / (2.0 * ROBOT.effort_limit[1] / m22)
    excursion = np.abs(np.array([t.q for t in ticks]) - lost_at).max(axis=0)
    assert excursion[1] <= 1.5 * travel, (excursion, travel)
    assert np.all(excursion <= 0.05), excursion  # zero effort swings it by ~1 (below)
    # then it holds: after 0.5 s within 5e-3 of where the stream was lost, and back on it
    after = np.abs(np.array([t.q for t in ticks[500:]]) - lost_at).max()
    assert after <= 5e-3
    np.testing.assert_allclose(ticks[-1].q, lost_at, atol=1e-6)  # settled back on it
    np.testing.assert_allclose(ticks[-1].qd, 0.0, atol=1e-6)
    # at rest the brake's effort is the arm's gravity there (Pinocchio's)
    np.testing.assert_allclose(ticks[-1].effort, pin.computeGeneralizedGravity(
        model, model.createData(), ticks[-1].q), atol=1e-3)
    sim.on_command(EFFORT.tolist(), monotonic_ns=3401 * MS)
    back = sim.tick(3401, stamp_ns=3401 * MS, monotonic_ns=3401 * MS)
    assert back.stream == 'back'
    np.testing.assert_array_equal(back.effort, EFFORT)


def test_zero_lets_the_quill_drop_onto_its_stop():
    sim = moving('zero')
    ticks = [sim.tick(k, stamp_ns=k * MS, monotonic_ns=k * MS + TIMEOUT + 1)
             for k in range(401, 1401)]
    assert ticks[-1].q[3] == pytest.approx(ROBOT.upper[3])  # d4 grows downwards: its stop
    assert np.abs(ticks[-1].q[1:3] - ticks[0].q[1:3]).max() > 0.3  # the arm coasts on


def test_an_unknown_timeout_action_is_refused():
    with pytest.raises(ValueError, match=re.escape("'coast': expected hold | zero")):
        loop(action='coast')


def test_a_stall_is_integrated_period_by_period():
    sim = loop()
    sim.on_command(EFFORT.tolist(), monotonic_ns=0)
    sim.tick(1, MS, 0)
    tick = sim.tick(51, 51 * MS, 0)  # the schedule skipped 49 ticks
    assert tick.skipped == 0
    np.testing.assert_allclose(tick.q, stepped(EFFORT, 51).q, rtol=0, atol=1e-15)


def test_a_stall_with_the_brake_on_is_braked_period_by_period():
    """The schedule skipped 149 ticks of a moving arm whose stream was lost: the one tick
    that catches up must brake at each of the 150 periods, as 150 ticks one by one do
    (the second route). One brake effort held for all of them ended 0.2 rad away."""
    caught_up, one_by_one = moving('hold'), moving('hold')
    late = TIMEOUT + 1  # every command is that old: the stream is lost at tick 401
    jump = caught_up.tick(550, stamp_ns=550 * MS, monotonic_ns=550 * MS + late)
    ticks = [one_by_one.tick(k, stamp_ns=k * MS, monotonic_ns=k * MS + late)
             for k in range(401, 551)]
    assert jump.stream == ticks[0].stream == 'lost'
    np.testing.assert_array_equal(jump.effort, ticks[0].effort)  # applied first
    np.testing.assert_allclose(jump.q, ticks[-1].q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(jump.qd, ticks[-1].qd, rtol=0, atol=1e-12)


def test_a_stall_beyond_the_limit_says_how_much_was_not_simulated():
    sim = loop()
    tick = sim.tick(CATCH_UP_LIMIT + 7, 0, 0)
    assert tick.skipped == 7
    np.testing.assert_allclose(tick.q, stepped(np.zeros(4), CATCH_UP_LIMIT).q, atol=1e-15)


@pytest.mark.parametrize('data, words', [([1.0, 2.0], '2 values, expected 4'),
                                         ([1.0, float('nan'), 0.0, 0.0], 'not finite')])
def test_a_bad_command_is_refused_and_the_last_good_one_stays(data, words):
    sim = loop()
    sim.on_command(EFFORT.tolist(), monotonic_ns=0)
    with pytest.raises(InputError, match=words):
        sim.on_command(data, monotonic_ns=1)
    np.testing.assert_array_equal(sim.tick(1, MS, MS).effort, EFFORT)


def test_kinematic_mode_follows_the_setpoint_and_reports_the_effort_it_needs():
    sim = loop('kinematic')
    q, qd, qdd = np.array([0.1, 0.3, -0.2, 0.05]), np.array([0.1, 0.5, -0.3, 0.02]), \
        np.array([0.2, 1.0, -1.0, 0.1])
    sim.add_setpoint(10 * MS, q, qd, qdd)
    tick = sim.tick(10, 10 * MS + MS // 2, 0)  # half a period after the setpoint's stamp
    dt = 0.0005
    carried = q + qd * dt + qdd * dt * dt / 2
    np.testing.assert_allclose(tick.q, carried, atol=1e-15)
    model = build_pinocchio_model(ROBOT)
    required = pin.rnea(model, model.createData(), carried, qd + qdd * dt, qdd)
    np.testing.assert_allclose(tick.effort, required, atol=1e-9)


def test_kinematic_mode_rests_where_it_is_without_a_recent_setpoint():
    sim = loop('kinematic')
    q = np.array([0.2, 0.1, 0.0, 0.1])
    sim.add_setpoint(0, q, np.zeros(4), np.zeros(4))
    sim.tick(0, 0, 0)
    tick = sim.tick(200, 200 * MS, 0)  # the setpoint is 200 ms old: rest at q
    np.testing.assert_array_equal(tick.q, q)
    np.testing.assert_array_equal(tick.qd, np.zeros(4))
    model = build_pinocchio_model(ROBOT)
    np.testing.assert_allclose(tick.effort, pin.computeGeneralizedGravity(
        model, model.createData(), q), atol=1e-12)


def test_an_unknown_mode_is_refused():
    with pytest.raises(ValueError, match=re.escape('expected dynamic | kinematic')):
        loop('teleport')


def test_held_still_no_time_passes_for_the_arm():
    """An inactive simulator's ticks (hold_still) integrate nothing: the tick after them
    integrates one period, as if the pause had not been."""
    sim = loop()
    sim.on_command(EFFORT.tolist(), monotonic_ns=0)
    sim.tick(1, stamp_ns=MS, monotonic_ns=MS)
    sim.hold_still(500)
    sim.on_command(EFFORT.tolist(), monotonic_ns=501 * MS)
    tick = sim.tick(501, stamp_ns=501 * MS, monotonic_ns=501 * MS)
    expected = stepped(EFFORT, 2)
    np.testing.assert_array_equal(tick.q, expected.q)
    np.testing.assert_array_equal(tick.qd, expected.qd)
