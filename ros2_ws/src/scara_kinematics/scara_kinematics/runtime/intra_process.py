"""Intra-process delivery for nodes hosted in one process (rclpy has none; rclcpp does).

Between two nodes of one process a message still costs a serialization, a DDS
write, a wake-up and a take, ~160 us of CPU per hop here at 1 kHz (DESIGN §4):
a three-node loop in one process spent 0.8 core on it. ``connect`` wires every
publisher of the hosted nodes to the subscriptions of the same topic and type
among them: the subscriber's callback is called with the published message
object, synchronously, and its DDS subscription is destroyed so nothing is
delivered twice. The DDS write still happens whenever a subscriber outside
the process is matched (recorders, observers, other stacks), so the topic
looks the same from outside. The other volatile publishers of the hosted nodes
write only when a subscriber is matched too: with nobody listening, rclpy would
still convert and serialize every message (~30 us of a 1 kHz tick here).

Callbacks get the publisher's message object: they must not keep or modify it
(the suite's nodes copy what they keep into arrays). A callback that raises is
logged by the subscriber's node and the publisher goes on.
"""
from __future__ import annotations

import traceback

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy

from .throttled_log import ThrottledLog


def _local_callback(node: Node, callback):
    log = ThrottledLog(node.get_logger())

    def deliver(msg) -> None:
        try:
            callback(msg)
        except Exception:
            if node.context.ok():
                log.error('intra', f'intra-process callback failed:\n{traceback.format_exc()}')
    return deliver


def connect(nodes: list[Node]) -> list[str]:
    """Wire same-topic publishers and subscriptions of ``nodes``; returns the topics wired."""
    wired = []
    for node in nodes:
        for publisher in list(node.publishers):
            local = []
            for other in nodes:
                for sub in list(other.subscriptions):
                    if (sub.topic_name == publisher.topic_name
                            and sub.msg_type is publisher.msg_type and not sub.raw):
                        local.append(_local_callback(other, sub.callback))
                        other.destroy_subscription(sub)
            if local:
                publisher.publish = _publish_to(publisher, local)
                wired.append(publisher.topic_name)
            elif publisher.qos_profile.durability == DurabilityPolicy.VOLATILE:
                publisher.publish = _publish_to(publisher, [])  # latched ones always write
    return wired


def _publish_to(publisher, local):
    dds_publish = publisher.publish
    matched = publisher.get_subscription_count

    def publish(msg) -> None:
        if matched():  # someone outside the process listens
            dds_publish(msg)
        for deliver in local:
            deliver(msg)
    return publish
