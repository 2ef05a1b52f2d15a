"""scara_runtime.rclpy_adapter, the one place below rclpy's public API, checked on a live
node against rclpy itself: a wait set that wakes for a message, a timer and a request, the
takes, a timer fired, message info asked for, the raw publish, the clock's reading."""
import contextlib
import time

import pytest
import rclpy
from scara_runtime import rclpy_adapter as rcl
from std_msgs.msg import String
from std_srvs.srv import Trigger

pytestmark = pytest.mark.ros


@pytest.fixture
def node():
    context = rclpy.Context()
    rclpy.init(context=context)
    made = rclpy.create_node(f'adapter_probe_{time.monotonic_ns()}', context=context)
    yield made, context
    made.destroy_node()
    rclpy.try_shutdown(context=context)


def wait_for(node, context, subscription=None, timer=None, service=None, seconds=5.0):
    """One wait on a wait set of the adapter's: the ready handles of each kind."""
    sizes = [int(subscription is not None), 0, int(timer is not None), 0,
             int(service is not None), 0]
    entities = [e for e in (subscription, timer, service) if e is not None]
    with contextlib.ExitStack() as stack:
        rcl.hold(stack, context, entities, [])
        waiting = rcl.wait_set(sizes, context)
        if subscription is not None:
            rcl.adder(waiting, 'subscription', [subscription])()
        if timer is not None:
            assert rcl.add_timer(waiting, timer)
        if service is not None:
            rcl.adder(waiting, 'service', [service])()
        waiting.wait(int(seconds * 1e9))
        return {kind: rcl.ready_in_order(waiting, kind)
                for kind in ('subscription', 'timer', 'service')}


def test_a_message_wakes_the_wait_and_is_taken_as_rclpy_takes_it(node):
    node, context = node
    received = []
    sub = node.create_subscription(String, 'adapter_chatter', received.append, 10)
    other = node.create_subscription(String, 'adapter_quiet', received.append, 10)
    raw_sub = node.create_subscription(String, 'adapter_chatter', received.append, 10, raw=True)
    pub = node.create_publisher(String, 'adapter_chatter', 10)
    deadline = time.monotonic() + 10
    while pub.get_subscription_count() < 2:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    # the CDR of String('hello'), by hand: little-endian header, length 6, the text and NUL
    cdr = b'\x00\x01\x00\x00' + (6).to_bytes(4, 'little') + b'hello\x00'
    rcl.publish_raw(pub)(cdr)
    ready = wait_for(node, context, subscription=sub)
    assert ready['subscription'] == [rcl.pointer(sub)]
    # two subscriptions added at once, the quiet one first: only the other is ready
    with contextlib.ExitStack() as stack:
        rcl.hold(stack, context, [sub, other], [])
        waiting = rcl.wait_set([2, 0, 0, 0, 0, 0], context)
        rcl.adder(waiting, 'subscription', [other, sub])()
        waiting.wait(int(5e9))
        assert rcl.ready_in_order(waiting, 'subscription') == [rcl.pointer(sub)]
    message, info = rcl.take(sub)(String, False)
    assert message.data == 'hello' and info['received_timestamp'] > 0
    data, _ = rcl.take(raw_sub)(String, True)  # the exact bytes
    assert data == cdr
    assert rcl.take(sub)(String, False) is None  # nothing more
    assert not rcl.wants_message_info(sub)
    with_info = node.create_subscription(String, 'other', lambda m, i: None, 10)
    assert rcl.wants_message_info(with_info)


def test_a_due_timer_wakes_the_wait_fires_once_and_a_canceled_one_is_left_out(node):
    node, context = node
    timer = node.create_timer(0.01, lambda: None)
    ready = wait_for(node, context, timer=timer)
    assert ready['timer'] == [rcl.pointer(timer)]
    assert rcl.fire_timer(timer)  # its period starts again: not ready at once
    assert not rcl.fire_timer(timer)
    timer.cancel()
    waiting = rcl.wait_set([0, 0, 1, 0, 0, 0], context)
    assert not rcl.add_timer(waiting, timer)


def test_a_request_wakes_the_wait_and_is_taken_with_its_header(node):
    node, context = node
    service = node.create_service(Trigger, 'adapter_trigger', lambda req, res: res)
    client = node.create_client(Trigger, 'adapter_trigger')
    assert client.wait_for_service(timeout_sec=10)
    assert rcl.take_request(service)[1] is None  # no request yet: no header
    client.call_async(Trigger.Request())
    ready = wait_for(node, context, service=service)
    assert ready['service'] == [rcl.pointer(service)]
    request, header = rcl.take_request(service)
    assert isinstance(request, Trigger.Request) and header is not None


def test_the_clock_reader_reads_the_nodes_clock(node):
    node, _ = node
    before = node.get_clock().now().nanoseconds
    read = rcl.clock_reader(node.get_clock())().nanoseconds
    assert before <= read <= node.get_clock().now().nanoseconds
