"""The fixed-rate schedule, driven with invented clock readings (no sleeping, no timing)."""
import pytest
from scara_runtime.fixed_rate import FixedRate

MS = 1_000_000


def schedule(**kwargs):
    seen = []
    rate = FixedRate(MS, seen.append, **kwargs)
    rate.start(start_ns=0)
    return rate, seen


def test_ticks_run_at_their_deadlines_in_order():
    rate, seen = schedule()
    assert rate.next_deadline() == 0
    assert rate.run_due(0) == 1 and seen == [0]
    assert rate.run_due(MS - 1) == 0  # not yet
    assert rate.next_deadline() == MS
    rate.run_due(MS)
    assert seen == [0, 1] and rate.next_deadline() == 2 * MS


def test_late_ticks_are_all_run_catching_up():
    rate, seen = schedule()
    rate.run_due(int(5.5 * MS))
    assert seen == [0, 1, 2, 3, 4, 5]  # every stamp of the stream, none lost


def test_a_stall_beyond_max_lag_is_skipped_and_reported():
    skipped = []
    rate, seen = schedule(on_skip=skipped.append, max_lag=10)
    rate.run_due(0)
    rate.run_due(200 * MS)
    assert skipped == [199] and seen == [0, 200]


def test_an_error_in_a_tick_goes_to_on_error_and_the_schedule_goes_on():
    errors = []

    def tick(k):
        if k == 1:
            raise RuntimeError('boom')

    rate = FixedRate(MS, tick, on_error=errors.append)
    rate.start(start_ns=0)
    assert rate.run_due(3 * MS) == 4
    assert len(errors) == 1 and str(errors[0]) == 'boom'


def test_without_on_error_the_error_propagates():
    rate = FixedRate(MS, lambda k: 1 / 0)
    rate.start(start_ns=0)
    with pytest.raises(ZeroDivisionError):
        rate.run_due(0)


def test_default_start_puts_stamps_on_the_wall_clock_grid():
    a, b = FixedRate(MS, lambda k: None), FixedRate(MS, lambda k: None, lead_ns=MS // 2)
    a.start()
    b.start()
    assert a.stamp_ns(0) % MS == 0 and b.stamp_ns(0) % MS == 0
    assert a.stamp_ns(7) - a.stamp_ns(0) == 7 * MS
    # the leading schedule is due half a period before its stamps
    assert (b.stamp_ns(0) - b.next_deadline()) - (a.stamp_ns(0) - a.next_deadline()) \
        == pytest.approx(MS // 2, abs=50_000)


def test_nothing_runs_before_start():
    rate = FixedRate(MS, lambda k: None)
    assert rate.next_deadline() is None and rate.run_due(10 ** 12) == 0


def test_a_non_positive_period_is_refused():
    with pytest.raises(ValueError):
        FixedRate(0, lambda k: None)


class SlewedClock:
    """A wall clock running ``rate`` times as fast as the monotonic one (a slewing NTP),
    plus any step set in ``step``."""

    def __init__(self, rate: float) -> None:
        self.rate, self.step, self.mono = rate, 0, 0
        self.origin = 1_800_000_000 * 10**9

    def __call__(self) -> int:
        return self.origin + int(self.mono * self.rate) + self.step


def test_on_the_wall_grid_ticks_follow_a_slewed_wall_clock():
    """The wall clock 0.5 % fast (5 ms a second): over 20 s of monotonic time the ticks
    come as the wall clock reaches each stamp, 20.1 s of stamps, never more than a period
    behind it; a plain monotonic schedule would be 100 ms behind by then."""
    import time as clock
    wall = SlewedClock(1.005)
    ran = []
    rate = FixedRate(MS, ran.append, wall_clock=wall)
    real = clock.monotonic_ns
    try:
        clock.monotonic_ns = lambda: wall.mono  # start() reads the monotonic clock
        rate.start()
    finally:
        clock.monotonic_ns = real
    for now in range(0, 20_000 * MS, MS // 4):
        wall.mono = now
        rate.run_due(now)
        assert 0 <= wall() - rate.stamp_ns(rate.k) + MS <= MS + MS // 4 + 10, now
    assert rate.k == pytest.approx(20_100, abs=2)
    assert ran == list(range(rate.k))  # every stamp, none skipped


def test_a_step_of_the_wall_clock_moves_the_stamps_not_the_deadlines():
    import time as clock
    wall = SlewedClock(1.0)
    rate = FixedRate(MS, lambda k: None, wall_clock=wall)
    real = clock.monotonic_ns
    try:
        clock.monotonic_ns = lambda: 0
        rate.start()
    finally:
        clock.monotonic_ns = real
    wall.mono = 10 * MS
    rate.run_due(10 * MS)
    before = rate.stamp_ns(rate.k)
    wall.step = -3600 * 10**9  # set back an hour
    wall.mono = 11 * MS
    assert rate.run_due(11 * MS) == 1  # still due by the monotonic clock: no hour's wait
    assert rate.stamp_ns(rate.k) == before + MS - 3600 * 10**9  # the stamps went with it


def test_a_timer_like_schedule_runs_one_tick_after_a_stall():
    # max_lag=1 is an rcl timer's rule: the periods missed in a stall are not run late;
    # the tick due now runs once (at 5.5 ms: the stamp of 5 ms), then the grid goes on
    rate, seen = schedule(max_lag=1)
    rate.run_due(0)
    rate.run_due(int(5.5 * MS))
    assert seen == [0, 5] and rate.next_deadline() == 6 * MS


def test_a_new_period_starts_the_grid_again_on_the_wall_clock():
    wall = [1_000 * MS + 300_000]  # 1000.3 ms on the wall clock
    rate = FixedRate(MS, lambda k: None, wall_clock=lambda: wall[0])
    rate.start()
    rate.k = 7
    rate.set_period(5 * MS)
    # tick 0 again, on the next multiple of 5 ms: 1005 ms, 4.7 ms from now
    assert rate.period_ns == 5 * MS and rate.k == 0
    assert rate.stamp_ns(0) == 1_005 * MS
    with pytest.raises(ValueError, match='must be positive'):
        rate.set_period(0)
