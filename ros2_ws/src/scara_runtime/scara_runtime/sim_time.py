"""Simulated time: the simulator's own clock, and schedules that tick on the ROS clock.

Two schedules with the interface of runtime.fixed_rate.FixedRate (``start()``,
``next_deadline()`` in monotonic ns, ``run_due(now)``, ``stamp_ns(k)``), for the
StreamExecutor to run. Both are *event driven*: ``next_deadline()`` may be None
(nothing to do until something arrives), and the executor then waits for its
serving thread to take a message instead of sleeping to a deadline, so a node
never spins while time stands still.

- ``SimulationClock``: the simulator's time, which it publishes on /clock. Tick k
  stands for ``SIM_TIME_ORIGIN_NS + k * period`` of simulated time, whatever the
  machine, so two runs stamp alike. ``real_time_factor`` paces it against the
  monotonic clock (0: as fast as it goes; a tick that is late by more than
  ``max_lag`` periods moves the pace instead of skipping: the simulation slows
  down, it never jumps). With ``lockstep`` tick k + 1 runs only once ``answered()``
  says the controller's answer to tick k is in; while it waits, ``on_wait(seconds)``
  is called once every ``lockstep_timeout``. Tick 0 waits for ``ready()`` too (a
  controller matched), so the first joint state is not published to nobody.
  ``pause()`` / ``resume()`` stop and restart it; ``step(n, done)`` runs n ticks
  while paused (as fast as the answers come) and calls ``done(stamp_ns)`` once the
  last one is answered.
- ``SharedClock``: one SimulationClock for the simulators of a cell of arms hosted in one
  process. Its tick k runs every arm's tick, in order; in lockstep tick k + 1 waits for
  every arm's answer, but for the arms excused (whose controller is gone: a dead
  controller of one arm does not stop the others); it runs only while no arm holds it
  paused (an arm inactive, or paused by request, pauses the cell: it has one time). Each
  arm's simulator holds a ``ClockShare``, which reads as the clock itself.
- ``ClockedSchedule``: tick k of a node under ``use_sim_time`` runs once the ROS
  clock (``ros_now()``) reaches its stamp less ``lead_ns``; the first tick is the
  first stamp of the grid at or after the clock when the schedule first runs (ROS
  time reads 0 until the first /clock: a node started beside the simulator starts
  with it). Ticks the clock passed are all run (catching up: the stream has no
  gaps). A clock that jumps back, or forward by more than ``max_lag`` periods,
  restarts the schedule at the new time (``on_jump(jump_ns)``): tick 0 again, so a
  profile starts over instead of racing through the gap. So does the first clock
  of a node that started before the simulator if it is more than ``FIRST_CLOCK_LAG``
  periods ahead (a node started late joins at the present), silently. With
  ``ready``, tick 0 waits until it says so (a subscriber matched: in lockstep no
  setpoint may be published to nobody).
No rclpy import here: the ROS clock comes in as a function.
"""
from __future__ import annotations

import time
from typing import Callable

from .fixed_rate import run_tick

#: Simulated time at tick 0 (ns): a fixed origin, so that two runs stamp alike.
SIM_TIME_ORIGIN_NS = 0
#: Ticks run at most in one call of run_due: one, so that the other schedules of the
#: process (a reference two ticks ahead, on the clock this one sets) run between two
#: ticks, as they do on the wall clock; with ten, the controller carried setpoints up to
#: 8 ms and tracked 7x worse.
TICKS_PER_ROUND = 1
#: How often (ns) lockstep's tick 0 asks whether a controller is there.
READY_POLL_NS = 10_000_000
#: A node's first /clock this many periods or more ahead of its schedule restarts it there.
FIRST_CLOCK_LAG = 100


