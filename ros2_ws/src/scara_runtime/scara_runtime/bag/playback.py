"""The player's schedule, without ROS: which bag time it is, and when a bag time is due.

Bag time (the messages' log times) maps onto the monotonic clock at ``rate``, from an
anchor (a monotonic instant and the bag time then) that every change re-anchors:
pause, resume, a new rate, a seek. So a message is due at
anchor_wall + (log_time - anchor_bag) / rate, and a pause does not lose its place.
Selection: which topics play, as ``ros2 bag play`` chooses them (``--topics``,
``--exclude-topics``, ``--regex``, ``--exclude-regex``); the QoS a topic is offered
with, from what its publishers offered when recorded (rosbag2's fallback when they
differed). Times in integer nanoseconds.
"""
from __future__ import annotations

import re


class Playback:
    """Bag time against the monotonic clock, at ``rate``, pausable."""

    def __init__(self, start_bag_ns: int, now_ns: int, rate: float = 1.0,
                 paused: bool = False) -> None:
        if not rate > 0.0:
            raise ValueError(f'rate {rate}: expected a positive number')
        self.rate = rate
        self.paused = paused
        self._anchor = (now_ns, start_bag_ns)

    def bag_ns(self, now_ns: int) -> int:
        wall, bag = self._anchor
        return bag if self.paused else bag + int((now_ns - wall) * self.rate)

    def due_ns(self, bag_ns: int) -> int | None:
        """The monotonic instant ``bag_ns`` is due (None while paused)."""
        if self.paused:
            return None
        wall, bag = self._anchor
        return wall + int((bag_ns - bag) / self.rate)

    def set_rate(self, rate: float, now_ns: int) -> None:
        if not rate > 0.0:
            raise ValueError(f'rate {rate}: expected a positive number')
        self._anchor = (now_ns, self.bag_ns(now_ns))
        self.rate = rate

    def pause(self, now_ns: int) -> None:
        self._anchor = (now_ns, self.bag_ns(now_ns))
        self.paused = True

    def resume(self, now_ns: int) -> None:
        self._anchor = (now_ns, self.bag_ns(now_ns))
        self.paused = False

    def seek(self, bag_ns: int, now_ns: int) -> None:
        self._anchor = (now_ns, bag_ns)


def selected(topics, only=(), exclude=(), regex: str | None = None,
             exclude_regex: str | None = None) -> list[str]:
    """The topics that play, in ``topics``' order: those of ``only`` and those matching
    ``regex`` (every topic when neither is given), less ``exclude`` and those matching
    ``exclude_regex``."""
    include = re.compile(regex) if regex else None
    drop = re.compile(exclude_regex) if exclude_regex else None
    out = []
    for topic in topics:
        wanted = (not only and include is None) or topic in only or (
            include is not None and include.search(topic) is not None)
        if wanted and topic not in exclude and not (drop and drop.search(topic)):
            out.append(topic)
    return out


def playback_qos(offered: list[dict]) -> tuple[dict, str | None]:
    """The QoS to offer a topic with, from the profiles its publishers offered when it was
    recorded: reliable only when all were, transient-local only when all were (rosbag2's
    fallback), keep-last of the deepest depth (at least 1); and a warning when they
    differed (None when they agree)."""
    if not offered:
        return {'reliability': 'reliable', 'durability': 'volatile', 'depth': 10}, None
    reliable = all(p['reliability'] == 'reliable' for p in offered)
    latched = all(p['durability'] == 'transient_local' for p in offered)
    mixed = len({(p['reliability'], p['durability']) for p in offered}) > 1
    qos = {'reliability': 'reliable' if reliable else 'best_effort',
           'durability': 'transient_local' if latched else 'volatile',
           'depth': max(1, max(int(p['depth']) for p in offered))}
    warning = (f'its {len(offered)} publishers offered different QoS when it was recorded: '
               f'playing it {qos["reliability"]}, {qos["durability"]}') if mixed else None
    return qos, warning
