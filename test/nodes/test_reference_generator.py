"""reference_generator over DDS: a consistent stream on the 1 ms grid, profiles from
parameters, and profiles that leave the limits refused at start.

The stream's content is judged on simulated time, with the test as the ROS clock
(DrivenClock): the generator publishes each setpoint as the clock reaches its stamp less
publish_ahead, so what it publishes is counted in ticks a loaded machine cannot skip."""
import time

import numpy as np
import pytest
from conftest import CONFIG
from scara_testing.ros import DrivenClock, NodeProcess, stamp_of
from scara_description.core.description import load_description
from scara_interfaces.msg import JointSetpoint

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))
A = np.array([0.05, 0.5, 0.5, 0.02])
MS = 1_000_000
LEAD = 2 * MS  # publish_ahead's default: two periods at 1 kHz
SIM = ('-p', 'use_sim_time:=true')


def newest(rx, topic) -> int:
    """The stamp of the last setpoint in (the generator publishes them in stamp order)."""
    count = rx.count(topic)
    return stamp_of(rx.messages(topic, count - 1)[0][1]) if count else -1


def clocked(ros_client, capture, topic, node, name):
    """A capture of ``topic`` and the test's /clock, both matched to the generator
    ``node``. Each test stops its generator: the next test's clock starts at 0 again."""
    rx = capture({topic: JointSetpoint}, name)
    rx.wait_for_publishers()
    clock = DrivenClock(ros_client)
    clock.wait_for_subscribers(node)
    # the generator writes to the readers it has matched, which it may do after this
    # capture has matched it: the clock moves a tick at a time until a setpoint comes
    deadline = time.monotonic() + 20.0
    while not rx.count(topic):
        assert time.monotonic() < deadline, f'no setpoint on {topic}'
        clock.publish(clock.now_ns + MS)
        time.sleep(0.02)
    return rx, clock


def advance(clock, rx, topic, to_ns, step_ns=10 * MS) -> None:
    """Move the clock to ``to_ns`` in steps, each once the setpoints of the last are in."""
    t = clock.now_ns
    while t < to_ns:
        t = min(t + step_ns, to_ns)
        clock.until(t, lambda: newest(rx, topic) >= t + LEAD,
                    what=f'no setpoint stamped {(t + LEAD) * 1e-9:.3f} s on {topic}')


def test_default_sine_is_consistent_and_within_its_swing(start_node, capture, ros_client):
    generator = start_node('scara_control', 'reference_generator', *SIM)
    rx, clock = clocked(ros_client, capture, '/scara/reference',
                        '/scara/reference_generator', 'ref')
    advance(clock, rx, '/scara/reference', clock.now_ns + 10 * MS)
    start, t0 = rx.count('/scara/reference'), clock.now_ns
    advance(clock, rx, '/scara/reference', t0 + 600 * MS)
    msgs = [m for _, m in rx.messages('/scara/reference', start)]
    assert msgs[0].name == list(ROBOT.joint_names)
    t = np.array([stamp_of(m) for m in msgs])
    # on the simulated 1 ms grid, each stamp once, up to where the clock stands + 2 ms
    assert (t % MS == 0).all() and (np.diff(t) > 0).all() and t[-1] == t0 + 600 * MS + LEAD
    assert len(t) >= 550, f'{len(t)} of 600 setpoints captured'
    q = np.array([m.position for m in msgs])
    qd = np.array([m.velocity for m in msgs])
    qdd = np.array([m.acceleration for m in msgs])
    assert (q - ROBOT.initial_positions >= -1e-12).all()
    assert (q - ROBOT.initial_positions <= 2 * A + 1e-12).all()
    assert np.ptp(q[:, 1]) > 0.5  # it swings: 0.6 s of a 0.5 Hz sine of 0.5 rad
    # velocity and acceleration are the derivatives of the stream itself
    consecutive = np.flatnonzero((t[2:] - t[:-2]) == 2 * MS) + 1
    h = 1e-3
    np.testing.assert_allclose(qd[consecutive],
                               (q[consecutive + 1] - q[consecutive - 1]) / (2 * h), atol=5e-6)
    np.testing.assert_allclose(qdd[consecutive],
                               (qd[consecutive + 1] - qd[consecutive - 1]) / (2 * h), atol=5e-5)
    assert generator.stop() == 0


def test_quintic_and_cartesian_defaults_start(tmp_path):
    for profile in ('quintic', 'cartesian'):
        node = NodeProcess('scara_control', 'reference_generator', '-p', f'profile:={profile}',
                           '-r', f'__ns:=/{profile}_defaults', log_dir=tmp_path)
        started = f'{profile} reference at 1000 Hz (4 s, then holds)'
        deadline = time.monotonic() + 20.0
        while started not in node.output() and node.alive() and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(0.5)  # and it goes on
        assert node.alive(), node.output()
        assert node.stop() == 0
        assert started in node.output()