class SimulationClock:
    """Simulated time advanced tick by tick: paced, in lockstep with a controller, paused
    or stepped."""

    event_driven = True

    def __init__(self, period_ns: int, tick: Callable[[int], None], *,
                 real_time_factor: float = 1.0, lockstep: bool = False,
                 lockstep_timeout_ns: int = 1_000_000_000,
                 on_wait: Callable[[float], None] | None = None,
                 ready: Callable[[], bool] | None = None,
                 on_error: Callable[[Exception], None] | None = None,
                 max_lag: int = 100) -> None:
        if period_ns <= 0:
            raise ValueError(f'period {period_ns} ns: must be positive')
        if not real_time_factor >= 0.0:
            raise ValueError(f'real_time_factor {real_time_factor}: must be >= 0')
        self.period_ns = int(period_ns)
        self.tick = tick
        self.real_time_factor = float(real_time_factor)
        self.lockstep = lockstep
        self.lockstep_timeout_ns = int(lockstep_timeout_ns)
        self.on_wait = on_wait
        self.ready = ready
        self.on_error = on_error
        self.max_lag = max_lag
        self.k = 0  # the next tick to run
        self.paused = False
        self.awaiting = False  # lockstep: the answer to tick k - 1 is not in yet
        self._waited_since = 0
        self._warnings = 0
        self._steps = 0
        self._done: Callable[[int], None] | None = None
        self._anchor = (0, 0)  # (monotonic ns, tick) the pace counts from
        self.started = False

    def stamp_ns(self, k: int) -> int:
        """The simulated time tick ``k`` stands for (ns)."""
        return SIM_TIME_ORIGIN_NS + k * self.period_ns

    @property
    def now_ns(self) -> int:
        """Simulated time now: the stamp of the last tick run (the origin before the
        first)."""
        return self.stamp_ns(max(self.k - 1, 0))

    def start(self, start_ns: int | None = None) -> None:
        self._anchor = (time.monotonic_ns() if start_ns is None else int(start_ns), self.k)
        self.started = True
        if self.lockstep and self.ready is not None:  # tick 0 waits for a controller
            self.awaiting, self._waited_since, self._warnings = True, self._anchor[0], 0

    # -- what the simulator's node says ---------------------------------------------------

    def answered(self) -> None:
        """The controller's answer to the last tick is in (lockstep)."""
        self.awaiting = False

    def pause(self) -> None:
        self.paused = True

    def resume(self) -> None:
        self.paused = False
        self._steps, self._done = 0, None
        self._anchor = (time.monotonic_ns(), self.k)

    def step(self, steps: int, done: Callable[[int], None]) -> None:
        """Run ``steps`` ticks (>= 1) while paused; ``done(stamp_ns)`` once they are run
        (and answered, in lockstep). ValueError when not paused or already stepping."""
        if not self.paused:
            raise ValueError('the simulation is running: pause it first (set_pause true)')
        if self._done is not None:
            raise ValueError(f'a step is in progress ({self._steps} ticks to go)')
        if steps < 1:
            raise ValueError(f'steps = {steps}: expected at least 1')
        self._steps, self._done = int(steps), done

    # -- what the executor asks -----------------------------------------------------------

    def _paced_deadline(self) -> int:
        if self.real_time_factor == 0.0 or self._steps:
            return 0
        wall0, k0 = self._anchor
        return wall0 + int((self.k - k0) * self.period_ns / self.real_time_factor)

    def next_deadline(self) -> int | None:
        if not self.started:
            return None
        if self.awaiting and self.k == 0:  # is a controller there yet? (discovery: polled)
            return time.monotonic_ns() + READY_POLL_NS
        if self.awaiting:  # wake to warn, once every lockstep_timeout
            return self._waited_since + (self._warnings + 1) * self.lockstep_timeout_ns
        if self._done is not None and not self._steps:
            return 0  # the step is over: answer it
        if self.paused and not self._steps:
            return None
        return self._paced_deadline()

    def run_due(self, now_ns: int) -> int:
        """Run the ticks due at ``now_ns`` (monotonic); returns how many ran."""
        ran = 0
        while ran < TICKS_PER_ROUND:
            if self.awaiting and self.k == 0 and self.ready():
                self.awaiting = False
                self._anchor = (now_ns, 0)
            if self.awaiting:
                due = self._waited_since + (self._warnings + 1) * self.lockstep_timeout_ns
                if now_ns >= due:
                    self._warnings += 1
                    if self.on_wait is not None:
                        self.on_wait((now_ns - self._waited_since) * 1e-9)
                return ran
            if self._done is not None and not self._steps:
                done, self._done = self._done, None
                done(self.now_ns)
                return ran
            if self.paused and not self._steps:
                return ran
            due = self._paced_deadline()
            if due > now_ns:
                return ran
            if self.real_time_factor > 0.0 and not self._steps and (
                    now_ns - due > self.max_lag * self.period_ns / self.real_time_factor):
                self._anchor = (now_ns, self.k)  # slower than asked: slow down, never jump
            self._run_one(now_ns)
            ran += 1
        return ran

    def _run_one(self, now_ns: int) -> None:
        if self.lockstep:  # set first: in one process the answer comes during the tick
            self.awaiting, self._waited_since, self._warnings = True, now_ns, 0
        k = self.k
        self.k += 1
        if self._steps:
            self._steps -= 1
        run_tick(self.tick, k, self.on_error)


