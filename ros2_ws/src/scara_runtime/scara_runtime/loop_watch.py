"""The launcher's watch on the loop's rate: one line when the machine cannot keep it.

The stream nodes report their rate on /diagnostics (``<node>: rate``, runtime.
diagnostics.RateStats: ERROR beyond 10 % short), each period. ``LoopWatch`` reads
those of one namespace when asked (nothing spins: the subscription keeps what came in
the middleware, as clock_reader does) and, once a stream has been in ERROR for two
reports in a row (2 s at the default period), gives one line: which stream, the rate
measured against its target, the machine's load, and what to do (``--lockstep``, or
a lower ``rate_hz``), once per stream: /diagnostics and scripts/status.sh go on
saying how it fares. The controller's loop status says ERROR when it cannot keep up
(more than 10 % of its answers from joint states older than 2 periods): two of those
in a row give one line too, with the share late and the ways out (among them
``--realtime-priority``: SCHED_FIFO, runtime.realtime).
"""
from __future__ import annotations

import os

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from . import rclpy_adapter as rcl

#: ERROR reports in a row before the line is said (two periods: 2 s by default).
REPORTS = 2


def overrun_line(name: str, values: dict, reports: int, period: float) -> str:
    """The one line for a stream ``name`` whose last ``reports`` were ERROR."""
    load = os.getloadavg()[0]
    cores = len(os.sched_getaffinity(0))
    rate = float(values.get('rate (Hz)', 'nan'))
    target = float(values.get('target rate (Hz)', 'nan'))
    return (f'the loop cannot keep its rate: {name} ticks at {rate:.0f} Hz of {target:g} Hz '
            f'for {reports * period:.0f} s (load {load:.1f} on {cores} core(s)). To simulate '
            'correctly at whatever speed this machine allows, run with --lockstep; or lower '
            'rate_hz (a --params-file setting the simulator\'s and the reference\'s)')


def late_line(name: str, message: str, reports: int, period: float) -> str:
    """The one line for a controller ``name`` whose last ``reports`` said it cannot keep up
    (``message``: the last one's, which counts the late answers)."""
    load = os.getloadavg()[0]
    cores = len(os.sched_getaffinity(0))
    late = message.split(': the controller')[0]
    return (f'the loop cannot keep up: {name} answered {late}, for {reports * period:.0f} s '
            f'(load {load:.1f} on {cores} core(s)). Run the container deployment (the '
            'default), --realtime-priority 50 (root: other work then cannot keep the loop '
            'waiting), --lockstep to simulate correctly at this machine\'s speed, or a lower '
            'rate_hz')


class LoopWatch:
    """The rate statuses of ``namespace`` on /diagnostics, read by ``poll``."""

    def __init__(self, namespace: str, name: str = 'launch_loop_watch') -> None:
        self.namespace = namespace
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.subscription = self.node.create_subscription(
            DiagnosticArray, '/diagnostics', lambda msg: None,
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.errors: dict[str, int] = {}  # stream: ERROR reports in a row
        self.said: set[str] = set()

    def poll(self, period: float = 1.0) -> list[str]:
        """The lines due now (none most of the time)."""
        lines = []
        while (taken := rcl.take(self.subscription)(DiagnosticArray, False)):
            for status in taken[0].status:
                late = status.name.endswith(': loop')
                if status.hardware_id != self.namespace or not (
                        late or status.name.endswith(': rate')):
                    continue
                name = status.name.split(':')[0]
                if status.level != DiagnosticStatus.ERROR or (
                        late and 'cannot keep up' not in status.message):
                    self.errors[name] = 0
                    continue
                self.errors[name] = self.errors.get(name, 0) + 1
                if self.errors[name] >= REPORTS and name not in self.said:
                    self.said.add(name)
                    if late:
                        lines.append(late_line(name, status.message, self.errors[name],
                                               period))
                        continue
                    values = {v.key: v.value for v in status.values}
                    lines.append(overrun_line(name, values, self.errors[name], period))
        return lines

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()
