"""The backlog rule: of joint states that wait together (the controller was stalled by a
busy machine), those older than the newest by more than ``stale_after`` are skipped, so
the answers are to the arm as it is now, not a replay of where it was. No rclpy import
here."""
from __future__ import annotations

from typing import Sequence


def fresh(stamps_ns: Sequence[int], stale_ns: int) -> list[bool]:
    """For each waiting state's stamp, whether it is answered: within ``stale_ns`` of the
    newest (the scheduler's usual jitter is answered; a stall's backlog is not)."""
    if not stamps_ns:
        return []
    newest = max(stamps_ns)
    return [newest - stamp <= stale_ns for stamp in stamps_ns]