class SharedClock:
    """``clock`` (a SimulationClock) shared by ``len(ticks)`` members: ``ticks[i](k)`` is
    member i's tick, ``ready[i]()`` whether it may start (lockstep's tick 0: its controller
    is there), ``on_wait[i](seconds)`` what it says while the cell waits for its answer."""

    def __init__(self, clock: SimulationClock, ticks: list[Callable[[int], None]],
                 ready: list[Callable[[], bool]],
                 on_wait: list[Callable[[float], None]]) -> None:
        self.clock = clock
        self.ticks = list(ticks)
        self.waits = list(on_wait)
        self.readies = list(ready)
        self.answers: set[int] = set()
        self.excused: set[int] = set()  # not waited for (lockstep): their controller is gone
        self.holds: set[int] = set(range(len(ticks)))  # every member starts paused
        clock.tick = self._tick
        clock.ready = lambda: all(ready() for ready in self.readies)
        clock.on_wait = self._on_wait
        clock.pause()

    def member(self, i: int) -> 'ClockShare':
        return ClockShare(self, i)

    def _tick(self, k: int) -> None:
        self.answers.clear()  # (before the ticks: in one process an answer comes during one)
        for tick in self.ticks:
            tick(k)

    def _on_wait(self, seconds: float) -> None:
        """Each member the cell waits for says so: at tick 0 those not ready, then those
        whose answer is not in."""
        for i, wait in enumerate(self.waits):
            if not (self.readies[i]() if self.clock.k == 0 else i in self.answers):
                wait(seconds)

    def missing(self) -> list[int]:
        """The members whose answer to the last tick is not in (lockstep)."""
        return [i for i in range(len(self.ticks)) if i not in self.answers]

    def answered(self, i: int) -> None:
        self.answers.add(i)
        self._complete()

    def _complete(self) -> None:
        if len(self.answers | self.excused) == len(self.ticks):
            self.clock.answered()

    def excuse(self, i: int) -> None:
        """Lockstep goes on without member i's answers (until ``welcome(i)``)."""
        self.excused.add(i)
        self._complete()

    def welcome(self, i: int) -> None:
        """Member i's answers are waited for again (the answer to the last tick too)."""
        self.excused.discard(i)

    def hold(self, i: int) -> None:
        self.holds.add(i)
        self.clock.pause()

    def release(self, i: int) -> None:
        self.holds.discard(i)
        if not self.holds:
            self.clock.resume()


