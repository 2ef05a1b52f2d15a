"""How late an effort command comes: a partition's backlog must not move the arm.

``effort_command`` (std_msgs/Float64MultiArray) carries no stamp, and the suite's
streams are reliable with a writer history of 100: when a cut link heals, the
controller's writer sends again what it wrote during the cut and just before it,
commands computed for a state of the arm long gone. Pairing a command with the
``controller_state`` of the same answer does not work then: the two topics are
resent independently. What does: the middleware's source timestamp of each
sample (the controller host's wall clock when it was written, kept through
retransmissions) against its receive time here. The hosts' clocks may differ by
an offset, so the floor is learnt: the smallest delay (receive - source) among the
commands accepted over the last WINDOW_NS of receive time stands for the offset
plus the link's latency. A command is late by its delay beyond that floor, and
refused when later than the limit (the simulator's ``command_timeout``). A step
of the controller host's clock (NTP) would make every command look late: after
RESYNC_NS of refusals in a row the floor is learnt again from scratch.
Times in integer nanoseconds. No rclpy import here.
"""
from __future__ import annotations

import collections

#: Receive time over which the floor is the smallest delay (1 s).
WINDOW_NS = 1_000_000_000
#: Refusals in a row for this long (receive time) mean a clock step, not a backlog.
RESYNC_NS = 1_000_000_000


class CommandAge:
    """Accepts or refuses commands by their delay beyond the learnt floor."""

    def __init__(self, limit_ns: int) -> None:
        self.limit_ns = limit_ns
        self._window: collections.deque = collections.deque()  # (received, delay), rising
        self._refusing_since: int | None = None
        self.refused = 0

    def floor_ns(self) -> int | None:
        return self._window[0][1] if self._window else None

    def late_ns(self, source_ns: int, received_ns: int) -> int:
        """How much later than the floor this command came (0 before any floor)."""
        floor = self.floor_ns()
        return 0 if floor is None else max(0, received_ns - source_ns - floor)

    def accept(self, source_ns: int, received_ns: int) -> bool:
        late = self.late_ns(source_ns, received_ns)
        if late > self.limit_ns:
            if self._refusing_since is None:
                self._refusing_since = received_ns
            if received_ns - self._refusing_since < RESYNC_NS:
                self.refused += 1
                return False
            self._window.clear()  # a clock step: learn the floor again
        self._refusing_since = None
        delay = received_ns - source_ns
        window = self._window
        while window and window[-1][1] >= delay:  # a sliding minimum: rising delays
            window.pop()
        window.append((received_ns, delay))
        while window[0][0] < received_ns - WINDOW_NS:
            window.popleft()
        return True
