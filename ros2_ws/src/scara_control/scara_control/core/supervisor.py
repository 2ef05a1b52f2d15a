"""What the computed-torque controller decides, without ROS: setpoints, trajectories, safety.

``ControllerSupervisor`` answers each joint state with one ``ControlStep``:
- tracking: the computed-torque law (core.control_law) with the setpoint *at the
  joint state's stamp*, from a loaded trajectory if there is one, else from the
  reference stream (core.setpoints);
- safe: the watchdog's output (``safe_mode``: gravity g(q), or zero) when the joint
  state is older than ``timeout``, the setpoint is missing or older than
  ``timeout``, a joint state is not finite, or no joint state came for ``timeout``
  (``watchdog``). Tracking resumes by itself with the next good pair.
A trajectory replaces the one before and, while loaded, takes precedence over
the reference; it starts from the setpoint in force (or the last joint state)
and holds its last point after its end; ``cancel_trajectory`` drops it.
Every time is in integer nanoseconds: ``stamp`` on the ROS clock of the
messages, ``monotonic`` on the clock the node's timeouts count on (the process's
monotonic clock, or the ROS clock under simulated time). No rclpy import here.
"""
from __future__ import annotations

import dataclasses
from typing import Any, Mapping, NamedTuple

import numpy as np
from scara_description.core.description import RobotDescription
from scara_kinematics.core.setpoints import Setpoint, SetpointBuffer
from scara_runtime.messages.checks import bounded, choice, float_array

from .control_law import SAFE_MODES, ComputedTorqueLaw, ControlOutput
from .trajectory import JointTrajectorySpline, TrajectoryError

_ZERO = np.zeros(4)
_ZERO.setflags(write=False)


@dataclasses.dataclass(frozen=True)
class ControllerSettings:
    """The controller's live settings: gains per joint, watchdog timeout (s) and mode."""

    kp: np.ndarray  # 1/s^2
    kd: np.ndarray  # 1/s
    timeout: float
    safe_mode: str

    NAMES = ('gains.kp', 'gains.kd', 'watchdog.timeout', 'watchdog.safe_mode')
    TIMEOUT_RANGE = (1e-3, 3600.0)

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'ControllerSettings':
        """Validated settings from parameter values; InputError (a ValueError) names the bad
        one."""
        return cls(np.array(float_array('gains.kp', values['gains.kp'], minimum=0.0)),
                   np.array(float_array('gains.kd', values['gains.kd'], minimum=0.0)),
                   bounded('watchdog.timeout', values['watchdog.timeout'],
                           *cls.TIMEOUT_RANGE),
                   choice('watchdog.safe_mode', values['watchdog.safe_mode'], SAFE_MODES))

    @property
    def timeout_ns(self) -> int:
        return int(self.timeout * 1e9)


class ControlStep(NamedTuple):
    """The controller's answer to one joint state (or to a silence of the joint states)."""

    stamp_ns: int
    effort: np.ndarray  # commanded, joint order
    setpoint: Setpoint  # tracked; in safe mode the position held, at rest
    output: ControlOutput | None  # the law's terms while tracking, None when safe
    #: why the output is safe; on the step that resumes tracking, why it had been safe
    reason: str | None
    #: what the step changed: 'safe' (entered safe output), 'tracking' (left it), or None
    transition: str | None

    @property
    def tracking(self) -> bool:
        return self.output is not None


