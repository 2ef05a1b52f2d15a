"""Throttled warnings that cost next to nothing when suppressed.

rclpy's ``throttle_duration_sec`` builds a CallerId from the caller's frame on
every call, suppressed or not: at 1 kHz that was a fifth of a node's CPU. A
ThrottledLog checks a monotonic clock first, and says how many were held back.
"""
from __future__ import annotations

import time

#: Seconds between two repeats of one throttled warning (every node of the suite).
WARN_PERIOD = 2.0


class ThrottledLog:
    """At most one message per ``key`` every ``period`` seconds."""

    def __init__(self, logger, period: float = WARN_PERIOD) -> None:
        self.logger = logger
        self.period = period
        self._last: dict[str, float] = {}
        self._held: dict[str, int] = {}

    def _due(self, key: str) -> str | None:
        now = time.monotonic()
        if now - self._last.get(key, -1e18) < self.period:
            self._held[key] = self._held.get(key, 0) + 1
            return None
        self._last[key] = now
        held = self._held.pop(key, 0)
        return f' [{held} more like it in the last {self.period:g} s]' if held else ''

    def warning(self, key: str, text: str) -> None:
        suffix = self._due(key)
        if suffix is not None:
            self.logger.warning(text + suffix)

    def info(self, key: str, text: str) -> None:
        suffix = self._due(key)
        if suffix is not None:
            self.logger.info(text + suffix)

    def error(self, key: str, text: str) -> None:
        suffix = self._due(key)
        if suffix is not None:
            self.logger.error(text + suffix)
