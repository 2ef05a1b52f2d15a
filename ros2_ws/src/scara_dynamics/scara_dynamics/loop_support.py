"""ROS side of the fixed-rate nodes: a FixedRate schedule whose troubles go to the node's log.

The schedule runs on the node's executor (scara_kinematics.stream_executor waits
for ``node.rate_schedules``); no extra thread.
"""
from __future__ import annotations

from typing import Callable

from rclpy.node import Node
from scara_kinematics.throttled_log import ThrottledLog

from .rate_loop import FixedRate


def add_schedule(node: Node, period_ns: int, tick: Callable[[int], None],
                 lead_ns: int = 0) -> FixedRate:
    """Run ``tick(k)`` every ``period_ns`` on the node's StreamExecutor; stalls and
    failures are logged, throttled."""
    log = ThrottledLog(node.get_logger())

    def on_skip(ticks: int) -> None:
        log.warning('skip', f'fell {ticks} periods ({ticks * period_ns * 1e-6:.1f} ms) behind '
                    'real time: skipped ahead')

    def on_error(error: Exception) -> None:
        if node.context.ok():  # a publish racing shutdown fails harmlessly
            log.error('tick', f'loop step failed: {error!r}')

    schedule = FixedRate(period_ns, tick, on_skip, on_error=on_error, lead_ns=lead_ns)
    if not hasattr(node, 'rate_schedules'):
        node.rate_schedules = []
    node.rate_schedules.append(schedule)
    return schedule