class ControllerSupervisor:
    """The control law with its setpoint sources and its watchdog (one per controller)."""

    def __init__(self, law: ComputedTorqueLaw, description: RobotDescription,
                 settings: ControllerSettings) -> None:
        self.law = law
        self.description = description
        self.setpoints = SetpointBuffer()
        self.trajectory: tuple[JointTrajectorySpline, int] | None = None  # (spline, start)
        self.last_q: np.ndarray | None = None
        self.last_qd: np.ndarray | None = None
        self.last_stamp_ns: int | None = None
        self.last_state_monotonic: int | None = None
        self.safe_reason: str | None = 'waiting for a setpoint'
        #: inactive (lifecycle): hold where the arm is, whatever the setpoint sources say
        self.inactive = False
        #: after an activation: (tolerance, held q) until the reference comes within
        #: tolerance of the held position or a trajectory arrives
        self.awaiting: tuple[np.ndarray, np.ndarray] | None = None
        self.apply(settings)

    def apply(self, settings: ControllerSettings) -> None:
        """New settings, in force from the next step."""
        self.settings = settings
        self.law.set_gains(settings.kp, settings.kd)

    # -- setpoint sources -----------------------------------------------------------------

    def add_setpoint(self, stamp_ns: int, q, qd, qdd) -> None:
        self.setpoints.add(stamp_ns, q, qd, qdd)

    def reference_broken(self) -> None:
        """The reference stream sent something non-finite: no setpoint until it is good."""
        self.setpoints.clear()

    def load_trajectory(self, times, points, start_ns: int, now_ns: int
                        ) -> JointTrajectorySpline:
        """Load a trajectory (replacing any other): ``points`` are (positions, velocities |
        None, accelerations | None) in joint order at ``times`` (s from ``start_ns``; 0:
        now). TrajectoryError says why one is refused (the previous one then goes on)."""
        positions = np.array([p[0] for p in points])
        outside = self.description.limits.first_violation(positions)
        if outside is not None:
            raise TrajectoryError(outside)
        for column, what in ((1, 'velocities'), (2, 'accelerations')):
            given = [p[column] is not None for p in points]
            if any(given) and not all(given):
                raise TrajectoryError(f'{what} given for some points only')
        self.awaiting = None
        velocities = None if points[0][1] is None else np.array([p[1] for p in points])
        accelerations = None if points[0][2] is None else np.array([p[2] for p in points])
        current = self.setpoint_at(now_ns)
        if current is None:
            q = self.last_q if self.last_q is not None else self.description.initial_positions
            current = Setpoint(q, _ZERO, _ZERO)
        spline = JointTrajectorySpline(times, positions, velocities, accelerations,
                                       start=current)
        self.trajectory = (spline, start_ns or now_ns)
        return spline

    def hold(self, q, now_ns: int) -> None:
        """Hold ``q`` at rest from now on (a one-point trajectory), e.g. where a goal was
        cancelled or aborted."""
        q = np.array(q, dtype=float)
        self.trajectory = (JointTrajectorySpline([0.0], [q]), now_ns)

    def cancel_trajectory(self) -> bool:
        """Back to the reference; True if a trajectory was loaded. Not while holding after
        an activation, or while inactive: that hold is not a trajectory to cancel."""
        if self.awaiting is not None or self.inactive:
            return False
        loaded = self.trajectory is not None
        self.trajectory = None
        return loaded

    def setpoint_at(self, stamp_ns: int) -> Setpoint | None:
        """The setpoint at ``stamp_ns``, or None when there is no fresh one."""
        if self.trajectory is not None:
            spline, start = self.trajectory
            return Setpoint(*spline.sample((stamp_ns - start) * 1e-9))
        found = self.setpoints.at(stamp_ns)
        if found is None or found[1] > self.settings.timeout:
            return None
        return found[0]

    def has_setpoint_for(self, stamp_ns: int) -> bool:
        """Whether the setpoint of ``stamp_ns`` is in: a trajectory is loaded, or the
        reference stream has reached that stamp (lockstep answers only then)."""
        newest = self.setpoints.newest_stamp()
        streamed = newest is not None and newest >= stamp_ns
        # (holding after an activation, the reference decides when the hold ends)
        return streamed or (self.trajectory is not None and self.awaiting is None)

    # -- lifecycle ------------------------------------------------------------------------

    def deactivate(self, now_ns: int) -> None:
        """Inactive: hold the last measured position at rest, gravity compensated (the law
        on a one-point setpoint), or the first position measured from now on."""
        self.inactive = True
        self.awaiting = None
        self.trajectory = None
        if self.last_q is not None:
            self.hold(self.last_q, now_ns)

    def activate(self, tolerance, now_ns: int) -> None:
        """Active: start from where the arm is, holding it until the reference comes within
        ``tolerance`` (per joint) of it or a trajectory arrives. With no position measured
        yet there is nothing to hold: the setpoint sources are followed at once."""
        self.inactive = False
        self.trajectory = None
        if self.last_q is not None:
            held = np.array(self.last_q, dtype=float)
            self.hold(held, now_ns)
            self.awaiting = (np.array(tolerance, dtype=float), held)

    def forget(self) -> None:
        """Cleaned up (lifecycle): no position, setpoint or trajectory kept; inactive."""
        self.inactive, self.awaiting, self.trajectory = True, None, None
        self.setpoints.clear()
        self.last_q = self.last_qd = self.last_stamp_ns = self.last_state_monotonic = None

    def reference_reached(self, stamp_ns: int) -> bool:
        """After an activation: whether the reference at ``stamp_ns`` is within tolerance of
        the held position, every joint; if so the hold ends and the reference is tracked."""
        if self.awaiting is None:
            return False
        found = self.setpoints.at(stamp_ns)
        if found is None or found[1] > self.settings.timeout:
            return False
        tolerance, held = self.awaiting
        if np.any(np.abs(found[0].position - held) > tolerance):
            return False
        self.awaiting = None
        self.trajectory = None
        return True

    # -- steps ----------------------------------------------------------------------------

    def on_state(self, stamp_ns: int, q, qd, now_ns: int, monotonic_ns: int) -> ControlStep:
        """The answer to a good joint state (q, qd) stamped ``stamp_ns``."""
        self.last_q, self.last_qd, self.last_stamp_ns = q, qd, stamp_ns
        self.last_state_monotonic = monotonic_ns
        if self.inactive and self.trajectory is None:  # the first position seen: held
            self.hold(q, stamp_ns)
        age = (now_ns - stamp_ns) * 1e-9
        if age > self.settings.timeout:
            return self._safe(stamp_ns, q, f'joint state is {age * 1e3:.1f} ms old')
        setpoint = self.setpoint_at(stamp_ns)
        if setpoint is None:
            return self._safe(stamp_ns, q, self._no_setpoint(stamp_ns))
        out = self.law.compute(q, qd, *setpoint)
        ended, self.safe_reason = self.safe_reason, None
        return ControlStep(stamp_ns, out.commanded, setpoint, out, ended,
                           None if ended is None else 'tracking')

    def _no_setpoint(self, stamp_ns: int) -> str:
        """Why no setpoint matches the state stamped ``stamp_ns``."""
        newest = self.setpoints.newest_stamp()
        if newest is None:
            return 'no setpoint received yet'
        if newest < stamp_ns:
            return f'setpoint is {(stamp_ns - newest) * 1e-6:.1f} ms old'
        # newer ones came, none near this stamp: the reference skipped ahead (a stall)
        return (f'no setpoint within {self.settings.timeout * 1e3:.0f} ms of the joint '
                'state (a gap in the setpoint stream)')

    def on_nonfinite_state(self, stamp_ns: int, error: str) -> ControlStep:
        """The answer to a joint state holding NaN or inf: safe, at the last good q."""
        return self._safe(stamp_ns, self.last_q, f'non-finite joint state: {error}')

    def watchdog(self, now_ns: int, monotonic_ns: int) -> ControlStep | None:
        """Safe output when no joint state came for ``timeout``; None otherwise (or before
        the first joint state: nothing to hold yet)."""
        if self.last_state_monotonic is None:
            return None
        silence = (monotonic_ns - self.last_state_monotonic) * 1e-9
        if silence <= self.settings.timeout:
            return None
        return self._safe(now_ns, self.last_q, f'no joint state for {silence * 1e3:.0f} ms')

    def clock_jumped_back(self, jump_ns: int) -> None:
        """The clock went back by ``-jump_ns`` (a simulation restarted, a second /clock):
        every setpoint and the watchdog's memory belong to the old time. Safe output
        follows until a fresh joint state and setpoint pair arrives."""
        self.setpoints.clear()
        self.last_state_monotonic = None
        self.last_stamp_ns = None
        self.safe_reason = f'the clock jumped back by {-jump_ns * 1e-9:.3f} s'

    def _safe(self, stamp_ns: int, q, reason: str) -> ControlStep:
        transition = 'safe' if self.safe_reason is None else None
        self.safe_reason = reason
        held = q if q is not None else self.description.initial_positions
        effort = self.law.safe_effort(q, self.settings.safe_mode)
        return ControlStep(stamp_ns, effort, Setpoint(held, _ZERO, _ZERO), None, reason,
                           transition)
