"""/diagnostics for the suite's nodes: the small updater the suite needs, in the place of
diagnostic_updater (not installable on the pip runtime).

``Diagnostics(node)`` declares ``diagnostics.period`` (s, 1, read-only) and publishes
one ``diagnostic_msgs/DiagnosticArray`` on ``/diagnostics`` each period, on the steady
clock (a paused simulation still reports). Each task the node added is one status:
name ``<node>: <task>``, ``hardware_id`` the node's namespace, a level (OK, WARN,
ERROR, STALE), a message a person can act on, and key-value pairs. A task is a
callable returning (level, message, {key: value}); one that raises gives an ERROR
status saying so, and the node goes on. ``ServiceStats`` is the servers' task:
requests, refusals, internal errors and the slowest answer in the period, and totals.
"""
from __future__ import annotations

import traceback
from typing import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .parameter_schema import DIAGNOSTICS
from .rate_stats import RateStats  # noqa: F401  (the streams' rate, ROS-free)
from .parameters import declare

OK, WARN, ERROR, STALE = (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR,
                          DiagnosticStatus.STALE)
#: diagnostic_aggregator and rqt_robot_monitor subscribe reliable, volatile.
DIAGNOSTICS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)

Task = Callable[[], tuple[bytes, str, dict]]


class Diagnostics:
    """The node's statuses on /diagnostics, every ``diagnostics.period`` seconds."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.period = declare(node, DIAGNOSTICS['diagnostics.period'])
        self.tasks: list[tuple[str, Task]] = []
        self.publisher = node.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self.timer = node.create_timer(self.period, self.publish,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))

    def add(self, task: str, check: Task) -> None:
        self.tasks.append((task, check))

    def statuses(self) -> list[DiagnosticStatus]:
        node, out = self.node, []
        for task, check in self.tasks:
            status = DiagnosticStatus(name=f'{node.get_name()}: {task}',
                                      hardware_id=node.get_namespace())
            try:
                level, message, values = check()
            except Exception as error:  # a bug in a check: said, and the node goes on
                level, message, values = ERROR, f'the check failed: {error!r}', {
                    'traceback': traceback.format_exc(limit=3)}
            status.level, status.message = level, message
            status.values = [KeyValue(key=str(k), value=_text(v)) for k, v in values.items()]
            out.append(status)
        return out

    def publish(self) -> None:
        array = DiagnosticArray(status=self.statuses())
        array.header.stamp = self.node.get_clock().now().to_msg()
        self.publisher.publish(array)


def _text(value) -> str:
    return f'{value:.6g}' if isinstance(value, float) else str(value)


class ServiceStats:
    """One service's answers: counted by ``record`` (seconds, refused, failed), reported and
    restarted each period by ``check``. Refused: answered ``success = false`` (a request
    the service cannot satisfy, said in its message); failed: an internal error."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.requests = self.refused = self.failed = 0
        self.period = [0, 0, 0, 0.0]  # requests, refused, failed, slowest answer (s)

    def record(self, seconds: float, refused: bool, failed: bool) -> None:
        self.requests += 1
        self.refused += refused
        self.failed += failed
        period = self.period
        period[0] += 1
        period[1] += refused
        period[2] += failed
        period[3] = max(period[3], seconds)

    def check(self) -> tuple[bytes, str, dict]:
        requests, refused, failed, slowest = self.period
        self.period = [0, 0, 0, 0.0]
        values = {'requests in the period': requests, 'refused in the period': refused,
                  'internal errors in the period': failed,
                  'slowest answer in the period (ms)': slowest * 1e3,
                  'requests': self.requests, 'refused': self.refused,
                  'internal errors': self.failed}
        if failed:
            return ERROR, (f'{failed} of {requests} requests failed with an internal error: '
                           'see the node\'s log for the traceback'), values
        if not requests:
            return OK, 'no request in the period', values
        return OK, (f'{requests} requests, {refused} refused, slowest answer '
                    f'{slowest * 1e3:.3g} ms'), values


class InputStats:
    """A subscriber's input and what it made of it: messages ``received``, ``dropped``
    (malformed: the reason kept), and answers ``published`` with the time each took,
    reported and restarted each period by ``check``. No input in a period is WARN (the
    publisher is missing or stopped), a drop is WARN with the last reason."""

    def __init__(self, topic: str, answers: str) -> None:
        self.topic, self.answers = topic, answers
        self.received_total = self.dropped_total = self.published_total = 0
        self.reason = ''
        self._restart()

    def _restart(self) -> None:
        self.received = self.dropped = self.published = 0
        self.busy_ns = self.slowest_ns = 0

    def receive(self) -> None:
        self.received += 1
        self.received_total += 1

    def drop(self, reason: str) -> None:
        self.dropped += 1
        self.dropped_total += 1
        self.reason = reason

    def publish(self, took_ns: int) -> None:
        self.published += 1
        self.published_total += 1
        self.busy_ns += took_ns
        if took_ns > self.slowest_ns:
            self.slowest_ns = took_ns

    def check(self) -> tuple[bytes, str, dict]:
        received, dropped, published = self.received, self.dropped, self.published
        values = {f'{self.topic} received in the period': received,
                  'dropped in the period': dropped,
                  f'{self.answers} in the period': published,
                  'time per answer mean (us)': (self.busy_ns / published * 1e-3
                                                if published else 0.0),
                  'time per answer max (us)': self.slowest_ns * 1e-3,
                  f'{self.topic} received': self.received_total,
                  'dropped': self.dropped_total, self.answers: self.published_total}
        self._restart()
        if not received:
            return WARN, (f'no {self.topic} in the period: is its publisher running (and '
                          'in this namespace)?'), values
        said = f'{received} {self.topic} in, {published} {self.answers} out'
        if dropped:
            return WARN, f'{said}, {dropped} dropped: the last because {self.reason}', values
        return OK, said, values
