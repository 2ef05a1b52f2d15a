"""A fixed-rate schedule on absolute deadlines: which ticks are due, and when the next is.

A plain 1 ms rclpy timer does not hold 1 kHz here (it drifts to 850-970 Hz,
DESIGN §4). ``FixedRate`` runs tick k at start + k * period, so the rate is
exact on average; late ticks are all run at once (catching up: a stream
stamped start + k * period has no gaps), and after a stall of more than
``max_lag`` periods it skips ahead and reports how many ticks it skipped.
Ticks sit on the wall clock's grid (multiples of the period since the epoch),
so a reference generator and a simulator of the same rate produce the same
stamps; ``lead_ns`` runs a schedule that much ahead of its stamps (a setpoint
published before the joint state it will be compared with). The deadlines are on the
monotonic clock and the stamps on the wall clock, and the two drift apart when the
system's clock is slewed (NTP, chrony, a VM's time sync: 0.5 % was seen here, a lag
of 5 ms a second that turned every joint state "old" to the controller after 20 s):
a schedule on the wall grid follows the wall clock, so that tick k runs when the
wall clock reads its stamp. A step of the wall clock beyond ``max_lag`` periods moves
the stamps with it instead (a monotonic schedule never waits an hour for a clock
set back by one).
It holds no thread: the executor that spins the node waits until
``next_deadline()`` and calls ``run_due(now)`` (runtime.stream_executor, whose
``add_schedule`` attaches one to a node).
No rclpy import here.
"""
from __future__ import annotations

import time
from typing import Callable


def run_tick(tick: Callable[[int], None], k: int,
             on_error: Callable[[Exception], None] | None) -> None:
    """``tick(k)``; an exception goes to ``on_error`` (the schedule goes on), or propagates
    without one. Every schedule of the runtime runs its ticks through this."""
    try:
        tick(k)
    except Exception as error:
        if on_error is None:
            raise
        on_error(error)


class FixedRate:
    """Calls ``tick(k)`` for k = 0, 1, 2, ... at ``start_ns + k * period_ns`` (monotonic).

    An exception in ``tick`` goes to ``on_error`` (the schedule goes on); without
    ``on_error`` it propagates.
    """

    def __init__(self, period_ns: int, tick: Callable[[int], None],
                 on_skip: Callable[[int], None] | None = None, max_lag: int = 100,
                 on_error: Callable[[Exception], None] | None = None,
                 lead_ns: int = 0, wall_clock: Callable[[], int] = time.time_ns) -> None:
        if period_ns <= 0:
            raise ValueError(f'period {period_ns} ns: must be positive')
        self.period_ns = int(period_ns)
        self.lead_ns = int(lead_ns)
        self.wall0_ns = 0
        self.tick = tick
        self.on_skip = on_skip
        self.on_error = on_error
        self.max_lag = max_lag
        self.start_ns: int | None = None
        self.k = 0
        self.wall_clock = wall_clock
        self.offset_ns: int | None = None  # wall - monotonic, on the wall grid only

    def start(self, start_ns: int | None = None) -> None:
        """Tick 0 is due at ``start_ns`` (monotonic). By default the ticks are put on the
        wall clock's grid of multiples of the period, ``lead_ns`` early: two schedules
        of one period, in one process or in two, then tick for the same stamps."""
        if start_ns is None:
            wall, monotonic = self.wall_clock(), time.monotonic_ns()
            self.wall0_ns = (wall // self.period_ns + 1) * self.period_ns
            self.offset_ns = wall - monotonic
            start_ns = self.wall0_ns - self.offset_ns - self.lead_ns
        else:
            self.wall0_ns = int(start_ns)
            self.offset_ns = None
        self.start_ns = int(start_ns)
        self.k = 0

    def set_period(self, period_ns: int) -> None:
        """Tick every ``period_ns`` from now on: the grid starts again (``start``), its
        next tick the period's next multiple on the wall clock."""
        if period_ns <= 0:
            raise ValueError(f'period {period_ns} ns: must be positive')
        self.period_ns = int(period_ns)
        if self.start_ns is not None:
            self.start()

    def stamp_ns(self, k: int) -> int:
        """The wall-clock time tick ``k`` stands for (ns since the epoch, on the grid)."""
        return self.wall0_ns + k * self.period_ns

    def next_deadline(self) -> int | None:
        if self.start_ns is None:
            return None
        return self.start_ns + self.k * self.period_ns

    def run_due(self, now_ns: int) -> int:
        """Run every tick whose deadline is <= ``now_ns``; returns how many ran."""
        if self.start_ns is None:
            return 0
        period = self.period_ns
        if self.offset_ns is not None:
            self._follow_wall_clock(now_ns)
        behind = (now_ns - (self.start_ns + self.k * period)) // period
        if behind > self.max_lag:
            self.k += behind
            if self.on_skip is not None:
                self.on_skip(behind)
        ran = 0
        while self.start_ns + self.k * period <= now_ns:
            run_tick(self.tick, self.k, self.on_error)
            self.k += 1
            ran += 1
        return ran

    def _follow_wall_clock(self, now_ns: int) -> None:
        """Move the deadlines by what the wall clock drifted from the monotonic one since
        the last look; a step beyond ``max_lag`` periods moves the stamps (whole periods)
        and leaves the deadlines."""
        offset = self.wall_clock() - now_ns
        drift = offset - self.offset_ns
        self.offset_ns = offset
        if not drift:
            return
        period = self.period_ns
        steps = drift // period if abs(drift) > self.max_lag * period else 0
        self.wall0_ns += steps * period
        self.start_ns -= drift - steps * period
