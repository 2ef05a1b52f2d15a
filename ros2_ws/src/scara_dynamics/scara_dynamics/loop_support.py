"""ROS side of the fixed-rate nodes: a FixedRateLoop whose troubles go to the node's log."""
from __future__ import annotations

from typing import Callable

from rclpy.node import Node
from scara_kinematics.node_support import WARN_PERIOD

from .rate_loop import FixedRateLoop


def start_loop(node: Node, period_ns: int, tick: Callable[[int], None]) -> FixedRateLoop:
    """Start ``tick(k)`` every ``period_ns``; stalls and failures are logged, throttled.

    The node must call ``loop.stop()`` in its destroy_node.
    """
    logger = node.get_logger()

    def on_skip(ticks: int) -> None:
        logger.warning(f'fell {ticks} periods ({ticks * period_ns * 1e-6:.1f} ms) behind '
                       'real time: skipped ahead', throttle_duration_sec=WARN_PERIOD)

    def on_error(error: Exception) -> None:
        if node.context.ok():  # a publish racing shutdown fails harmlessly
            logger.error(f'loop step failed: {error!r}', throttle_duration_sec=WARN_PERIOD)

    loop = FixedRateLoop(period_ns, tick, on_skip, name=node.get_name(), on_error=on_error)
    loop.start()
    return loop