def test_a_quintic_from_parameters_ends_at_its_waypoint(start_node, capture, ros_client):
    waypoint = [0.2, 0.5, -0.5, 0.1]
    generator = start_node('scara_control', 'reference_generator', *SIM,
                           '-p', 'profile:=quintic', '-p', f'quintic.waypoints:={waypoint}',
                           '-p', 'quintic.durations:=[2.0]',
                           '-r', '__node:=quintic_reference', namespace='/quintic')
    topic = '/quintic/reference'
    rx, clock = clocked(ros_client, capture, topic, '/quintic/quintic_reference', 'quintic')
    # its schedule began at the generator's start, simulated time 0
    assert clock.now_ns < 1500 * MS, 'discovery took 1.5 s of the simulated 2 s'
    advance(clock, rx, topic, 1500 * MS, step_ns=50 * MS)
    moving = rx.messages(topic, rx.count(topic) - 1)[0][1]
    assert moving.velocity.tolist() != [0.0] * 4  # on its way at 1.5 s of 2
    advance(clock, rx, topic, 2300 * MS, step_ns=50 * MS)
    last = rx.messages(topic, rx.count(topic) - 1)[0][1]
    assert stamp_of(last) == 2302 * MS  # 0.3 s past its end: it holds the waypoint, at rest
    np.testing.assert_allclose(last.position, waypoint, atol=1e-12)
    assert last.velocity.tolist() == [0.0] * 4
    assert generator.stop() == 0


@pytest.mark.parametrize('args, words', [
    (['-p', 'sine.frequency:=2.0'], 'velocity limit of joint2'),
    (['-p', 'sine.amplitude:=[-0.1, 0.5, 0.5, 0.02]'], 'limits of joint1'),
    (['-p', 'profile:=spiral'], "profile = 'spiral'"),
    (['-p', 'profile:=quintic', '-p', 'quintic.waypoints:=[0.1, 0.2]'],
     '4 values per waypoint'),
    (['-p', 'profile:=cartesian', '-p', 'cartesian.waypoints:=[0.9, -0.3, 0.3, 0.0]',
      '-p', 'cartesian.durations:=[1.0]'], 'out of reach by 0.25 m'),
    (['-p', 'rate_hz:=0.0'], 'rate_hz'),
])
def test_bad_profiles_stop_the_node_with_the_reason(args, words, tmp_path):
    node = NodeProcess('scara_control', 'reference_generator', *args, log_dir=tmp_path)
    node.process.wait(30)
    assert node.process.returncode == 2
    assert words in node.output(), node.output()


def test_the_sine_is_set_live_and_a_sine_that_leaves_the_limits_is_refused(
        start_node, capture, ros_client):
    from scara_testing.ros import set_parameters

    generator = start_node('scara_control', 'reference_generator', *SIM, namespace='/live_ref')
    node, topic = '/live_ref/reference_generator', '/live_ref/reference'
    rx, clock = clocked(ros_client, capture, topic, node, 'live_ref')
    advance(clock, rx, topic, clock.now_ns + 300 * MS)
    for values, words in (({'sine.amplitude': [-0.1, 0.5, 0.5, 0.02]},
                           'limits of joint1 at t = '),  # b1 = 0.08 - 0.2 at t = 1 s
                          ({'sine.frequency': 2.0}, 'velocity limit of joint2'),
                          ({'profile': 'hold'}, 'read-only'),
                          ({'rate_hz': 10.0}, 'read-only')):
        result, = set_parameters(ros_client, node, values)
        assert not result.successful and words in result.reason, result.reason
    before = rx.count(topic)
    assert np.ptp([m.position[1] for _, m in rx.messages(topic)]) > 0.05  # it was moving
    result, = set_parameters(ros_client, node, {'sine.amplitude': [0.0] * 4})
    assert result.successful, result.reason
    # the clock stood still while the parameter was set: every setpoint published since
    # is stamped after where it stood + 2 ms, and of the new sine. A = 0:
    # q0 + 0 (1 - cos 2 pi f t) is q0 exactly, at rest
    set_at = clock.now_ns
    advance(clock, rx, topic, set_at + 200 * MS)
    later = [m for _, m in rx.messages(topic, before)]
    assert stamp_of(later[0]) > set_at + LEAD and len(later) >= 150, len(later)
    for msg in later:
        np.testing.assert_array_equal(msg.position, ROBOT.initial_positions)
        np.testing.assert_array_equal(msg.velocity, np.zeros(4))
    assert generator.stop() == 0
