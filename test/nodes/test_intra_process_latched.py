"""A latched (transient-local) publisher among hosted nodes, with rclpy and Fast DDS: a
raw consumer of the process that attaches after the message was published gets it at
once, in-process, as the bytes rmw writes; and the DDS history still serves a late
subscriber in another process (here: another context, so another participant)."""
import time

import pytest
import rclpy
from geometry_msgs.msg import TransformStamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from scara_runtime import intra_process
from tf2_msgs.msg import TFMessage

pytestmark = pytest.mark.ros
TOPIC = '/latched_in_process/tf_static'
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _message() -> TFMessage:
    transform = TransformStamped()
    transform.header.frame_id, transform.child_frame_id = 'link4', 'tool0'
    transform.transform.translation.z = -0.125
    transform.transform.rotation.w = 1.0
    return TFMessage(transforms=[transform])


def test_a_raw_consumer_attaching_late_gets_the_latched_message_at_once():
    context = rclpy.Context()
    rclpy.init(context=context)
    outside = rclpy.Context()
    rclpy.init(context=outside)
    try:
        publishing = rclpy.create_node('latched_publisher', context=context)
        consuming = rclpy.create_node('latched_consumer', context=context)
        publisher = publishing.create_publisher(TFMessage, TOPIC, LATCHED)
        intra_process.connect([publishing, consuming])
        publisher.publish(_message())  # nobody matched: only the history keeps it
        deadline = time.monotonic() + 10.0
        while not (found := consuming.get_publishers_info_by_topic(TOPIC)):
            assert time.monotonic() < deadline, 'the publisher never showed in the graph'
            time.sleep(0.05)
        got = []
        assert intra_process.attach_raw(consuming, TOPIC, TFMessage, found,
                                        lambda data, info: got.append((data, info)))
        # at once, before any spin: the bytes kept by the fan-out
        assert len(got) == 1
        data, info = got[0]
        assert deserialize_message(data, TFMessage) == _message()
        assert info['publication_sequence_number'] == 1
        # another participant, subscribing late, gets the same message from DDS's history
        late = rclpy.create_node('latched_late', context=outside)
        heard = []
        late.create_subscription(TFMessage, TOPIC, heard.append, LATCHED)
        executor = rclpy.executors.SingleThreadedExecutor(context=outside)
        executor.add_node(late)
        deadline = time.monotonic() + 20.0
        while not heard:
            assert time.monotonic() < deadline, 'the history never reached a late subscriber'
            executor.spin_once(timeout_sec=0.1)
        assert heard[0] == _message()
    finally:
        intra_process.connect([])  # nothing of this test stays hosted
        rclpy.shutdown(context=context)
        rclpy.shutdown(context=outside)
