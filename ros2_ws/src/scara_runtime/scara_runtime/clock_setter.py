"""The ROS clocks of a process set from /clock for less than rclpy's TimeSource costs.

Under ``use_sim_time`` every node's TimeSource subscribes to /clock and, for each
message, builds a Time from it and sets each of its clocks through
``ROSClock.set_ros_time_override`` (a type check and the handle's context manager each
time): ~3.5 us a message and a node here, and a lockstep container of three nodes and
a recorder hears /clock at every tick. ``lean_time_sources`` gives each such
subscription a callback that does the same with one Time and the clocks' handles
directly; ``set_from_clock`` does it for several time sources at once, one Time for
all (runtime.intra_process hands the hosted nodes' /clock to it in one call).

What a TimeSource does with a message is unchanged: its last time (``_last_time_set``,
for a clock attached later) and every clock attached to it. A clock message rclpy
refuses (negative seconds) raises the same ValueError, which the executor logs.
"""
from __future__ import annotations

from typing import Callable, Iterable

from rclpy.clock_type import ClockType
from rclpy.node import Node
from rclpy.time import Time
from rclpy.time_source import TimeSource


def time_source_of(subscription) -> TimeSource | None:
    """The TimeSource whose /clock subscription this is, or None."""
    callback = subscription.callback
    if getattr(callback, '__func__', None) is TimeSource.clock_callback:
        return callback.__self__
    return None


def set_from_clock(sources: Iterable[TimeSource]) -> Callable[[object], None]:
    """``callback(msg)`` for a rosgraph_msgs/Clock: what TimeSource.clock_callback does,
    for every one of ``sources``, with one Time."""
    sources = list(sources)

    def on_clock(msg) -> None:
        stamp = msg.clock
        time = Time(seconds=stamp.sec, nanoseconds=stamp.nanosec,
                    clock_type=ClockType.ROS_TIME)
        handle = time._time_handle
        for source in sources:
            source._last_time_set = time
            for clock in source._associated_clocks:
                # the executor never destroys a clock while it spins its node
                clock.handle.set_ros_time_override(handle)
    return on_clock


def lean_time_sources(nodes: list[Node]) -> int:
    """Give the /clock subscription of each node's TimeSource the lean callback; how
    many were changed."""
    changed = 0
    for node in nodes:
        for subscription in list(node.subscriptions):
            source = time_source_of(subscription)
            if source is not None:
                subscription.callback = set_from_clock([source])
                changed += 1
    return changed
