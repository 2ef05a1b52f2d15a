"""What the joint-state simulator decides each tick, without ROS: which effort, how far to step.

``SimulatorLoop`` drives a core.simulator.JointSimulator on a tick grid
(tick k stands for stamp k; the ticks come from runtime.fixed_rate):
- mode ``dynamic``: the newest effort command, or zero when it is older than
  ``command_timeout``, integrated over every period since the last tick. After a
  stall the schedule skips ahead and the periods it skipped are integrated too
  (at most CATCH_UP_LIMIT of them), under the effort of the tick that catches up:
  the state published is always the state at its stamp.
- mode ``kinematic``: the state is the setpoint of the tick's stamp (carried by
  its own velocity and acceleration when it came late, core.setpoints), or rest
  where the arm is when there is none within ``command_timeout``; the effort
  reported is the inverse-dynamics effort that motion needs.
Times: stamps in integer nanoseconds on the ROS clock, ``monotonic_ns`` on the
process's monotonic clock. No rclpy import here.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scara_kinematics.core.checks import InputError

from .setpoints import SetpointBuffer
from .simulator import JointSimulator

#: Periods integrated at most after a stall (10 s at 1 kHz, ~0.2 s of CPU).
CATCH_UP_LIMIT = 10_000
MODES = ('dynamic', 'kinematic')


class Tick(NamedTuple):
    """The state at one tick's stamp, and what happened on the way there (a NamedTuple:
    made every tick, ~3x cheaper than a frozen dataclass)."""

    q: np.ndarray
    qd: np.ndarray
    effort: np.ndarray  # applied (dynamic) or required (kinematic)
    skipped: int = 0  # periods beyond CATCH_UP_LIMIT that a stall cost (not simulated)
    diverged: bool = False  # a step went non-finite: the state before it was kept


class MeasurementNoise:
    """Gaussian noise on what is published, never on the simulated state: standard
    deviations per joint of position (m | rad), velocity (m/s | rad/s) and effort
    (N | N*m), from a seeded generator (the same seed, the same noise)."""

    def __init__(self, position, velocity, effort, seed: int = 0) -> None:
        self.std = [np.array(x, dtype=float) for x in (position, velocity, effort)]
        for name, std in zip(('position', 'velocity', 'effort'), self.std):
            if std.shape != (4,) or not np.isfinite(std).all() or (std < 0).any():
                raise ValueError(f'noise.{name} = {std.tolist()}: expected 4 standard '
                                 'deviations >= 0 in joint order')
        self.active = [bool(std.any()) for std in self.std]
        self.enabled = any(self.active)  # read every tick: decided once
        self.rng = np.random.default_rng(seed)

    def measure(self, tick: Tick) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, effort) of a tick as a sensor would report them."""
        values = [tick.q, tick.qd, tick.effort]
        for i, std in enumerate(self.std):
            if self.active[i]:
                values[i] = values[i] + self.rng.normal(0.0, std)
        return values[0], values[1], values[2]


class SimulatorLoop:
    """One simulated arm on a tick grid of ``period_ns``, in mode ``dynamic`` or
    ``kinematic``."""

    def __init__(self, simulator: JointSimulator, mode: str, period_ns: int,
                 command_timeout_ns: int) -> None:
        if mode not in MODES:
            raise ValueError(f'mode {mode!r}: expected {" | ".join(MODES)}')
        self.simulator = simulator
        self.mode = mode
        self.period_ns = period_ns
        self.dt = period_ns * 1e-9
        self.command_timeout_ns = command_timeout_ns
        self.command: tuple[np.ndarray, int] | None = None  # (effort, monotonic ns received)
        self.setpoints = SetpointBuffer()
        self.integrated_k = 0  # the tick the simulated state stands at

    def on_command(self, data, monotonic_ns: int) -> None:
        """An effort command (joint order); InputError when it is not 4 finite values."""
        if len(data) != 4:
            raise InputError(f'{len(data)} values, expected 4 in joint order')
        effort = np.array(data, dtype=float)
        if not all(map(math.isfinite, data)):  # a 1 kHz stream: cheaper than numpy's
            raise InputError(f'{effort.tolist()} is not finite')
        self.command = (effort, monotonic_ns)

    def add_setpoint(self, stamp_ns: int, q, qd, qdd) -> None:
        self.setpoints.add(stamp_ns, q, qd, qdd)

    def tick(self, k: int, stamp_ns: int, monotonic_ns: int) -> Tick:
        """Advance to tick ``k`` (stamp ``stamp_ns``) and return the state there."""
        if self.mode == 'kinematic':
            return self._follow(stamp_ns)
        sim = self.simulator
        command = self.command
        fresh = command is not None and monotonic_ns - command[1] <= self.command_timeout_ns
        effort = sim.set_effort(command[0] if fresh else np.zeros(4))
        steps = k - self.integrated_k
        skipped = max(0, steps - CATCH_UP_LIMIT)
        diverged = False
        for _ in range(steps - skipped):
            if not sim.step(self.dt):
                diverged = True
                break
        self.integrated_k = k
        return Tick(sim.q, sim.qd, effort, skipped, diverged)

    def _follow(self, stamp_ns: int) -> Tick:
        sim = self.simulator
        found = self.setpoints.at(stamp_ns)
        if found is not None and found[1] * 1e9 <= self.command_timeout_ns:
            q, qd, qdd = found[0]
        else:  # no recent setpoint: rest where it is
            q, qd, qdd = sim.q.copy(), np.zeros(4), np.zeros(4)
        sim.reset(q, qd)
        return Tick(sim.q, sim.qd, sim.required_effort(q, qd, qdd))
