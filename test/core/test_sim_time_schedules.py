"""scara_runtime.sim_time without ROS: the simulator's clock paces, waits in lockstep,
pauses and steps; a schedule on the ROS clock catches up, and restarts when the clock
jumps."""
import pytest
from scara_runtime.sim_time import ClockedSchedule, SimulationClock

MS = 1_000_000


def test_a_real_time_factor_of_two_runs_a_tick_every_half_period():
    ticks = []
    clock = SimulationClock(MS, ticks.append, real_time_factor=2.0)
    clock.start(0)
    # tick k is due at k * 1 ms / 2 of wall time: by 10 ms, ticks 0..20
    for now in range(0, 10 * MS + 1, MS // 4):
        while clock.run_due(now):
            pass
    assert ticks == list(range(21))
    assert clock.stamp_ns(20) == 20 * MS  # simulated time from the origin, 0


def test_late_ticks_slow_the_simulation_down_instead_of_skipping():
    ticks = []
    clock = SimulationClock(MS, ticks.append, real_time_factor=1.0, max_lag=100)
    clock.start(0)
    clock.run_due(0)
    while clock.run_due(5_000 * MS):  # a 5 s stall: every tick is still run, none skipped
        pass
    assert ticks == list(range(len(ticks))) and len(ticks) == 2
    # the pace starts again from the stall: tick 2 is due one period after it
    assert clock.next_deadline() == 5_000 * MS + MS


def test_lockstep_runs_one_tick_per_answer_and_warns_while_it_waits():
    ticks, waits = [], []
    clock = SimulationClock(MS, ticks.append, real_time_factor=0.0, lockstep=True,
                            lockstep_timeout_ns=1_000 * MS, on_wait=waits.append,
                            ready=lambda: True)
    clock.start(0)
    for now in range(10):
        clock.run_due(now)
    assert ticks == [0]  # tick 0 ran once the controller was ready, then it waits
    assert clock.next_deadline() == 1_000 * MS  # woken only to warn
    clock.run_due(1_000 * MS)
    assert waits == [pytest.approx(1.0)]
    for k in range(1, 6):
        clock.answered()
        clock.run_due(1_000 * MS + k)
        clock.run_due(1_000 * MS + k)
        assert ticks == list(range(k + 1))


def test_tick_zero_waits_for_a_controller():
    ticks, ready = [], [False]
    clock = SimulationClock(MS, ticks.append, real_time_factor=0.0, lockstep=True,
                            ready=lambda: ready[0])
    clock.start(0)
    clock.run_due(100 * MS)
    assert ticks == []
    ready[0] = True
    clock.run_due(101 * MS)
    assert ticks == [0]


def test_a_step_runs_exactly_n_ticks_while_paused_and_says_when():
    ticks, done = [], []
    clock = SimulationClock(MS, ticks.append, real_time_factor=1.0)
    clock.start(0)
    clock.run_due(0)
    clock.pause()
    assert clock.next_deadline() is None  # nothing to do: no wake, no spin
    clock.run_due(10 * MS)
    assert ticks == [0]
    clock.step(3, done.append)
    with pytest.raises(ValueError, match='in progress'):
        clock.step(1, done.append)
    for _ in range(10):
        clock.run_due(10 * MS)
    assert ticks == [0, 1, 2, 3] and done == [3 * MS]
    clock.resume()
    with pytest.raises(ValueError, match='pause it first'):
        clock.step(1, done.append)


def test_a_clocked_schedule_ticks_as_the_ros_clock_reaches_each_stamp_less_its_lead():
    now, ticks = [0], []
    schedule = ClockedSchedule(MS, ticks.append, lambda: now[0], lead_ns=2 * MS)
    schedule.start()
    schedule.run_due(0)
    assert ticks == [0, 1, 2] and schedule.stamp_ns(2) == 2 * MS
    assert schedule.next_deadline() is None  # time stands still: nothing due
    now[0] = 7 * MS  # the clock moved 7 ms at once: ticks 3..9 all run (no gap)
    assert schedule.next_deadline() == 0
    schedule.run_due(0)
    assert ticks == list(range(10))


def test_a_clock_that_jumps_back_restarts_the_schedule_at_the_new_time():
    now, ticks, jumps = [0], [], []
    schedule = ClockedSchedule(MS, ticks.append, lambda: now[0], on_jump=jumps.append)
    schedule.start()
    now[0] = 0
    schedule.run_due(0)
    now[0] = 5 * MS
    schedule.run_due(0)
    now[0] = 2 * MS  # another /clock, or a restarted simulation
    schedule.run_due(0)
    assert jumps == [-3 * MS]
    assert ticks[-1] == 0 and schedule.stamp_ns(0) == 2 * MS


def test_a_node_started_before_the_simulator_joins_it_at_the_present():
    now, ticks, jumps = [0], [], []
    schedule = ClockedSchedule(MS, ticks.append, lambda: now[0], on_jump=jumps.append)
    schedule.start()
    schedule.run_due(0)  # no /clock yet: ROS time reads 0
    now[0] = 50_000 * MS  # the first /clock: the simulation has run 50 s
    schedule.run_due(0)
    assert ticks == [0, 0] and schedule.stamp_ns(0) == 50_000 * MS and jumps == []
