"""Which topics the bag recorders of this process record, and whether a named recorder
records a set of topics, hosted beside the asker or over DDS.

A lockstep simulation asked to wait for its recorder (``lockstep_recorder``) ticks 0 only
once the recorder records the loop's topics, so the bag holds every tick from 0. A hosted
recorder takes its topics in-process (no DDS subscription shows on the graph): it says
here what it records. One over DDS shows on the graph; its readers then get a moment
(SETTLE_S of the steady clock) to match the writers, as the player's do.
"""
from __future__ import annotations

import time

#: After a recorder over DDS shows on the graph for every topic, its readers' time to match.
SETTLE_S = 0.5

_RECORDED: dict[str, set[str]] = {}  # recorder's full name: the topics it records here


def recorded(recorder: str, topic: str) -> None:
    """The hosted ``recorder`` (its full name) records ``topic`` from now on."""
    _RECORDED.setdefault(recorder, set()).add(topic)


class RecorderWait:
    """``ready()``: ``recorder`` records every one of ``topics`` (in this process, or on
    the graph of ``node`` for SETTLE_S)."""

    def __init__(self, node, recorder: str, topics: list[str]) -> None:
        self.node, self.recorder, self.topics = node, recorder, list(topics)
        self.seen_at: float | None = None

    def missing(self) -> list[str]:
        hosted = _RECORDED.get(self.recorder, set())
        out = []
        for topic in self.topics:
            if topic in hosted:
                continue
            names = {f'{s.node_namespace.rstrip("/")}/{s.node_name}'
                     for s in self.node.get_subscriptions_info_by_topic(topic)}
            if self.recorder not in names:
                out.append(topic)
        return out

    def ready(self) -> bool:
        if self.missing():
            self.seen_at = None
            return False
        hosted = _RECORDED.get(self.recorder, set())
        if all(t in hosted for t in self.topics):
            return True
        if self.seen_at is None:
            self.seen_at = time.monotonic()
        return time.monotonic() - self.seen_at >= SETTLE_S
