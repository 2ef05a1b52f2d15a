"""The QoS profiles of the suite's topics, explicit at every publisher and subscription."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: Streams (joint states, setpoints, efforts, Jacobians): reliable, volatile, keep last 10.
#: A reliable publisher matches both reliable and best-effort subscribers.
STREAM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
#: The same for the stream publishers, keeping the last 100 (0.1 s at 1 kHz): a reliable
#: reader (a recorder, an observer) that falls behind by less than that loses nothing.
PUBLISH_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
#: The controller's joint states, every one of which it answers: keep last 100 like their
#: publisher, so that a controller stalled for less than 0.1 s (a busy machine, a
#: scheduler's hiccup) answers the states of the stall late instead of never seeing
#: them (with 10, a stall of 13 ms lost 3 across hosts).
ANSWERED_QOS = PUBLISH_QOS
