"""runtime.rate_stats on an injected clock (ms here): the rate from check to check on the
wall clock, between the period's ticks on simulated time. Expected rates are counted by
hand in each comment."""
from scara_runtime.rate_stats import ERROR, OK, RateStats

MS = 1_000_000


class Clock:
    def __init__(self) -> None:
        self.ns = 0

    def __call__(self) -> int:
        return self.ns


def run(stats: RateStats, clock: Clock, ticks_ms) -> None:
    for t in ticks_ms:
        clock.ns = t * MS
        stats.tick()


def test_the_levels_are_diagnostic_msgs_own():
    from diagnostic_msgs.msg import DiagnosticStatus
    import scara_runtime.rate_stats as levels
    assert (levels.OK, levels.WARN, levels.ERROR) == (
        DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR)


def test_a_clock_ahead_of_the_ticks_is_short_on_the_wall_clock_and_on_time_between_ticks():
    # 1 kHz ticking at 1 ... 400 ms, the check at 500 ms (the ticks due since not run yet):
    # 399 intervals after the first tick; from check to check that is 399 in 499 ms,
    # 799.6 Hz (20 % short: ERROR); between the ticks 399 in 399 ms, 1000 Hz
    for between, level, rate in ((False, ERROR, 399 / 0.499), (True, OK, 1000.0)):
        clock = Clock()
        stats = RateStats(MS, clock, between_ticks=between)
        run(stats, clock, range(1, 401))
        clock.ns = 500 * MS
        got, _, values = stats.check()
        assert got == level and abs(values['rate (Hz)'] - rate) < 1e-6, (between, values)
        # then the ticks of 401 ... 600 ms run, checked at 600: 200 in the 100 ms since the
        # check (2000 Hz, over: OK), or 200 in the 200 ms from 400 to 600 (1000 Hz)
        run(stats, clock, range(401, 601))
        got, _, values = stats.check()
        assert got == OK and abs(values['rate (Hz)'] - (1000.0 if between else 2000.0)) < 1e-6


def test_between_ticks_a_stall_is_still_short_and_no_tick_is_zero():
    clock = Clock()
    stats = RateStats(MS, clock, between_ticks=True)
    # ticks at 1 ... 200 and 700 ... 1000 ms: 199 + 1 + 300 = 500 intervals over 999 ms
    run(stats, clock, [*range(1, 201), *range(700, 1001)])
    got, said, values = stats.check()
    assert got == ERROR and abs(values['rate (Hz)'] - 500 / 0.999) < 1e-6, said
    # no tick at all in the next 500 ms: 0 Hz, ERROR
    clock.ns = 1500 * MS
    got, said, values = stats.check()
    assert got == ERROR and values['rate (Hz)'] == 0.0, said
