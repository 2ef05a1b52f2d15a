"""computed_torque_controller alone, fed by the test over DDS: the law, the stamp
alignment, the name mapping, the trajectory input and every watchdog case.

On simulated time, with the test as the ROS clock (DrivenClock): the controller judges
ages, timeouts and its watchdog's silence on that clock, which moves only when a test
moves it, so a loaded machine cannot make a fresh state old or a silence long."""
import math
import signal
import time

import numpy as np
import pinocchio as pin
import pytest
from builtin_interfaces.msg import Duration
from conftest import CONFIG
from scara_testing.ros import DrivenClock, set_parameters, stamp_of
from scara_description.core.description import load_description
from scara_interfaces.msg import ControllerState, JointSetpoint
from scara_kinematics.core.pinocchio_model import build_pinocchio_model
from scara_runtime.messages.stamps import set_stamp
from scara_runtime.qos import STREAM_QOS
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))
NAMES = list(ROBOT.joint_names)
KP, KD = 400.0, 40.0
TIMEOUT = 0.1  # watchdog.timeout default
MS = 1_000_000
CONTROLLER = '/scara/computed_torque_controller'
MODEL = build_pinocchio_model(ROBOT)
DATA = MODEL.createData()


def expected_effort(q, qd, q_ref, qd_ref, qdd_ref, kp=KP, kd=KD):
    """tau = M (qdd_d + Kd e' + Kp e) + C qd + g by Pinocchio (crba, rnea), clipped."""
    mass = pin.crba(MODEL, DATA, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    bias = pin.rnea(MODEL, DATA, q, qd, np.zeros(4))
    tau = mass @ (qdd_ref + kd * (qd_ref - qd) + kp * (q_ref - q)) + bias
    return np.clip(tau, -ROBOT.effort_limit, ROBOT.effort_limit)


def gravity(q):
    return pin.computeGeneralizedGravity(MODEL, DATA, np.asarray(q, dtype=float))


class Link:
    def __init__(self, ros_client, capture):
        self.node, self.executor = ros_client
        # simulated time from 10 s: a state "a second ago" has a stamp >= 0
        self.clock = DrivenClock(ros_client, start_ns=10_000_000_000)
        self.states = self.node.create_publisher(JointState, '/scara/joint_states', STREAM_QOS)
        self.setpoints = self.node.create_publisher(JointSetpoint, '/scara/reference',
                                                    STREAM_QOS)
        self.trajectories = self.node.create_publisher(JointTrajectory, '/scara/trajectory',
                                                       STREAM_QOS)
        self.out = capture({'/scara/effort_command': Float64MultiArray,
                            '/scara/controller_state': ControllerState})
        self.out.wait_for_publishers()
        self.clock.wait_for_subscribers(CONTROLLER)
        deadline = time.monotonic() + 20.0
        while min(p.get_subscription_count() for p in
                  (self.states, self.setpoints, self.trajectories)) == 0:
            assert time.monotonic() < deadline, 'controller subscriptions not discovered'
            time.sleep(0.05)
        # discovery completes on each side in its own time: repeat until answered in full
        while True:
            assert time.monotonic() < deadline, 'controller never tracked a test setpoint'
            now = self.advance()
            self.setpoint(now, ROBOT.initial_positions)
            self.state(now, ROBOT.initial_positions, wait=False)
            time.sleep(0.05)
            states = self.out.messages('/scara/controller_state')
            if states and states[-1][1].mode == ControllerState.MODE_TRACKING:
                break

    def advance(self, ns: int = MS) -> int:
        """Move the clock on by ``ns``; the new time. The controller takes it from /clock
        (best effort) in its own time: a state it judges before that is younger, never
        older, than the test says, and the tests that age a state move the clock by far
        more than a step."""
        self.clock.publish(self.clock.now_ns + ns)
        return self.clock.now_ns

    def setpoint(self, stamp, q, qd=(0.0,) * 4, qdd=(0.0,) * 4, names=NAMES):
        msg = JointSetpoint(name=list(names), position=list(map(float, q)),
                            velocity=list(map(float, qd)), acceleration=list(map(float, qdd)))
        set_stamp(msg.header.stamp, stamp)
        self.setpoints.publish(msg)
        time.sleep(0.02)  # delivered before the state that follows (other topic, no order)

    def state(self, stamp, q, qd=(0.0,) * 4, names=NAMES, wait=True):
        """Publish a joint state; return the (ControllerState, effort) that answers it."""
        before = self.out.count('/scara/controller_state')
        msg = JointState(name=list(names), position=list(map(float, q)),
                         velocity=list(map(float, qd)))
        set_stamp(msg.header.stamp, stamp)
        self.states.publish(msg)
        if not wait:
            return None
        # the answer on this stamp (an answer to an earlier state may still be on its way);
        # effort_command and controller_state go out in pairs, so the effort of the k-th
        # state is the k-th effort
        deadline = time.monotonic() + 5.0
        while True:
            found = [k for k, (_, m) in enumerate(self.out.messages('/scara/controller_state'))
                     if k >= before and stamp_of(m) == stamp]
            if found:
                break
            assert time.monotonic() < deadline, f'no answer on the stamp {stamp}'
            time.sleep(0.005)
        k = found[-1]
        self.out.wait_for('/scara/effort_command', k + 1, timeout=5.0)
        state = self.out.messages('/scara/controller_state', k)[0][1]
        effort = self.out.messages('/scara/effort_command', k)[0][1]
        return state, np.array(effort.data)


@pytest.fixture(scope='module')
def link(ros_client, start_node, capture):
    controller = start_node('scara_control', 'computed_torque_controller',
                            '-p', 'use_sim_time:=true')
    link = Link(ros_client, capture)
    link.controller = controller
    return link


def test_effort_is_the_computed_torque_law(link):
    now = link.advance()
    q_ref, qd_ref, qdd_ref = [0.1, 0.3, -0.2, 0.05], [0.1, 0.5, -0.3, 0.02], [0.2, 1.0, -1., 0.1]
    q, qd = [0.099, 0.305, -0.21, 0.051], [0.12, 0.45, -0.25, 0.0]
    link.setpoint(now, q_ref, qd_ref, qdd_ref)
    state, effort = link.state(now, q, qd)
    expected = expected_effort(*map(np.array, (q, qd, q_ref, qd_ref, qdd_ref)))
    np.testing.assert_allclose(effort, expected, rtol=1e-9, atol=1e-9)
    assert state.mode == ControllerState.MODE_TRACKING
    assert stamp_of(state) == now
    np.testing.assert_allclose(state.error, np.subtract(q_ref, q), atol=1e-15)
    np.testing.assert_allclose(state.commanded_effort, effort, atol=0)
    np.testing.assert_allclose(np.add(state.feedforward_effort, state.feedback_effort), effort,
                               atol=1e-9)
    assert state.joint_names == NAMES and state.saturated == [False] * 4


def test_the_setpoint_is_taken_at_the_joint_states_stamp(link):
    now = link.advance()
    p, v, a = np.array([0.2, 0.1, 0.0, 0.1]), np.array([0.1, 1.0, -2.0, 0.05]), \
        np.array([1.0, -3.0, 2.0, 0.5])
    link.setpoint(now, p, v, a)
    link.setpoint(now + 10_000_000, p + 1.0, v, a)  # a later one must not be used
    dt = 0.0007
    state, _ = link.state(now + int(dt * 1e9), p)
    # carried 0.7 ms by its own derivatives: p + v dt + a dt^2 / 2
    np.testing.assert_allclose(state.reference, p + v * dt + 0.5 * a * dt * dt, atol=1e-12)
    np.testing.assert_allclose(state.reference_velocity, v + a * dt, atol=1e-12)


def test_joints_are_mapped_by_name(link):
    now = link.advance()
    q_ref, q = np.array([0.1, 0.2, 0.3, 0.04]), np.array([0.11, 0.19, 0.32, 0.05])
    order = [3, 1, 0, 2]
    link.setpoint(now, q_ref[order], names=[NAMES[k] for k in order])
    state, effort = link.state(now, q[[2, 0, 3, 1]], names=[NAMES[k] for k in (2, 0, 3, 1)])
    np.testing.assert_allclose(effort, expected_effort(q, np.zeros(4), q_ref, np.zeros(4),
                                                       np.zeros(4)), rtol=1e-9, atol=1e-9)


def test_malformed_joint_states_are_dropped_and_the_node_lives(link):
    now = link.advance()
    link.setpoint(now, [0.1, 0.0, 0.0, 0.0])
    before = link.out.count('/scara/controller_state')
    link.state(now, [0.1, 0.0, 0.0], names=NAMES[:3], wait=False)  # a joint missing
    link.state(now, [0.1, 0.0, 0.0, 0.0], names=NAMES[:3] + ['elbow'], wait=False)
    link.state(now, [0.1, 0.0, 0.0, 0.0], qd=(), wait=False)  # no velocity
    time.sleep(0.2)
    answered = [m for _, m in link.out.messages('/scara/controller_state', before)
                if stamp_of(m) == now]  # (the watchdog's own outputs carry other stamps)
    assert answered == []
    now = link.advance()
    link.setpoint(now, [0.1, 0.0, 0.0, 0.0])
    state, _ = link.state(now, [0.1, 0.0, 0.0, 0.0])  # and it still works
    assert state.mode == ControllerState.MODE_TRACKING


def test_non_finite_joint_state_gives_gravity_hold(link):
    now = link.advance()
    q = [0.1, 0.2, 0.1, 0.07]
    link.setpoint(now, q)
    link.state(now, q)  # the last good q
    state, effort = link.state(link.advance(), [0.1, math.nan, 0.1, 0.07])
    assert state.mode == ControllerState.MODE_SAFE
    np.testing.assert_allclose(effort, gravity(q), atol=1e-12)


def test_stale_setpoint_gives_gravity_hold_and_recovery(link):
    old = link.advance()
    q = np.array([0.1, 0.2, 0.1, 0.15])
    link.setpoint(old, q)
    state, effort = link.state(link.advance(2 * 100 * MS), q)  # its setpoint is 0.2 s older
    assert state.mode == ControllerState.MODE_SAFE
    np.testing.assert_allclose(effort, gravity(q), atol=1e-12)
    now = link.advance()
    link.setpoint(now, q)
    state, _ = link.state(now, q)
    assert state.mode == ControllerState.MODE_TRACKING


def test_old_joint_state_gives_gravity_hold(link):
    now = link.advance()
    q = [0.1, 0.0, 0.0, 0.1]
    link.setpoint(now - 1_000_000_000, q)
    state, effort = link.state(now - 1_000_000_000, q)  # stamped a second ago
    assert state.mode == ControllerState.MODE_SAFE
    np.testing.assert_allclose(effort, gravity(q), atol=1e-12)


@pytest.mark.wall_clock  # a SIGSTOP's backlog, taken in parts as the machine lets it
def test_after_a_stall_the_newest_joint_states_are_answered_and_the_stale_ones_skipped(link):
    """The controller stopped (SIGSTOP) while 50 joint states (50 ms at 1 kHz) arrive, as
    a busy machine may stall it: once it runs again it does not work through the
    backlog. It answers those within stale_after (5 ms) of the newest, stamps 45 to
    50 ms, each on its own stamp, and skips the older ones, saying so (a subscription
    that kept the last 10 would have lost 40 without a word)."""
    q = [0.1, 0.0, 0.0, 0.1]
    start = link.advance()
    link.setpoint(start, q)
    before = link.out.count('/scara/controller_state')
    stamps = [start + k * 1_000_000 for k in range(1, 51)]
    link.controller.process.send_signal(signal.SIGSTOP)
    try:
        for stamp in stamps:
            link.state(stamp, q, wait=False)
        time.sleep(0.05)  # the DDS thread takes them in; the executor does not run
    finally:
        link.controller.process.send_signal(signal.SIGCONT)
    link.out.wait_for('/scara/controller_state', before + 6, timeout=5.0)
    time.sleep(0.3)
    answered = [stamp_of(m) for _, m in link.out.messages('/scara/controller_state', before)
                if stamp_of(m) in stamps]
    said = [(a - start) * 1e-6 for a in answered]
    # SIGSTOP stops its DDS threads too: after SIGCONT they take the backlog in while the
    # executor runs, which may see it in two or three parts. Each part is judged by the
    # rule: its states within 5 ms of its newest answered, the older ones skipped; so
    # every run of skipped states is followed by 6 answered, the last 6 are answered,
    # and most of the backlog is skipped, never worked through
    assert answered == sorted(answered) and answered[-6:] == stamps[-6:], said
    done = [t in answered for t in stamps]
    ends = [k for k in range(len(stamps) - 1) if not done[k] and done[k + 1]]
    assert all(all(done[k + 1:k + 7]) for k in ends), said
    assert done.count(False) >= 20, said
    assert 'stale joint states skipped' in link.controller.output()  # (throttled: once)


def test_without_joint_states_the_watchdog_publishes_the_safe_output(link):
    q = [0.2, 0.0, 0.0, 0.12]
    now = link.advance()
    link.setpoint(now, q)
    link.state(now, q)
    before = link.out.count('/scara/effort_command')
    # while the clock stands still there is no silence: the watchdog's timer does not run
    time.sleep(0.3)
    assert link.out.count('/scara/effort_command') == before
    # 0.3 s of simulated silence: the watchdog ticks every TIMEOUT / 2 and, past TIMEOUT,
    # answers each tick with the safe output (three or more of its six ticks)
    link.clock.run(now + 300 * MS, 10 * MS,
                   lambda: link.out.count('/scara/effort_command') >= before + 3,
                   what='no safe output from the watchdog')
    efforts = link.out.messages('/scara/effort_command', before)
    np.testing.assert_allclose(efforts[-1][1].data, gravity(q), atol=1e-12)
    state = link.out.messages('/scara/controller_state')[-1][1]
    assert state.mode == ControllerState.MODE_SAFE


def _trajectory(points, names=NAMES, start_ns=0):
    msg = JointTrajectory(joint_names=list(names))
    set_stamp(msg.header.stamp, start_ns)
    for t, q in points:
        point = JointTrajectoryPoint(positions=list(map(float, q)), velocities=[0.0] * 4,
                                     accelerations=[0.0] * 4)
        point.time_from_start = Duration(sec=int(t), nanosec=int(round((t % 1) * 1e9)))
        msg.points.append(point)
    return msg


def test_a_trajectory_takes_over_and_an_empty_one_cancels_it(link):
    now = link.advance()
    link.setpoint(now, [0.1, 0.0, 0.0, 0.0])
    link.state(now, [0.1, 0.0, 0.0, 0.0])
    final = [0.15, 0.2, -0.1, 0.05]
    link.trajectories.publish(_trajectory([(0.1, [0.12, 0.1, 0.0, 0.02]), (0.2, final)],
                                          start_ns=now))
    time.sleep(0.05)  # taken in before the state that follows (another topic)
    now = link.advance(400 * MS)  # past its end: it holds the last point, whatever the
    # reference says
    link.setpoint(now, [0.3, 0.3, 0.3, 0.1])
    state, _ = link.state(now, final)
    np.testing.assert_allclose(state.reference, final, atol=1e-12)
    assert state.mode == ControllerState.MODE_TRACKING
    link.trajectories.publish(JointTrajectory(joint_names=NAMES))  # cancel
    time.sleep(0.05)
    now = link.advance()
    link.setpoint(now, [0.3, 0.3, 0.3, 0.1])
    state, _ = link.state(now, final)
    np.testing.assert_allclose(state.reference, [0.3, 0.3, 0.3, 0.1], atol=1e-12)


@pytest.mark.parametrize('bad', [
    _trajectory([(0.5, [0.1, 0.0, 0.0, 0.9])]),  # quill beyond 0.2 m
    _trajectory([(0.5, [0.1, 0.0, 0.0])], names=NAMES[:3]),  # a joint missing
    _trajectory([(0.5, [0.1, 0.0, 0.0, 0.0]), (0.2, [0.1, 0.1, 0.0, 0.0])]),  # time goes back
    _trajectory([(0.5, [0.1, math.inf, 0.0, 0.0])]),
])
def test_bad_trajectories_are_refused_and_reference_goes_on(link, bad):
    link.trajectories.publish(bad)
    time.sleep(0.05)
    now = link.advance()
    link.setpoint(now, [0.2, 0.1, 0.1, 0.1])
    state, _ = link.state(now, [0.2, 0.1, 0.1, 0.1])
    np.testing.assert_allclose(state.reference, [0.2, 0.1, 0.1, 0.1], atol=1e-12)
    assert state.mode == ControllerState.MODE_TRACKING


def answer(link, q_ref, q, qd=np.zeros(4), stamp=None):
    """Send a setpoint and a joint state of one stamp; the (state, effort) answering it."""
    stamp = link.advance() if stamp is None else stamp
    link.setpoint(stamp, q_ref)
    return link.state(stamp, q, qd)


def test_gains_set_live_change_the_next_answer(link, ros_client):
    q_ref, q, qd = np.array([0.1, 0.2, 0.1, 0.05]), np.array([0.11, 0.18, 0.12, 0.04]), \
        np.array([0.05, -0.1, 0.2, 0.0])
    results = set_parameters(ros_client, CONTROLLER, {'gains.kp': [100.0, 0.0, 50.0, 10.0],
                                                      'gains.kd': [0.0] * 4})
    assert all(r.successful for r in results), results
    try:
        state, effort = answer(link, q_ref, q, qd)
        kp = np.array([100.0, 0.0, 50.0, 10.0])
        np.testing.assert_allclose(effort, expected_effort(q, qd, q_ref, np.zeros(4),
                                                           np.zeros(4), kp, 0.0), atol=1e-9)
        mass = pin.crba(MODEL, DATA, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        # Kd = 0: the feedback is M Kp e alone
        np.testing.assert_allclose(state.feedback_effort, mass @ (kp * (q_ref - q)), atol=1e-9)
    finally:
        set_parameters(ros_client, CONTROLLER, {'gains.kp': [KP] * 4, 'gains.kd': [KD] * 4})
    _, effort = answer(link, q_ref, q, qd)
    np.testing.assert_allclose(effort, expected_effort(q, qd, q_ref, np.zeros(4),
                                                       np.zeros(4)), atol=1e-9)


@pytest.mark.parametrize('values, words', [
    ({'gains.kp': [400.0, -1.0, 400.0, 400.0]}, 'every value must be >= 0'),
    ({'gains.kd': [40.0, 40.0]}, 'expected 4 values'),
    ({'watchdog.safe_mode': 'limp'}, 'expected gravity | zero'),
    ({'watchdog.timeout': 0.0}, 'watchdog.timeout'),
    ({'backend': 'pinocchio'}, 'read-only'),
    ({'robot.links.mass': [1.0, 1.0, 1.0, 1.0]}, 'read-only'),
])
def test_a_refused_value_says_why_and_leaves_the_old_one_in_force(
        link, ros_client, values, words):
    results = set_parameters(ros_client, CONTROLLER, values)
    assert len(results) == 1 and not results[0].successful
    assert words in results[0].reason, results[0].reason
    q_ref, q = np.array([0.1, 0.2, 0.1, 0.05]), np.array([0.11, 0.18, 0.12, 0.04])
    _, effort = answer(link, q_ref, q)
    np.testing.assert_allclose(effort, expected_effort(q, np.zeros(4), q_ref, np.zeros(4),
                                                       np.zeros(4)), atol=1e-9)


def test_watchdog_settings_set_live(link, ros_client):
    q = np.array([0.1, 0.0, 0.0, 0.1])
    old = link.advance() - 500_000_000  # stamped half a second ago
    state, _ = answer(link, q, q, stamp=old)
    assert state.mode == ControllerState.MODE_SAFE  # 0.5 s > the default 0.1 s
    assert all(r.successful for r in set_parameters(
        ros_client, CONTROLLER, {'watchdog.timeout': 2.0}))
    try:
        state, _ = answer(link, q, q, stamp=old)
        assert state.mode == ControllerState.MODE_TRACKING  # 0.5 s < 2 s
        assert all(r.successful for r in set_parameters(
            ros_client, CONTROLLER, {'watchdog.timeout': 0.1, 'watchdog.safe_mode': 'zero'}))
        state, effort = answer(link, q, q, stamp=old)
        assert state.mode == ControllerState.MODE_SAFE
        np.testing.assert_array_equal(effort, np.zeros(4))  # zero, not g(q)
    finally:
        set_parameters(ros_client, CONTROLLER, {'watchdog.timeout': 0.1,
                                                'watchdog.safe_mode': 'gravity'})
