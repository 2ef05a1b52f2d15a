"""A simulator that owns the clock, on use_sim_time itself, over DDS: its own ROS clock is
set as it ticks. It has no /clock subscription, and another /clock publisher does not
move it. (A module of its own: /clock is global, and this simulator publishes it.)"""
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from scara_runtime.messages.stamps import set_stamp, stamp_ns

pytestmark = pytest.mark.ros
S = 1_000_000_000
NAMESPACE = '/ownclock'


def test_the_clock_owner_is_not_moved_by_another_clock(ros_client, start_node, capture):
    simulator = start_node('scara_dynamics', 'joint_state_simulator', '-p',
                           'clock.publish:=true', '-p', 'use_sim_time:=true', '-p',
                           'diagnostics.period:=0.2', namespace=NAMESPACE)
    rx = capture({'/clock': Clock, '/diagnostics': DiagnosticArray})
    rx.wait_for_publishers()
    node, _ = ros_client
    deadline = time.monotonic() + 20.0
    while not node.get_publishers_info_by_topic('/clock'):
        assert time.monotonic() < deadline, 'the simulator never published /clock'
        time.sleep(0.05)
    readers = [(e.node_name, e.node_namespace)
               for e in node.get_subscriptions_info_by_topic('/clock')]
    assert ('joint_state_simulator', NAMESPACE) not in readers, readers
    other = node.create_publisher(Clock, '/clock', 10)  # a second simulator, 300 s on
    start = rx.count('/diagnostics')
    for k in range(60):
        msg = Clock()
        set_stamp(msg.clock, 300 * S + k * 10_000_000)
        other.publish(msg)
        time.sleep(0.02)
    # its reports over those 1.2 s are stamped with its own simulated time: instants it
    # published on /clock (the 1 ms grid from 0), rising, never the other clock's 300 s
    stamps = [stamp_ns(a.header.stamp) for _, a in rx.messages('/diagnostics', start)
              if any(s.hardware_id == NAMESPACE for s in a.status)]
    assert len(stamps) >= 3, stamps
    assert all(s < 300 * S and s % 1_000_000 == 0 for s in stamps), stamps

    def mine():
        return {stamp_ns(m.clock) for _, m in rx.messages('/clock')
                if stamp_ns(m.clock) < 300 * S}
    # the two topics are two readers: a report can be in before its tick's /clock is, so
    # wait until /clock has passed the last report's instant before comparing
    deadline = time.monotonic() + 10.0
    while max(mine(), default=0) < stamps[-1] and time.monotonic() < deadline:
        time.sleep(0.02)
    assert stamps == sorted(stamps) and set(stamps) <= mine()
    assert simulator.alive()
    node.destroy_publisher(other)
    assert simulator.stop() == 0
