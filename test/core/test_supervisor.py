"""ControllerSupervisor without ROS: tracking, every safe case, recovery, watchdog,
trajectories and live settings. Efforts are checked against Pinocchio (a second route).
"""
import numpy as np
import pinocchio as pin
import pytest
from conftest import CONFIG
from scara_control.core.control_law import ComputedTorqueLaw
from scara_control.core.supervisor import ControllerSettings, ControllerSupervisor
from scara_control.core.trajectory import TrajectoryError
from scara_description.core.description import load_description
from scara_dynamics.core.backends import make_dynamics
from scara_kinematics.core.pinocchio_model import build_pinocchio_model
from scara_runtime.messages.checks import InputError

ROBOT = load_description(str(CONFIG))
MODEL = build_pinocchio_model(ROBOT)
DATA = MODEL.createData()
MS = 1_000_000  # ns
T0 = 1_700_000_000 * 1_000_000_000  # a wall-clock stamp (ns)
VALUES = {'gains.kp': [400.0] * 4, 'gains.kd': [40.0] * 4, 'watchdog.timeout': 0.1,
          'watchdog.safe_mode': 'gravity'}
ZERO = np.zeros(4)


def make(**changes) -> ControllerSupervisor:
    settings = ControllerSettings.from_values({**VALUES, **changes})
    law = ComputedTorqueLaw(make_dynamics(ROBOT), settings.kp, settings.kd, ROBOT.effort_limit)
    return ControllerSupervisor(law, ROBOT, settings)


def law_by_pinocchio(q, qd, q_ref, qd_ref, qdd_ref, kp=400.0, kd=40.0):
    """rnea(q, qd, a) = M a + C qd + g with a = qdd_d + Kd e' + Kp e: the law in one call."""
    a = qdd_ref + kd * (qd_ref - qd) + kp * (q_ref - q)
    tau = pin.rnea(MODEL, DATA, q, qd, a)
    return np.clip(tau, -ROBOT.effort_limit, ROBOT.effort_limit)


def gravity(q):
    return pin.computeGeneralizedGravity(MODEL, DATA, np.asarray(q, dtype=float))


Q = np.array([0.1, 0.3, -0.2, 0.05])
QD = np.array([0.1, 0.5, -0.3, 0.02])
QDD = np.array([0.2, 1.0, -1.0, 0.1])


def test_a_fresh_setpoint_is_tracked_with_the_law():
    sup = make()
    sup.add_setpoint(T0, Q, QD, QDD)
    q, qd = Q + [0.001, -0.005, 0.01, -0.001], QD * 0.9
    step = sup.on_state(T0, q, qd, now_ns=T0 + MS, monotonic_ns=0)
    assert step.tracking and step.reason == 'waiting for a setpoint'
    assert step.transition == 'tracking'  # the first good pair ends the start-up wait
    np.testing.assert_allclose(step.effort, law_by_pinocchio(q, qd, Q, QD, QDD), atol=1e-9)
    np.testing.assert_allclose(step.output.error, Q - q, atol=0)
    again = sup.on_state(T0, q, qd, now_ns=T0 + MS, monotonic_ns=MS)
    assert again.transition is None and again.reason is None


def test_the_setpoint_is_carried_to_the_states_stamp():
    sup = make()
    sup.add_setpoint(T0, Q, QD, QDD)
    dt = 0.0007
    step = sup.on_state(T0 + int(dt * 1e9), Q, QD, now_ns=T0 + MS, monotonic_ns=0)
    # q + qd dt + qdd dt^2 / 2, and qd + qdd dt
    np.testing.assert_allclose(step.setpoint.position, Q + QD * dt + QDD * dt * dt / 2,
                               atol=1e-15)
    np.testing.assert_allclose(step.setpoint.velocity, QD + QDD * dt, atol=1e-15)


def test_an_old_joint_state_gives_gravity_hold_then_tracking_resumes():
    sup = make()
    sup.add_setpoint(T0, Q, ZERO, ZERO)
    sup.on_state(T0, Q, ZERO, now_ns=T0, monotonic_ns=0)
    q = np.array([0.1, 0.0, 0.0, 0.1])
    old = sup.on_state(T0, q, ZERO, now_ns=T0 + 150 * MS, monotonic_ns=MS)  # 150 ms > 100 ms
    assert not old.tracking and old.transition == 'safe'
    assert old.reason == 'joint state is 150.0 ms old'
    np.testing.assert_allclose(old.effort, gravity(q), atol=1e-12)
    np.testing.assert_allclose(old.setpoint.position, q, atol=0)
    back = sup.on_state(T0, Q, ZERO, now_ns=T0, monotonic_ns=2 * MS)
    assert back.tracking and back.transition == 'tracking'
    assert back.reason == 'joint state is 150.0 ms old'


