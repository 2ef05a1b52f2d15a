"""A fixed-rate stream's rate against its target, for its /diagnostics status
(runtime.diagnostics reports it): ROS-free, on an injected clock, so that its arithmetic
is tested without a node (test/core/test_rate_stats.py)."""
from __future__ import annotations

from typing import Callable

#: diagnostic_msgs/DiagnosticStatus's levels (bytes, as rclpy gives them)
OK, WARN, ERROR = b'\x00', b'\x01', b'\x02'


class RateStats:
    """A fixed-rate stream's ticks against its target, on the node's clock (ROS time:
    simulated seconds under ``use_sim_time``), reported and restarted each period by
    ``check``: the rate achieved (WARN beyond WARN_BELOW of the target, ERROR beyond
    ERROR_BELOW), the period jitter p99 (|interval - period|), the ticks skipped after a
    stall (``skipped``, from the schedule).

    On the wall clock the rate is the period's ticks over the time from check to check: a
    stall is said in the period it is in. ``between_ticks`` (simulated time, a clock that
    another node drives) judges the period's ticks over the time from its first tick to
    its last, as ``ros2 topic hz`` does: a node whose /clock has moved on before it has run
    the ticks that makes due (a loaded process, in lockstep) is behind its clock at a
    check, not short of its rate. A period without a tick still says 0 Hz."""

    WARN_BELOW = 0.05
    ERROR_BELOW = 0.10

    def __init__(self, period_ns: int, now_ns: Callable[[], int],
                 between_ticks: bool = False) -> None:
        self.period_ns = period_ns
        self.now_ns = now_ns
        self.between_ticks = between_ticks
        self.skipped_total = 0
        self._restart(None)

    def _restart(self, last) -> None:
        self.since = self.now_ns()
        self.first = last  # the tick the period's intervals start from
        self.last = last
        self.ticks = 0
        self.skipped = 0
        self.intervals: list[int] = []

    def tick(self) -> None:
        now = self.now_ns()
        if self.last is None:  # the first tick opens the first window: none before it
            self.since = self.first = self.last = now
            return
        self.intervals.append(now - self.last)
        self.last = now
        self.ticks += 1

    def skip(self, ticks: int) -> None:
        self.skipped += ticks
        self.skipped_total += ticks

    def check(self) -> tuple[bytes, str, dict]:
        elapsed = self.now_ns() - self.since
        ticks, skipped, intervals = self.ticks, self.skipped, sorted(self.intervals)
        if self.between_ticks and ticks:
            elapsed = self.last - self.first
        started = self.last is not None
        self._restart(self.last)
        target = 1e9 / self.period_ns
        if not started:
            return OK, 'not ticking yet (starting, or waiting for a subscriber)', {
                'target rate (Hz)': target}
        if elapsed <= 0:  # time stands still (a paused simulation): nothing to judge
            return OK, 'time does not advance: no tick expected', {
                'target rate (Hz)': target, 'skipped ticks': self.skipped_total}
        rate = ticks * 1e9 / elapsed
        jitter = (abs(intervals[int(0.99 * (len(intervals) - 1))] - self.period_ns) * 1e-6
                  if intervals else 0.0)
        values = {'rate (Hz)': rate, 'target rate (Hz)': target,
                  'period jitter p99 (ms)': jitter, 'ticks skipped in the period': skipped,
                  'skipped ticks': self.skipped_total}
        short = 1.0 - rate / target
        said = (f'{rate:.1f} Hz of {target:g} Hz ({abs(short) * 100:.1f} % '
                f'{"short" if short > 0 else "over"})'
                + (f', {skipped} ticks skipped after a stall' if skipped else ''))
        if short > self.ERROR_BELOW:
            return ERROR, said + ': the machine cannot keep this rate (fewer nodes, a lower '\
                'rate_hz, or --lockstep to simulate at its pace)', values
        if short > self.WARN_BELOW:
            return WARN, said, values
        return OK, said, values
