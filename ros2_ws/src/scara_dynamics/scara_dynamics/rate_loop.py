"""A fixed-rate loop on its own thread, on absolute deadlines.

A plain 1 ms rclpy timer does not hold 1 kHz here (it drifts to 850-970 Hz,
DESIGN §4). This loop sleeps to deadline k = start + k * period, so the rate
is exact on average; a late tick is run at once (catching up, every tick
runs, so a stream stamped k * period has no gaps), and after a stall of more
than ``max_lag`` ticks it skips ahead and reports how many it skipped.
No rclpy import here.
"""
from __future__ import annotations

import ctypes
import threading
import time
from typing import Callable


_PR_SET_TIMERSLACK = 29


def _reduce_timer_slack(nanoseconds: int = 1000) -> None:
    """Linux wakes a sleeping thread up to its timer slack (50 us by default) late; 1 us
    halves the median lateness of a 1 kHz loop here. Best effort: elsewhere a no-op."""
    try:
        ctypes.CDLL(None).prctl(_PR_SET_TIMERSLACK, nanoseconds, 0, 0, 0)
    except (OSError, AttributeError):
        pass


class FixedRateLoop:
    """Calls ``tick(k)`` for k = 0, 1, 2, ... at ``start + k * period_ns``.

    An exception in ``tick`` goes to ``on_error`` and the loop goes on; without
    ``on_error`` it ends the loop and is kept in ``error``.
    """

    def __init__(self, period_ns: int, tick: Callable[[int], None],
                 on_skip: Callable[[int], None] | None = None, max_lag: int = 100,
                 name: str = 'rate-loop',
                 on_error: Callable[[Exception], None] | None = None) -> None:
        self.period_ns = int(period_ns)
        self.tick = tick
        self.on_skip = on_skip
        self.on_error = on_error
        self.max_lag = max_lag
        self._stopping = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self.start_ns = 0
        self.error: BaseException | None = None

    def start(self) -> None:
        self.start_ns = time.monotonic_ns()
        self._thread.start()

    def stop(self, timeout: float = 2.0) -> None:
        self._stopping.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout)

    def _run(self) -> None:
        _reduce_timer_slack()
        period, k = self.period_ns, 0
        try:
            while not self._stopping.is_set():
                deadline = self.start_ns + k * period
                wait = deadline - time.monotonic_ns()
                if wait > 0:
                    time.sleep(wait * 1e-9)  # more precise here than Event.wait
                    if self._stopping.is_set():
                        break
                elif -wait > self.max_lag * period:
                    behind = -wait // period
                    k += behind
                    if self.on_skip is not None:
                        self.on_skip(behind)
                try:
                    self.tick(k)
                except Exception as error:
                    if self.on_error is None:
                        raise
                    self.on_error(error)  # the owner reports it; the loop goes on
                k += 1
        except BaseException as error:  # kept for the owner; the thread must not die silently
            self.error = error