class ClockShare:
    """Member ``i``'s view of a SharedClock: the SimulationClock's attributes and steps,
    with its own answer and its own pause."""

    def __init__(self, shared: SharedClock, i: int) -> None:
        self._shared = shared
        self._i = i

    def __getattr__(self, name: str):
        return getattr(self._shared.clock, name)

    def stamp_ns(self, k: int) -> int:  # (each tick, each arm: not through __getattr__)
        return self._shared.clock.stamp_ns(k)

    @property
    def now_ns(self) -> int:
        return self._shared.clock.now_ns

    def answered(self) -> None:
        self._shared.answered(self._i)

    @property
    def excused(self) -> bool:
        return self._i in self._shared.excused

    def excuse(self) -> None:
        self._shared.excuse(self._i)

    def welcome(self) -> None:
        self._shared.welcome(self._i)

    def pause(self) -> None:
        self._shared.hold(self._i)

    def resume(self) -> None:
        self._shared.release(self._i)


class ClockedSchedule:
    """Calls ``tick(i)`` for i = 0, 1, ... as the ROS clock reaches each stamp of a grid
    of ``period_ns`` (less ``lead_ns``)."""

    event_driven = True

    def __init__(self, period_ns: int, tick: Callable[[int], None],
                 ros_now: Callable[[], int], lead_ns: int = 0,
                 on_jump: Callable[[int], None] | None = None,
                 on_error: Callable[[Exception], None] | None = None,
                 max_lag: int = 10_000, ready: Callable[[], bool] | None = None) -> None:
        if period_ns <= 0:
            raise ValueError(f'period {period_ns} ns: must be positive')
        self.period_ns = int(period_ns)
        self.lead_ns = int(lead_ns)
        self.tick = tick
        self.ros_now = ros_now
        self.on_jump = on_jump
        self.on_error = on_error
        self.max_lag = max_lag
        self.ready = ready
        self.first_k: int | None = None  # grid index of tick 0
        self.k = 0  # grid index of the next tick
        self.last_now: int | None = None
        self.started = False

    def start(self, start_ns: int | None = None) -> None:
        self.started = True
        self.first_k = None

    def stamp_ns(self, i: int) -> int:
        """The ROS time tick ``i`` stands for (ns)."""
        return (self.first_k + i) * self.period_ns

    def set_period(self, period_ns: int) -> None:
        """Tick every ``period_ns`` from now on: the grid starts again at the clock's
        next multiple of it (tick 0 again)."""
        if period_ns <= 0:
            raise ValueError(f'period {period_ns} ns: must be positive')
        self.period_ns = int(period_ns)
        self.first_k = None

    def _restart(self, now: int) -> None:
        self.first_k = self.k = -(-now // self.period_ns)  # the first stamp >= now

    def next_deadline(self) -> int | None:
        if not self.started:
            return None
        if self.first_k is None:
            if self.ready is not None and not self.ready():  # discovery: polled
                return time.monotonic_ns() + READY_POLL_NS
            return 0
        now = self.ros_now()
        if now < self.last_now or now + self.lead_ns >= self.k * self.period_ns:
            return 0
        return None

    def run_due(self, now_monotonic_ns: int) -> int:
        if not self.started:
            return 0
        if self.first_k is None and self.ready is not None and not self.ready():
            return 0
        now = self.ros_now()
        behind = (now + self.lead_ns - self.k * self.period_ns) // self.period_ns
        if self.first_k is None:
            self._restart(now)
        elif self.last_now == 0 and now > 0 and behind >= FIRST_CLOCK_LAG:
            self._restart(now)  # the first clock: this node started before the simulator
        elif now < self.last_now or behind > self.max_lag:
            jump = now - self.last_now
            self._restart(now)
            if self.on_jump is not None:
                self.on_jump(jump)
        self.last_now = now
        ran = 0
        while self.k * self.period_ns - self.lead_ns <= now:
            run_tick(self.tick, self.k - self.first_k, self.on_error)
            self.k += 1
            ran += 1
        return ran
