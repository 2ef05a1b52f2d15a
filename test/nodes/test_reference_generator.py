"""reference_generator over DDS: a consistent stream on the 1 ms grid, profiles from
parameters, and profiles that leave the limits refused at start."""
import time

import numpy as np
import pytest
from conftest import CONFIG
from scara_testing.ros import NodeProcess, stamp_of
from scara_description.core.description import load_description
from scara_interfaces.msg import JointSetpoint

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))
A = np.array([0.05, 0.5, 0.5, 0.02])


def collect(capture, seconds, name='ref'):
    rx = capture({'/scara/reference': JointSetpoint}, name)
    rx.wait_for_publishers()
    rx.wait_for('/scara/reference', 10)
    start = rx.count('/scara/reference')
    time.sleep(seconds)
    return [m for _, m in rx.messages('/scara/reference', start)]


def test_default_sine_is_consistent_and_within_its_swing(start_node, capture):
    start_node('scara_control', 'reference_generator')
    msgs = collect(capture, 0.6)
    assert msgs[0].name == list(ROBOT.joint_names)
    t = np.array([stamp_of(m) for m in msgs])
    assert (t % 1_000_000 == 0).all()
    q = np.array([m.position for m in msgs])
    qd = np.array([m.velocity for m in msgs])
    qdd = np.array([m.acceleration for m in msgs])
    assert (q - ROBOT.initial_positions >= -1e-12).all()
    assert (q - ROBOT.initial_positions <= 2 * A + 1e-12).all()
    # velocity and acceleration are the derivatives of the stream itself
    consecutive = np.flatnonzero((t[2:] - t[:-2]) == 2_000_000) + 1
    h = 1e-3
    np.testing.assert_allclose(qd[consecutive],
                               (q[consecutive + 1] - q[consecutive - 1]) / (2 * h), atol=5e-6)
    np.testing.assert_allclose(qdd[consecutive],
                               (qd[consecutive + 1] - qd[consecutive - 1]) / (2 * h), atol=5e-5)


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


def test_a_quintic_from_parameters_ends_at_its_waypoint(start_node, capture):
    waypoint = [0.2, 0.5, -0.5, 0.1]
    start_node('scara_control', 'reference_generator', '-p', 'profile:=quintic',
               '-p', f'quintic.waypoints:={waypoint}', '-p', 'quintic.durations:=[0.5]',
               '-r', '__node:=quintic_reference', namespace='/quintic')
    rx_msgs = collect_topic(capture, '/quintic/reference', 3.0)
    last = rx_msgs[-1]
    np.testing.assert_allclose(last.position, waypoint, atol=1e-12)
    assert last.velocity.tolist() == [0.0] * 4


def collect_topic(capture, topic, seconds):
    rx = capture({topic: JointSetpoint}, 'quintic')
    rx.wait_for_publishers()
    rx.wait_for(topic, 1)
    time.sleep(seconds)
    return [m for _, m in rx.messages(topic)]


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

    start_node('scara_control', 'reference_generator', namespace='/live_ref')
    node = '/live_ref/reference_generator'
    rx = capture({'/live_ref/reference': JointSetpoint}, 'live_ref')
    rx.wait_for_publishers()
    rx.wait_for('/live_ref/reference', 10)
    for values, words in (({'sine.amplitude': [-0.1, 0.5, 0.5, 0.02]},
                           'limits of joint1 at t = '),  # b1 = 0.08 - 0.2 at t = 1 s
                          ({'sine.frequency': 2.0}, 'velocity limit of joint2'),
                          ({'profile': 'hold'}, 'read-only'),
                          ({'rate_hz': 10.0}, 'read-only')):
        result, = set_parameters(ros_client, node, values)
        assert not result.successful and words in result.reason, result.reason
    result, = set_parameters(ros_client, node, {'sine.amplitude': [0.0] * 4})
    assert result.successful, result.reason
    set_at = time.time_ns()
    # stamps are on the wall clock: a setpoint stamped 50 ms after the answer was made
    # after the new sine was in force (it is published 2 ms before its stamp)
    later = []
    deadline = time.monotonic() + 30.0
    while len(later) < 100:
        assert time.monotonic() < deadline, f'{len(later)} setpoints after the change'
        time.sleep(0.05)
        later = [m for _, m in rx.messages('/live_ref/reference')
                 if stamp_of(m) > set_at + 50_000_000]
    # A = 0: from the next tick on, q0 + 0 (1 - cos 2 pi f t) is q0 exactly, at rest
    for msg in later:
        np.testing.assert_array_equal(msg.position, ROBOT.initial_positions)
        np.testing.assert_array_equal(msg.velocity, np.zeros(4))
