"""runtime.clock_setter against rclpy's own TimeSource: the same /clock message sets the
same ROS time on every clock, on the TimeSource's last time (what a clock attached later
starts from), and is refused the same way; in one process, the hosted nodes' clocks are
all set by the simulator's /clock in one call, and a node on its own keeps following a
/clock published over DDS."""
import time

import pytest
import rclpy
from rclpy.clock import ROSClock
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from scara_runtime import clock_setter, intra_process
from scara_runtime.qos import PUBLISH_QOS

pytestmark = pytest.mark.ros
SIM_TIME = [Parameter('use_sim_time', value=True)]


def _clock(sec: int, nanosec: int) -> Clock:
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = sec, nanosec
    return msg


@pytest.fixture
def context():
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    rclpy.shutdown(context=context)


def _node(name: str, context):
    return rclpy.create_node(name, context=context, parameter_overrides=SIM_TIME)


def test_the_lean_callback_sets_what_rclpys_time_source_sets(context):
    lean, plain = _node('lean_clock', context), _node('plain_clock', context)
    assert clock_setter.lean_time_sources([lean]) == 1  # its /clock subscription only
    (sub,) = [s for s in lean.subscriptions if s.topic_name == '/clock']
    (plain_sub,) = [s for s in plain.subscriptions if s.topic_name == '/clock']
    assert clock_setter.time_source_of(sub) is None  # no longer rclpy's callback
    assert clock_setter.time_source_of(plain_sub) is plain._time_source
    for sec, nanosec in ((12, 345), (3, 999_999_999), (0, 0)):  # a jump back included
        sub.callback(_clock(sec, nanosec))
        plain_sub.callback(_clock(sec, nanosec))
        expected = sec * 1_000_000_000 + nanosec  # by hand
        assert lean.get_clock().now().nanoseconds == expected
        assert plain.get_clock().now().nanoseconds == expected
        assert lean._time_source._last_time_set == plain._time_source._last_time_set
    # a clock attached afterwards starts from the last time, as with rclpy's callback
    sub.callback(_clock(7, 5))
    later = ROSClock()
    lean._time_source.attach_clock(later)
    assert later.now().nanoseconds == 7_000_000_005
    # what rclpy refuses, the lean callback refuses the same way
    with pytest.raises(ValueError):
        plain_sub.callback(_clock(-1, 0))
    with pytest.raises(ValueError):
        sub.callback(_clock(-1, 0))
    assert lean.get_clock().now().nanoseconds == 7_000_000_005  # unchanged


def test_hosted_nodes_hear_the_clock_in_one_call(context):
    simulator, controller, reference = (_node(name, context) for name in
                                        ('hosted_sim', 'hosted_ctl', 'hosted_ref'))
    publisher = simulator.create_publisher(Clock, '/clock', PUBLISH_QOS)
    intra_process.connect([simulator, controller, reference])
    for node in (simulator, controller, reference):  # their DDS subscriptions are gone
        assert not [s for s in node.subscriptions if s.topic_name == '/clock']
    assert intra_process.local_subscriptions('/clock') == 1  # one call for the three
    publisher.publish(_clock(42, 1_000))
    for node in (simulator, controller, reference):  # synchronously, no spin
        assert node.get_clock().now().nanoseconds == 42_000_001_000


def test_a_node_on_its_own_follows_clock_over_dds(context):
    outside = rclpy.Context()
    rclpy.init(context=outside)
    try:
        follower = _node('clock_follower', context)
        clock_setter.lean_time_sources([follower])
        talker = rclpy.create_node('clock_talker', context=outside)
        publisher = talker.create_publisher(Clock, '/clock', PUBLISH_QOS)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(follower)
        deadline = time.monotonic() + 20.0
        while follower.get_clock().now().nanoseconds != 5_000_000_250:
            assert time.monotonic() < deadline, 'the follower never heard /clock'
            publisher.publish(_clock(5, 250))
            executor.spin_once(timeout_sec=0.05)
    finally:
        rclpy.shutdown(context=outside)
