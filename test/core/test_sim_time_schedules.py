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


def _cell(members: int, ready=None):
    """A lockstep SharedClock of ``members`` arms, each tick logged as (arm, k)."""
    from scara_runtime.sim_time import SharedClock

    ticks, waits = [], []
    clock = SimulationClock(MS, None, real_time_factor=0.0, lockstep=True,
                            lockstep_timeout_ns=1_000 * MS)
    ready = ready or [True] * members
    shared = SharedClock(clock, [lambda k, i=i: ticks.append((i, k)) for i in range(members)],
                         [lambda i=i: ready[i] for i in range(members)],
                         [lambda s, i=i: waits.append(i) for i in range(members)])
    arms = [shared.member(i) for i in range(members)]
    clock.start(0)
    return clock, arms, ticks, waits


def test_a_cells_clock_steps_every_arm_and_waits_for_every_answer():
    clock, arms, ticks, waits = _cell(3)
    clock.run_due(0)
    assert ticks == []  # every arm starts paused: the cell runs once all are active
    for arm in arms[:2]:
        arm.resume()
    clock.run_due(1)
    assert ticks == []
    arms[2].resume()
    clock.run_due(2)
    assert ticks == [(0, 0), (1, 0), (2, 0)]  # one tick: every arm, in order
    arms[0].answered()
    arms[2].answered()
    arms[0].answered()  # an arm answering twice is still one arm
    clock.run_due(3)
    assert len(ticks) == 3  # arm 1 has not answered
    clock.run_due(1_000 * MS + 2)
    assert waits == [1]  # the one the cell waits for says so
    arms[1].answered()
    clock.run_due(1_000 * MS + 3)
    assert ticks[3:] == [(0, 1), (1, 1), (2, 1)]
    assert arms[1].stamp_ns(1) == MS and arms[2].now_ns == MS  # one time for all


def test_an_excused_arm_is_not_waited_for_and_one_arms_pause_pauses_the_cell():
    clock, arms, ticks, _ = _cell(2)
    for arm in arms:
        arm.resume()
    clock.run_due(0)
    arms[0].answered()
    arms[1].excuse()  # its controller is gone: the cell goes on without it
    clock.run_due(1)
    arms[0].answered()
    clock.run_due(2)
    assert [k for i, k in ticks if i == 0] == [0, 1, 2]
    arms[1].welcome()  # one is back: its answer to this tick is waited for
    arms[0].answered()
    clock.run_due(3)
    assert len(ticks) == 6
    arms[1].answered()
    clock.run_due(4)
    arms[0].answered()
    clock.run_due(5)
    assert len(ticks) == 8  # tick 3 ran; tick 4 waits for arm 1
    arms[1].pause()
    arms[1].answered()
    clock.run_due(5)
    assert len(ticks) == 8  # arm 1 paused: the cell is
    arms[0].resume()  # another arm's resume does not undo it
    clock.run_due(6)
    assert len(ticks) == 8
    arms[1].resume()
    clock.run_due(7)
    assert len(ticks) == 10


def test_a_cells_tick_zero_waits_for_every_arms_controller():
    ready = [True, False]
    clock, arms, ticks, waits = _cell(2, ready)
    for arm in arms:
        arm.resume()
    clock.run_due(1_000 * MS)
    assert ticks == [] and waits == [1]  # only the arm not ready says it waits
    ready[1] = True
    clock.run_due(1_000 * MS + 1)
    assert len(ticks) == 2


def test_a_timer_like_schedule_skips_what_a_jump_ahead_left_behind_and_says_nothing():
    # max_lag=1 on the ROS clock (a /tf or a watchdog, not a stream): the clock 5.5
    # periods on starts the grid again at the next stamp, 6 ms, instead of five late ticks
    now, ticks = [0], []
    schedule = ClockedSchedule(MS, ticks.append, lambda: now[0], max_lag=1)
    schedule.start()
    schedule.run_due(0)
    now[0] = 5 * MS + MS // 2
    schedule.run_due(0)
    assert ticks == [0]
    now[0] = 6 * MS
    schedule.run_due(0)
    assert ticks == [0, 0] and schedule.stamp_ns(0) == 6 * MS


def test_a_new_period_starts_the_grid_again_at_the_clocks_next_multiple_of_it():
    now, ticks = [0], []
    schedule = ClockedSchedule(MS, ticks.append, lambda: now[0])
    schedule.start()
    schedule.run_due(0)
    now[0] = 7 * MS
    schedule.run_due(0)
    assert ticks == list(range(8))
    schedule.set_period(5 * MS)
    schedule.run_due(0)  # the next multiple of 5 ms after 7 ms: 10 ms, not yet
    assert len(ticks) == 8
    now[0] = 10 * MS
    schedule.run_due(0)
    assert ticks[8:] == [0] and schedule.stamp_ns(0) == 10 * MS
    with pytest.raises(ValueError, match='must be positive'):
        schedule.set_period(-1)
