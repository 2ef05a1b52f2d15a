"""Snapshot mode and the black box: the last messages held in memory, written only when
asked. No rclpy here.

``SnapshotBuffer`` is rosbag2's snapshot cache: every message taken, the oldest let go
once the buffer holds more than ``max_bytes`` of data or spans more than ``max_duration_ns``
of log time (0: that bound is off; one must be on). The newest message of each latched
topic (offered transient-local: ``robot_description``, ``/tf_static``) is kept apart and
never let go, so every snapshot holds it, as rosbag2 keeps transient-local messages: its
log time is then the window's first (a bag that spans its window, not the hours since the
description was latched), its publish time its own.

``BlackBox`` decides when ``/diagnostics`` fires one: a status that reaches the level
(WARN or ERROR; STALE is a silence, not a level) from below, once until it falls below
again. ``Capture`` is a fired snapshot still taking the seconds after its instant.
"""
from __future__ import annotations

import collections
from dataclasses import dataclass, field

#: diagnostic_msgs/DiagnosticStatus levels by name
LEVELS = {'WARN': 1, 'ERROR': 2}
_STALE = 3


def black_box_arguments(output: str, before_s: float, after_s: float) -> list[str]:
    """A black box's bag_recorder arguments (launch.sh --black-box): snapshot mode on
    ERROR, as the node ``black_box``."""
    return [output, '--snapshot-on', 'ERROR', '--snapshot-duration', repr(float(before_s)),
            '--snapshot-after', repr(float(after_s)), '--node-name', 'black_box']


class SnapshotBuffer:
    """Messages ``(topic, data, log_time_ns, publish_time_ns, sequence)`` in order taken."""

    def __init__(self, max_bytes: int = 0, max_duration_ns: int = 0) -> None:
        if max_bytes < 0 or max_duration_ns < 0:
            raise ValueError('the bounds are bytes and nanoseconds >= 0')
        if not (max_bytes or max_duration_ns):
            raise ValueError('a snapshot buffer needs a bound: a size or a duration')
        self.max_bytes, self.max_duration_ns = int(max_bytes), int(max_duration_ns)
        self.messages: collections.deque = collections.deque()
        self.bytes = 0
        self.latched_topics: set[str] = set()
        self.latched: dict[str, tuple] = {}  # topic: its newest message

    def latch(self, topic: str) -> None:
        """``topic`` is offered transient-local: its newest message is always kept."""
        self.latched_topics.add(topic)

    def add(self, topic: str, data: bytes, log_time_ns: int,
            publish_time_ns: int | None = None, sequence: int | None = None) -> None:
        item = (topic, data, log_time_ns, publish_time_ns, sequence)
        if topic in self.latched_topics:
            self.latched[topic] = item
            return
        messages = self.messages
        messages.append(item)
        self.bytes += len(data)
        while len(messages) > 1 and (
                (self.max_bytes and self.bytes > self.max_bytes) or
                (self.max_duration_ns and
                 log_time_ns - messages[0][2] > self.max_duration_ns)):
            self.bytes -= len(messages.popleft()[1])
        if self.max_bytes and self.bytes > self.max_bytes:  # one message over the bound
            self.bytes -= len(messages.popleft()[1])

    def window(self, since_ns: int | None = None) -> list[tuple]:
        """The latched messages (log time moved to the window's first), then every message
        held (from ``since_ns`` of log time, when given), oldest first."""
        held = [m for m in self.messages if since_ns is None or m[2] >= since_ns]
        first = held[0][2] if held else None
        latched = []
        for topic, data, log_time, publish_time, sequence in self.latched.values():
            publish_time = log_time if publish_time is None else publish_time
            if first is not None and log_time < first:
                log_time = first
            latched.append((topic, data, log_time, publish_time, sequence))
        latched.sort(key=lambda m: m[2])
        return latched + held

    def clear(self) -> None:
        """Let every message go but the latched (rosbag2 empties its cache on a snapshot)."""
        self.messages.clear()
        self.bytes = 0


@dataclass
class Fired:
    """A status that reached the black box's level."""
    name: str
    level: int
    message: str
    at_ns: int  # when it was taken (the recorder's log time)


class BlackBox:
    """Which /diagnostics statuses fire a snapshot: each status ``name`` at ``level`` or
    above, coming from below (or first seen there); it fires again only after it has
    fallen below. Statuses of ``ignore`` (the recorder's own) never fire."""

    def __init__(self, level: int, ignore=()) -> None:
        if level not in LEVELS.values():
            raise ValueError(f'level {level}: expected WARN (1) or ERROR (2)')
        self.level = level
        self.ignore = set(ignore)
        self.raised: set[str] = set()

    def observe(self, statuses, at_ns: int) -> list[Fired]:
        """``statuses``: (name, level, message) of one DiagnosticArray; what fires."""
        fired = []
        for name, level, message in statuses:
            if name in self.ignore or level == _STALE:
                continue
            if level >= self.level:
                if name not in self.raised:
                    self.raised.add(name)
                    fired.append(Fired(name, int(level), message, int(at_ns)))
            else:
                self.raised.discard(name)
        return fired


@dataclass
class Capture:
    """A fired snapshot: the window before ``fired.at_ns`` (taken from the buffer at once),
    then every message until ``until_ns``; ``also`` holds what fired meanwhile."""
    fired: Fired
    until_ns: int
    messages: list = field(default_factory=list)
    also: list = field(default_factory=list)

    def add(self, item: tuple) -> None:
        self.messages.append(item)

    def due(self, now_ns: int) -> bool:
        return now_ns >= self.until_ns
