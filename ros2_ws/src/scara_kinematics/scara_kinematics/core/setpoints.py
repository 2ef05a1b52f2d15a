"""Setpoints aligned in time with the joint state they are compared with.

A controller that uses the newest setpoint instead of the one at the joint
state's stamp tracks a 0.5 Hz sine with ~6e-3 RMS error from one DDS hop of
delay (DESIGN §4). ``SetpointBuffer`` keeps the recent setpoints by stamp and
answers the setpoint at any time t: the newest one stamped at or before t,
carried to t by its own velocity and acceleration (q + qd dt + qdd dt^2 / 2),
so a 1 kHz stream is matched to the microsecond.
No rclpy import here.
"""
from __future__ import annotations

import collections
from typing import NamedTuple

import numpy as np


class Setpoint(NamedTuple):
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


class SetpointBuffer:
    """The last ``capacity`` setpoints, stamps in integer nanoseconds."""

    def __init__(self, capacity: int = 256) -> None:
        self._items: collections.deque = collections.deque(maxlen=capacity)

    def __len__(self) -> int:
        return len(self._items)

    def clear(self) -> None:
        self._items.clear()

    def add(self, stamp_ns: int, position, velocity, acceleration) -> None:
        """Store a setpoint; one stamped before the newest starts a new stream (e.g. a
        restarted generator with another clock), so the buffer is cleared first."""
        if self._items and stamp_ns < self._items[-1][0]:
            self._items.clear()
        self._items.append((stamp_ns, Setpoint(position, velocity, acceleration)))

    def newest_stamp(self) -> int | None:
        return self._items[-1][0] if self._items else None

    def at(self, stamp_ns: int) -> tuple[Setpoint, float] | None:
        """(setpoint at ``stamp_ns``, |time carried| in s), or None when empty.

        The newest setpoint stamped at or before ``stamp_ns`` is carried forward;
        when all are later, the oldest is carried back.
        """
        if not self._items:
            return None
        chosen = self._items[0]
        for item in reversed(self._items):  # the match is almost always the newest
            if item[0] <= stamp_ns:
                chosen = item
                break
        dt = (stamp_ns - chosen[0]) * 1e-9
        p, v, a = chosen[1]
        if dt == 0.0:
            return chosen[1], 0.0
        return Setpoint(p + v * dt + a * (0.5 * dt * dt), v + a * dt, a), abs(dt)
