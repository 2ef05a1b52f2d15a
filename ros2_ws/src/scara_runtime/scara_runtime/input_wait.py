"""One line, once, naming the inputs nothing publishes: what a node started alone waits for.

A subset of the suite on one host (``launch.sh --nodes``) may have its partner on
another host, or nowhere yet: a controller with no simulator sits silent, and its
user cannot tell a slow discovery from a missing node. ``say_what_is_missing``
looks once, WAIT_NOTICE_S of steady time after the start (discovery takes a
fraction of that), and names the input topics with no publisher on the graph, in
one warning. A publisher hosted in the same process counts: its DDS publisher is
on the graph like any other. Nothing is checked per message.
"""
from __future__ import annotations

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

#: Seconds of steady time after the start before the node looks.
WAIT_NOTICE_S = 3.0


def missing_publishers(node: Node, topics) -> list[str]:
    """Those of ``topics`` (names as the node subscribes them: relative ones are expanded
    in its namespace) that no publisher serves, fully qualified."""
    names = [node.resolve_topic_name(topic) for topic in topics]
    return [name for name in names if node.count_publishers(name) == 0]


def say_what_is_missing(node: Node, topics, after: float = WAIT_NOTICE_S) -> None:
    """After ``after`` s, warn once which of ``topics`` no publisher serves (if any)."""
    topics = list(topics)
    timer = None

    def look() -> None:
        timer.cancel()  # once (cancelled, not destroyed, inside its own callback)
        missing = missing_publishers(node, topics)
        if missing:
            node.get_logger().warning(
                f'waiting for {", ".join(missing)}: no publisher on the graph yet (start '
                'the node that publishes it, on this host or another on the same '
                'ROS_DOMAIN_ID)')
    timer = node.create_timer(after, look, clock=Clock(clock_type=ClockType.STEADY_TIME))
