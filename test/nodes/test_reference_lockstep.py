"""The reference generator in lockstep, over DDS, on a simulated clock that stands still
at the origin, as a simulation in lockstep does while it waits for its controller (the
simulator's first /clock, t = 0, is held here): a subscriber that matches after the
first one gets the setpoints of that instant again, the same bits. (A module of its
own: /clock is global, and this test publishes it.)"""
import time

import numpy as np
import pytest
from rosgraph_msgs.msg import Clock
from scara_interfaces.msg import JointSetpoint
from scara_runtime.messages.stamps import set_stamp
from scara_testing.ros import stamp_of

pytestmark = pytest.mark.ros
NAMESPACE = '/reflock'
TOPIC = f'{NAMESPACE}/reference'
INITIAL = [0.08, 0.0, 0.0, 0.0]  # config/scara.yaml's robot.initial_positions
AMPLITUDE = [0.05, 0.5, 0.5, 0.02]  # the default sine.amplitude


def test_a_late_subscriber_gets_the_setpoints_of_a_clock_that_stands_still(
        ros_client, start_node, capture):
    node, _ = ros_client
    clock = node.create_publisher(Clock, '/clock', 10)
    held = Clock()
    set_stamp(held.clock, 0)  # the origin of simulated time, and it stays there
    reference = start_node('scara_control', 'reference_generator', '-p', 'use_sim_time:=true',
                           '-p', 'lockstep:=true', namespace=NAMESPACE)
    first = capture({TOPIC: JointSetpoint}, 'reflock_first')
    deadline = time.monotonic() + 30.0
    while first.count(TOPIC) < 3:  # published at t = 0: stamps 0, 1 and 2 ms
        assert time.monotonic() < deadline, reference.output()
        clock.publish(held)
        time.sleep(0.05)
    clock.publish(held)
    time.sleep(0.5)
    sent = [(stamp_of(m), list(m.position) + list(m.velocity) + list(m.acceleration))
            for _, m in first.messages(TOPIC)]
    stamps = sorted({s for s, _ in sent})
    # publish_ahead is two periods of 1 ms: tick 0 and the two ahead of it, and nothing
    # later while the clock stands still
    assert stamps == [0, 1_000_000, 2_000_000], stamps
    # tick 0 is the sine's start: q0 + A (1 - cos 0) = q0, velocity A 2 pi f sin 0 = 0,
    # acceleration A (2 pi f)^2 cos 0 = A pi^2 (f = 0.5 Hz)
    position, velocity, acceleration = np.split(np.array(dict(sent)[0]), 3)
    assert np.array_equal(position, INITIAL) and not velocity.any()
    assert np.allclose(acceleration, np.pi ** 2 * np.array(AMPLITUDE), rtol=1e-12)
    late = capture({TOPIC: JointSetpoint}, 'reflock_late')
    deadline = time.monotonic() + 20.0
    while late.count(TOPIC) < 3:  # looked at every second of the steady clock
        assert time.monotonic() < deadline, reference.output()
        time.sleep(0.05)
    again = [(stamp_of(m), list(m.position) + list(m.velocity) + list(m.acceleration))
             for _, m in late.messages(TOPIC)]
    # the same stamps and the same bits (the first subscriber got a copy too: same again)
    assert dict(again) == dict(sent) and len(again) == 3, (again, sent)
    # (said once they are published: the line may come a moment after them)
    deadline = time.monotonic() + 10.0
    while 'setpoints sent again' not in reference.output():
        assert time.monotonic() < deadline, reference.output()
        time.sleep(0.05)
    assert reference.alive()
    node.destroy_publisher(clock)
    assert reference.stop() == 0
