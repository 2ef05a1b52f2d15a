"""What the joint-state simulator decides each tick, without ROS: which effort, how far to step.

``SimulatorLoop`` drives a core.simulator.JointSimulator on a tick grid
(tick k stands for stamp k; the ticks come from runtime.fixed_rate):
- mode ``dynamic``: the newest effort command, integrated over every period since
  the last tick. A command older than ``command_timeout`` is a lost stream, and
  ``command_timeout_action`` says what the drive does then: ``hold`` (the default)
  brakes the arm where the stream was lost, a stiff PD about that position with the
  arm's own inverse dynamics (gravity and friction compensated, critically damped at
  HOLD_OMEGA), like a drive's holding brake; ``zero`` applies zero effort (the quill
  drops onto its stop). Before the first command the effort is zero. After a
  stall the schedule skips ahead and the periods it skipped are integrated too
  (at most CATCH_UP_LIMIT of them), under the effort of the tick that catches up
  (the brake, a loop of the drive's own, acts at each of them): the state published
  is always the state at its stamp.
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
from scara_kinematics.core.setpoints import SetpointBuffer
from scara_runtime.messages.checks import InputError

from .simulator import JointSimulator

#: Periods integrated at most after a stall (10 s at 1 kHz, ~0.2 s of CPU).
CATCH_UP_LIMIT = 10_000
MODES = ('dynamic', 'kinematic')
TIMEOUT_ACTIONS = ('hold', 'zero')
#: The holding brake's natural frequency (rad/s), critically damped: an arm caught
#: moving at v stops within v / (HOLD_OMEGA e) of where it was (2.5e-3 at 1 m/s | rad/s),
#: and HOLD_OMEGA dt = 0.15 at 1 kHz keeps the sampled loop well inside stability.
HOLD_OMEGA = 150.0


class Tick(NamedTuple):
    """The state at one tick's stamp, and what happened on the way there (a NamedTuple:
    made every tick, ~3x cheaper than a frozen dataclass)."""

    q: np.ndarray
    qd: np.ndarray
    effort: np.ndarray  # applied (dynamic) or required (kinematic)
    skipped: int = 0  # periods beyond CATCH_UP_LIMIT that a stall cost (not simulated)
    diverged: bool = False  # a step went non-finite: the state before it was kept
    stream: str = ''  # 'lost' at the tick the command stream is found lost, 'back' when
    #                   a fresh command comes again ('' otherwise)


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
                 command_timeout_ns: int, timeout_action: str = 'hold') -> None:
        if mode not in MODES:
            raise ValueError(f'mode {mode!r}: expected {" | ".join(MODES)}')
        if timeout_action not in TIMEOUT_ACTIONS:
            raise ValueError(f'command_timeout_action {timeout_action!r}: expected '
                             f'{" | ".join(TIMEOUT_ACTIONS)}')
        self.timeout_action = timeout_action
        self.held: np.ndarray | None = None  # hold: where the brake holds the arm
        self.lost = False  # the command stream was there and is lost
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

    def hold_still(self, k: int) -> None:
        """No time passes for the arm up to tick ``k`` (a paused, inactive simulator): the
        next tick integrates one period, not the ones in between."""
        self.integrated_k = k

    def tick(self, k: int, stamp_ns: int, monotonic_ns: int) -> Tick:
        """Advance to tick ``k`` (stamp ``stamp_ns``) and return the state there."""
        if self.mode == 'kinematic':
            return self._follow(stamp_ns)
        sim = self.simulator
        command = self.command
        fresh = command is not None and monotonic_ns - command[1] <= self.command_timeout_ns
        stream = ''
        if fresh:
            if self.lost:
                self.lost, self.held, stream = False, None, 'back'
            effort = sim.set_effort(command[0])
        else:
            if command is not None and not self.lost:
                self.lost, stream = True, 'lost'
                self.held = sim.q.copy()
            effort = sim.set_effort(self._brake() if self.lost and self.timeout_action ==
                                    'hold' else np.zeros(4))
        # the brake is the drive's own loop: after a stall it acts at every period
        # integrated, as it does tick by tick (one brake effort held for 150 periods of a
        # moving arm ended 0.2 rad from where the ticks one by one end: test_simulator_loop)
        braking = not fresh and self.lost and self.timeout_action == 'hold'
        steps = k - self.integrated_k
        skipped = max(0, steps - CATCH_UP_LIMIT)
        diverged = False
        for i in range(steps - skipped):
            if braking and i:
                sim.set_effort(self._brake())
            if not sim.step(self.dt):
                diverged = True
                break
        self.integrated_k = k
        return Tick(sim.q, sim.qd, effort, skipped, diverged, stream)

    def _brake(self) -> np.ndarray:
        """The holding brake's effort: the arm's inverse dynamics of the critically damped
        pull back to the held position, its acceleration scaled down as one (every joint
        alike, so the arm stops along its path) as far as the effort limits need: a
        joint clamped alone would fling the others through the coupled inertia."""
        sim = self.simulator
        q, qd = sim.q, sim.qd
        qdd = HOLD_OMEGA ** 2 * (self.held - q) - 2.0 * HOLD_OMEGA * qd
        bias = sim.required_effort(q, qd, np.zeros(4))  # Coriolis, gravity, friction
        inertial = sim.required_effort(q, qd, qdd) - bias  # M(q) qdd
        limit = sim.effort_limit
        scale = 1.0
        for m, b, lim in zip(inertial, bias, limit):
            if abs(m) > 1e-12 and abs(m + b) > lim:
                room = (math.copysign(lim, m) - b) / m  # where this joint reaches its limit
                scale = min(scale, max(0.0, room))
        return bias + scale * inertial

    def _follow(self, stamp_ns: int) -> Tick:
        sim = self.simulator
        found = self.setpoints.at(stamp_ns)
        if found is not None and found[1] * 1e9 <= self.command_timeout_ns:
            q, qd, qdd = found[0]
        else:  # no recent setpoint: rest where it is
            q, qd, qdd = sim.q.copy(), np.zeros(4), np.zeros(4)
        sim.reset(q, qd)
        return Tick(sim.q, sim.qd, sim.required_effort(q, qd, qdd))
