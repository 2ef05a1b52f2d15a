"""The newest /clock, read now and then by a program that is not a node of the suite
(the launcher's ``--duration`` under ``--sim-time``, the time benchmark).

A simulator as fast as it goes publishes /clock at 10 kHz and more: a Python callback
per message would take a good part of a core from the suite it measures. So nothing
spins here: the subscription keeps the last sample (best effort, depth 1) in the
middleware, and ``seconds()`` takes it when asked, once.
"""
from __future__ import annotations

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from . import rclpy_adapter as rcl


class LatestClock:
    """The simulated time last published on /clock, in seconds (0 before the first)."""

    def __init__(self, name: str = 'clock_reader') -> None:
        self.context = rclpy.Context()
        # the program keeps its own SIGINT and SIGTERM handling
        rclpy.init(args=[], context=self.context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.subscription = self.node.create_subscription(
            Clock, '/clock', lambda msg: None,
            QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        self.latest = 0.0

    def seconds(self) -> float:
        taken = rcl.take(self.subscription)(Clock, False)
        if taken is not None:
            clock = taken[0].clock
            self.latest = clock.sec + clock.nanosec * 1e-9
        return self.latest

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()
