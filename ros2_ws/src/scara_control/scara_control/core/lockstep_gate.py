"""The controller's lockstep gate: a joint state is answered only once the setpoint of its
stamp is in, so that a late reference cannot change a lockstep run. No rclpy import here.

The gate holds the one joint state that waits (the simulator in lockstep sends the next
only once it is answered). It counts its waits on an injected steady clock (wall time: a
paused simulation's time does not pass while it waits), and decides when to give up:
while a reference publisher is on the graph it waits ``START_WAIT_NS`` (a reference process
stalled by a busy machine then only slows the run); once none is left it waits the
watchdog's timeout, then the state is answered without its setpoint, and so are the next
ones until a setpoint comes again.
"""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

#: How long (ns of wall time) a held state waits while a reference publisher is there.
START_WAIT_NS = 5_000_000_000
#: A wait longer than this (ns) is said (throttled by the node).
SAY_AFTER_NS = 1_000_000_000


@dataclasses.dataclass(frozen=True)
class Held:
    """A joint state waiting for its setpoint, since ``since_ns`` of the steady clock."""

    stamp_ns: int
    q: np.ndarray
    qd: np.ndarray
    since_ns: int


@dataclasses.dataclass(frozen=True)
class Overdue:
    """What a look at a held state decided: ``release`` (answer it now, without its
    setpoint) or not, and what to say (``key`` for the throttled log)."""

    release: Held | None
    message: str
    key: str


class LockstepGate:
    """Holds a joint state until its setpoint is in; ``now_ns``: the steady clock, in ns."""

    def __init__(self, now_ns: Callable[[], int]) -> None:
        self._now_ns = now_ns
        self.held: Held | None = None
        self.reference_due = True  # False after a release: answered at once until a setpoint

    def admit(self, stamp_ns: int, q: np.ndarray, qd: np.ndarray, has_setpoint: bool) -> bool:
        """True: answer this joint state now; False: it is held until its setpoint comes. A
        state repeated while it waits (the simulator publishes it again) keeps its wait."""
        if has_setpoint or not self.reference_due:
            return True
        if self.held is None or self.held.stamp_ns != stamp_ns:
            self.held = Held(stamp_ns, q, qd, self._now_ns())
        return False

    def setpoint_came(self) -> None:
        """A setpoint arrived: the reference is due again."""
        self.reference_due = True

    def release(self) -> Held | None:
        """The held state, to be answered (None when nothing waits)."""
        held, self.held = self.held, None
        return held

    def forget(self) -> None:
        self.held = None

    def look(self, started: bool, publishers: int, timeout_ns: int) -> Overdue | None:
        """Decide on the held state: ``started`` (a setpoint was ever received),
        ``publishers`` of the reference on the graph, ``timeout_ns`` the watchdog's."""
        if self.held is None:
            return None
        waited = self._now_ns() - self.held.since_ns
        gone = started and publishers == 0
        if waited > (timeout_ns if gone else START_WAIT_NS):
            self.reference_due = False
            return Overdue(self.release(), f'lockstep: no setpoint for {waited * 1e-6:.0f} ms '
                           'of wall time: answering without one until the reference is back',
                           'lockstep')
        if waited > SAY_AFTER_NS:
            return Overdue(None, f'lockstep: waiting {waited * 1e-9:.1f} s of wall time for '
                           f'the setpoint of t = {self.held.stamp_ns * 1e-9:.3f} s '
                           f'({publishers} reference publisher(s))', 'lockstep-wait')
        return None