def test_no_setpoint_and_a_stale_setpoint_are_said_apart():
    sup = make()
    first = sup.on_state(T0, Q, ZERO, now_ns=T0, monotonic_ns=0)
    assert first.reason == 'no setpoint received yet'
    assert first.transition is None  # still waiting, as at start-up
    sup.add_setpoint(T0, Q, ZERO, ZERO)
    stale = sup.on_state(T0 + 120 * MS, Q, ZERO, now_ns=T0 + 120 * MS, monotonic_ns=MS)
    assert stale.reason == 'setpoint is 120.0 ms old' and not stale.tracking


def test_a_state_in_a_gap_of_the_setpoint_stream_is_said_to_be_so():
    # a reference that stalled and skipped ahead (bench and CI logs, 2026-12-18: "fell 333
    # periods behind: skipped ahead"): setpoints at 0 ms and 300 ms, a state at 150 ms is
    # 150 ms from both, beyond the 100 ms timeout; the newest is ahead of it, not old
    sup = make()
    sup.add_setpoint(T0, Q, ZERO, ZERO)
    sup.add_setpoint(T0 + 300 * MS, Q, ZERO, ZERO)
    gap = sup.on_state(T0 + 150 * MS, Q, ZERO, now_ns=T0 + 150 * MS, monotonic_ns=MS)
    assert not gap.tracking
    assert gap.reason == ('no setpoint within 100 ms of the joint state (a gap in the '
                          'setpoint stream)')
    # the states of the later setpoints are tracked again
    assert sup.on_state(T0 + 300 * MS, Q, ZERO, now_ns=T0 + 300 * MS,
                        monotonic_ns=2 * MS).tracking


def test_a_non_finite_state_holds_the_last_good_position():
    sup = make()
    sup.add_setpoint(T0, Q, ZERO, ZERO)
    sup.on_state(T0, Q, ZERO, now_ns=T0, monotonic_ns=0)
    step = sup.on_nonfinite_state(T0 + MS, 'position [nan, 0, 0, 0] is not finite')
    assert step.reason.startswith('non-finite joint state: position')
    np.testing.assert_allclose(step.effort, gravity(Q), atol=1e-12)
    np.testing.assert_allclose(step.setpoint.position, Q, atol=0)


def test_before_any_state_safe_output_holds_the_initial_positions_and_zero_mode_is_zero():
    sup = make(**{'watchdog.safe_mode': 'zero'})
    step = sup.on_nonfinite_state(T0, 'nan')
    np.testing.assert_array_equal(step.effort, ZERO)
    np.testing.assert_array_equal(step.setpoint.position, ROBOT.initial_positions)


def test_the_watchdog_waits_for_a_first_state_then_for_the_timeout():
    sup = make()
    assert sup.watchdog(T0, monotonic_ns=10 ** 12) is None  # nothing to hold yet
    sup.add_setpoint(T0, Q, ZERO, ZERO)
    sup.on_state(T0, Q, ZERO, now_ns=T0, monotonic_ns=0)
    assert sup.watchdog(T0, monotonic_ns=100 * MS) is None  # exactly the timeout: not yet
    step = sup.watchdog(T0 + 130 * MS, monotonic_ns=130 * MS)
    assert step.reason == 'no joint state for 130 ms' and step.transition == 'safe'
    assert step.stamp_ns == T0 + 130 * MS
    np.testing.assert_allclose(step.effort, gravity(Q), atol=1e-12)


def test_a_trajectory_takes_precedence_reaches_its_end_and_cancels_back_to_reference():
    sup = make()
    sup.add_setpoint(T0, Q, ZERO, ZERO)
    goal = np.array([0.2, 0.5, -0.5, 0.1])
    spline = sup.load_trajectory([1.0], [(goal, None, None)], start_ns=0, now_ns=T0)
    assert spline.degree == 1 and spline.duration == 1.0
    # linear from the setpoint in force (Q at T0) to the goal over 1 s: halfway at 0.5 s
    half = sup.setpoint_at(T0 + 500 * MS)
    np.testing.assert_allclose(half.position, (Q + goal) / 2, atol=1e-12)
    np.testing.assert_allclose(sup.setpoint_at(T0 + 2000 * MS).position, goal, atol=0)
    assert sup.cancel_trajectory() and not sup.cancel_trajectory()
    np.testing.assert_allclose(sup.setpoint_at(T0).position, Q, atol=0)


