"""The fixed-rate loop: every tick index once, in order; a stall is skipped and reported.

Behaviour only: no assertion on timing (machines are shared and noisy).
"""
import threading
import time

from scara_dynamics.rate_loop import FixedRateLoop


def test_ticks_come_in_order_without_gaps():
    seen = []
    loop = FixedRateLoop(1_000_000, seen.append)
    loop.start()
    time.sleep(0.2)
    loop.stop()
    assert len(seen) > 20
    assert seen == list(range(len(seen)))
    assert loop.error is None


def test_a_stall_longer_than_max_lag_is_skipped_and_reported():
    seen, skipped = [], []
    stalled = threading.Event()

    def tick(k):
        seen.append(k)
        if k == 3 and not stalled.is_set():
            stalled.set()
            time.sleep(0.1)  # 100 periods of 1 ms, max_lag 10

    loop = FixedRateLoop(1_000_000, tick, skipped.append, max_lag=10)
    loop.start()
    time.sleep(0.3)
    loop.stop()
    assert skipped and skipped[0] >= 10
    jump = seen.index(4 + skipped[0])  # the indices resume after the skipped ones
    assert seen[:4] == [0, 1, 2, 3] and jump == 4


def test_an_exception_in_a_tick_stops_the_loop_and_is_kept():
    def tick(k):
        raise RuntimeError('boom')

    loop = FixedRateLoop(1_000_000, tick)
    loop.start()
    time.sleep(0.05)
    loop.stop()
    assert isinstance(loop.error, RuntimeError)
