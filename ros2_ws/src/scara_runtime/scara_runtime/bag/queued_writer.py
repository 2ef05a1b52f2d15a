"""A bag written on a thread of its own, behind a bounded queue. No rclpy here.

A recorder takes its messages on the executor that runs the loop (hosted in the
scara_container it is the loop's own thread): a disk that stalls (a chunk compressed
and written, a slow or busy device) must never stall it. ``QueuedBagWriter.write`` only
queues; the thread writes. The queue holds at most ``max_bytes`` of messages (rosbag2's
``--max-cache-size``); a message that finds it full is dropped, counted per topic, said
through ``on_drop`` (at most once a second) and written in the bag's metadata
(``custom_data``: ``scara.messages_dropped_by_the_queue``).
"""
from __future__ import annotations

import collections
import threading
import time

from .mcap_writer import BagWriter

#: rosbag2's default --max-cache-size: 100 MiB.
DEFAULT_MAX_BYTES = 100 * 1024 * 1024
_SAY_EVERY_S = 1.0


class QueuedBagWriter:
    """``add_topic`` and ``write`` as BagWriter's, answered at once; ``close`` writes what is
    queued, then finishes the bag. ``dropped`` counts what the queue had no room for."""

    def __init__(self, bag: BagWriter, max_bytes: int = DEFAULT_MAX_BYTES,
                 on_drop=None) -> None:
        if max_bytes <= 0:
            raise ValueError(f'max_bytes {max_bytes}: must be positive')
        self.bag = bag
        self.max_bytes = int(max_bytes)
        self.on_drop = on_drop
        self.queued_bytes = 0
        self.dropped = 0
        self.dropped_on: dict[str, int] = {}
        self._said_at = None
        self._said_dropped = 0
        self._items: collections.deque = collections.deque()
        self._ready = threading.Condition()
        self._closing = False
        self._thread = threading.Thread(target=self._run, name='bag_writer', daemon=True)
        self._thread.start()

    @property
    def directory(self):
        return self.bag.directory

    def _do(self, task) -> None:
        """``task()`` on the writer's thread, in order with the messages (never dropped)."""
        with self._ready:
            self._items.append((None, task))
            self._ready.notify()

    def add_topic(self, topic: str, type_name: str, definition: str, offered_qos: list,
                  type_hash: str = '') -> None:
        """Registered in order with the messages (never dropped)."""
        self._do(lambda: self.bag.add_topic(topic, type_name, definition, offered_qos,
                                            type_hash))

    def split(self) -> None:
        """Begin the next file, in order with the messages (the writer's thread does it)."""
        self._do(self.bag.split)

    def write_window(self, messages: list, on_written=None) -> None:
        """A snapshot's messages as a file of their own (BagWriter.write_window), never
        dropped (the snapshot buffer bounds them); ``on_written(path, count)`` after, on the
        writer's thread."""
        def task():
            path = self.bag.write_window(messages)
            if on_written is not None:
                on_written(path, len(messages))
        self._do(task)

    def write(self, topic: str, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None, sequence: int | None = None) -> None:
        size = len(data)
        with self._ready:
            if self.queued_bytes + size > self.max_bytes:
                self.dropped += 1
                self.dropped_on[topic] = self.dropped_on.get(topic, 0) + 1
                self._say_drops()
                return
            self.queued_bytes += size
            self._items.append((topic, (data, log_time_ns, publish_time_ns, sequence)))
            self._ready.notify()

    def _say_drops(self) -> None:
        now = time.monotonic()
        if self.on_drop is None or (self._said_at is not None
                                    and now - self._said_at < _SAY_EVERY_S):
            return
        self._said_at = now
        new = self.dropped - self._said_dropped
        self._said_dropped = self.dropped
        self.on_drop(f'{self.bag.directory}: the writer is behind by '
                     f'{self.queued_bytes / 1048576:.1f} MB (the queue\'s bound, '
                     f'--max-cache-size): {new} message(s) dropped, {self.dropped} in all '
                     '(a slow disk)')

    def _run(self) -> None:
        while True:
            with self._ready:
                while not self._items and not self._closing:
                    self._ready.wait()
                if not self._items:
                    return
                batch = list(self._items)
                self._items.clear()
            for topic, item in batch:
                if topic is None:
                    item()
                    continue
                self.bag.write(topic, *item)
                with self._ready:
                    self.queued_bytes -= len(item[0])

    def _custom(self) -> dict:
        if not self.dropped:
            return {}
        return {'scara.messages_dropped_by_the_queue': str(self.dropped),
                **{f'scara.messages_dropped_by_the_queue.{t}': str(n)
                   for t, n in sorted(self.dropped_on.items())}}

    def close(self) -> dict:
        """Write what is queued, finish the bag; its metadata (with the queue's drops)."""
        with self._ready:
            self._closing = True
            self._ready.notify()
        self._thread.join()
        self.bag.custom_data.update(self._custom())
        return self.bag.close()


class DirectWriter:
    """QueuedBagWriter's interface without the queue: written where taken (rosbag2's
    ``--max-cache-size 0``)."""

    dropped = 0
    queued_bytes = 0

    def __init__(self, bag: BagWriter) -> None:
        self.bag = bag
        self.directory = bag.directory
        self.add_topic, self.write, self.split = bag.add_topic, bag.write, bag.split

    def write_window(self, messages: list, on_written=None) -> None:
        path = self.bag.write_window(messages)
        if on_written is not None:
            on_written(path, len(messages))

    def close(self) -> dict:
        return self.bag.close()
