"""A stream published as its values among hosted nodes (runtime.intra_process
.publish_values), with rclpy and Fast DDS: a hosted subscription that takes values gets
the publisher's arrays themselves and the message is never built for it; one that does
not gets the message, built once a publish; a raw consumer of the process gets that
message's bytes; and a subscriber in another participant, once matched, gets it over DDS.
"""
import time

import numpy as np
import pytest
import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from scara_runtime import intra_process
from std_msgs.msg import Float64MultiArray

pytestmark = pytest.mark.ros
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                 reliability=ReliabilityPolicy.RELIABLE)
ALONE, SHARED = '/values_in_process/alone', '/values_in_process/shared'


class Built:
    """A build() that counts its calls: the message of the values it is given."""

    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, data: np.ndarray):
        def build() -> Float64MultiArray:
            self.calls += 1
            return Float64MultiArray(data=data.tolist())
        return build


@pytest.fixture
def hosted():
    context = rclpy.Context()
    rclpy.init(context=context)
    outside = rclpy.Context()
    rclpy.init(context=outside)
    try:
        yield context, outside
    finally:
        intra_process.connect([])  # nothing of this test stays hosted
        rclpy.shutdown(context=context)
        rclpy.shutdown(context=outside)


def matched_outside(publisher, context, name: str) -> tuple:
    """A subscriber of ``publisher``'s topic in another participant, once matched: its node
    and the list its messages go to (for ``heard_outside``)."""
    heard = []
    node = rclpy.create_node(name, context=context)
    node.create_subscription(Float64MultiArray, publisher.topic_name, heard.append, QOS)
    deadline = time.monotonic() + 20.0
    while publisher.get_subscription_count() == 0:
        assert time.monotonic() < deadline, 'the outside subscriber never matched'
        time.sleep(0.05)
    return node, heard


def heard_outside(outside: tuple, publish) -> tuple[int, list]:
    """``publish()`` every 0.1 s until the outside subscriber hears one (the writer can match
    the reader before the reader matches it, and a first message is then lost): how many
    were published, and what was heard."""
    node, heard = outside
    executor = rclpy.executors.SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    published = 0
    deadline = time.monotonic() + 20.0
    while not heard:
        assert time.monotonic() < deadline, 'no message reached the outside subscriber'
        publish()
        published += 1
        executor.spin_once(timeout_sec=0.1)
    return published, [list(m.data) for m in heard]


def test_values_go_as_they_are_and_the_message_only_to_those_who_need_it(hosted):
    context, outside = hosted
    publishing = rclpy.create_node('values_publisher', context=context)
    taking = rclpy.create_node('values_taker', context=context)
    reading = rclpy.create_node('message_reader', context=context)
    alone = publishing.create_publisher(Float64MultiArray, ALONE, QOS)
    shared = publishing.create_publisher(Float64MultiArray, SHARED, QOS)
    values, messages = {ALONE: [], SHARED: []}, []
    for topic in (ALONE, SHARED):
        taking.create_subscription(Float64MultiArray, topic, lambda m: None, QOS) \
            .values_callback = values[topic].append
    reading.create_subscription(Float64MultiArray, SHARED, messages.append, QOS)
    assert sorted(intra_process.connect([publishing, taking, reading])) == [ALONE, SHARED]
    built = Built()

    # only a values taker: it gets the very array, and nothing is built
    data = np.array([1.0, 2.0, 3.0, 4.0])
    intra_process.publish_values(alone, (data,), built(data))
    assert values[ALONE] == [data] and values[ALONE][0] is data and built.calls == 0

    # a values taker and a message reader: the array to one, one message built for the other
    intra_process.publish_values(shared, (data,), built(data))
    assert values[SHARED][0] is data and built.calls == 1
    assert [list(m.data) for m in messages] == [[1.0, 2.0, 3.0, 4.0]]

    # a raw consumer of the process (the recorder's way): the message built, its bytes fed
    deadline = time.monotonic() + 10.0
    while not (found := taking.get_publishers_info_by_topic(ALONE)):
        assert time.monotonic() < deadline, 'the publisher never showed in the graph'
        time.sleep(0.05)
    raw = []

    def take_raw(data, info):
        raw.append(data)
    assert intra_process.attach_raw(taking, ALONE, Float64MultiArray, found, take_raw)
    second = np.array([5.0, 6.0, 7.0, 8.0])
    intra_process.publish_values(alone, (second,), built(second))
    assert built.calls == 2 and values[ALONE][-1] is second
    assert list(deserialize_message(raw[-1], Float64MultiArray).data) == [5.0, 6.0, 7.0, 8.0]
    intra_process.detach_raw(ALONE, take_raw)

    # a subscriber in another participant: once matched, each publish is built for it
    listener = matched_outside(alone, outside, 'values_outside')
    third = np.array([9.0, 10.0, 11.0, 12.0])
    published, got = heard_outside(
        listener, lambda: intra_process.publish_values(alone, (third,), built(third)))
    assert built.calls == 2 + published and values[ALONE][-1] is third
    assert got[0] == [9.0, 10.0, 11.0, 12.0]


def test_a_publisher_without_a_fan_out_publishes_the_built_message(hosted):
    context, outside = hosted
    node = rclpy.create_node('values_unhosted', context=context)
    publisher = node.create_publisher(Float64MultiArray, ALONE, QOS)  # never connected
    listener = matched_outside(publisher, outside, 'values_unhosted_outside')
    built = Built()
    data = np.array([0.5, 0.25, 0.125, 0.0625])
    published, got = heard_outside(
        listener, lambda: intra_process.publish_values(publisher, (data,), built(data)))
    assert built.calls == published and got[0] == [0.5, 0.25, 0.125, 0.0625]