@pytest.mark.parametrize('points, words', [
    ([(np.array([0.6, 0.0, 0.0, 0.1]), None, None)], 'points[0] joint1 = 0.6 outside'),
    ([(Q, ZERO, None), (Q, None, None)], 'velocities given for some points only'),
])
def test_a_bad_trajectory_is_refused_and_the_previous_one_goes_on(points, words):
    sup = make()
    sup.load_trajectory([1.0], [(Q, None, None)], start_ns=T0, now_ns=T0)
    before = sup.trajectory
    with pytest.raises(TrajectoryError) as error:
        sup.load_trajectory([1.0, 2.0][:len(points)], points, start_ns=T0, now_ns=T0)
    assert words in str(error.value)
    assert sup.trajectory is before


def test_settings_are_validated_and_a_refused_value_names_the_parameter():
    for name, value, words in [('gains.kp', [400.0, -1.0, 400.0, 400.0], '>= 0'),
                               ('gains.kd', [1.0, 2.0], 'expected 4 values'),
                               ('gains.kp', 'fast', 'expected an array'),
                               ('watchdog.timeout', 0.0, 'in [0.001, 3600]'),
                               ('watchdog.safe_mode', 'limp', 'expected gravity | zero')]:
        with pytest.raises(InputError, match=name.replace('.', r'\.')) as error:
            ControllerSettings.from_values({**VALUES, name: value})
        assert words in str(error.value)


def test_new_gains_apply_from_the_next_step():
    sup = make()
    sup.add_setpoint(T0, Q, ZERO, ZERO)
    q = Q + 0.01
    sup.on_state(T0, q, ZERO, now_ns=T0, monotonic_ns=0)
    sup.apply(ControllerSettings.from_values({**VALUES, 'gains.kp': [0.0] * 4,
                                              'gains.kd': [0.0] * 4}))
    step = sup.on_state(T0, q, ZERO, now_ns=T0, monotonic_ns=MS)
    np.testing.assert_array_equal(step.output.feedback, ZERO)
    np.testing.assert_allclose(step.effort, law_by_pinocchio(q, ZERO, Q, ZERO, ZERO, 0.0, 0.0),
                               atol=1e-9)


def test_inactive_it_holds_where_the_arm_is_and_activated_until_the_reference_is_near():
    """Lifecycle: inactive, the first position seen is held at rest (the law on a
    one-point setpoint: g(q) at rest there, by Pinocchio) whatever the reference says;
    activated, that position is held until the reference comes within the tolerance of
    it, every joint; then the reference is tracked."""
    sup = make()
    sup.inactive = True  # as the node starts
    far = Q + [0.05, 0.0, 0.0, 0.0]
    sup.add_setpoint(T0, far, ZERO, ZERO)
    step = sup.on_state(T0, Q, ZERO, now_ns=T0, monotonic_ns=0)
    np.testing.assert_array_equal(step.setpoint.position, Q)
    np.testing.assert_allclose(step.effort, gravity(Q), atol=1e-9)
    assert not sup.cancel_trajectory()  # the hold is not a trajectory to cancel
    tolerance = [0.01] * 4
    sup.activate(tolerance, T0)
    for k, offset in enumerate((0.05, 0.02, 0.011)):  # the reference coming closer
        stamp = T0 + (k + 1) * MS
        sup.add_setpoint(stamp, Q + [offset, 0.0, 0.0, 0.0], ZERO, ZERO)
        assert not sup.reference_reached(stamp)
        assert not sup.has_setpoint_for(stamp + MS)  # lockstep waits for it meanwhile
        step = sup.on_state(stamp, Q, ZERO, now_ns=stamp, monotonic_ns=stamp - T0)
        np.testing.assert_array_equal(step.setpoint.position, Q)
    stamp = T0 + 4 * MS
    near = Q + [0.009, -0.009, 0.009, -0.009]
    sup.add_setpoint(stamp, near, ZERO, ZERO)
    assert sup.reference_reached(stamp)
    step = sup.on_state(stamp, Q, ZERO, now_ns=stamp, monotonic_ns=4 * MS)
    np.testing.assert_allclose(step.effort, law_by_pinocchio(Q, ZERO, near, ZERO, ZERO),
                               atol=1e-9)
    # deactivated: the last position held, and a trajectory is the only other release
    sup.deactivate(stamp)
    np.testing.assert_array_equal(sup.setpoint_at(stamp + 100 * MS).position, Q)
    sup.activate(tolerance, stamp)
    sup.load_trajectory([1.0], [(near, None, None)], stamp, stamp)
    assert sup.awaiting is None and sup.has_setpoint_for(stamp + 5 * MS)
