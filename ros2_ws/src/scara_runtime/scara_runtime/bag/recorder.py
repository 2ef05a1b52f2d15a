"""bag_recorder: record topics to a rosbag2-compatible MCAP bag (the pip runtime has no
rosbag2; on a full install ``ros2 bag record -s mcap`` does the same).

    bag_recorder OUTPUT_DIR [TOPIC ...] [--include-hidden-topics] --ros-args -r __ns:=/scara
    bag_recorder --recover OUTPUT_DIR

Subscribes raw (bag.raw_topics: serialized bytes, the QoS the publishers offer) to
every topic given, or by default to every topic under the node's namespace and
``/tf``, ``/tf_static`` (so that a bag with ``robot_description`` opens as a
scene), as publishers are discovered; hidden topics (an action's ``_action/...``)
only with ``--include-hidden-topics``, as ``ros2 bag record`` does. The bag is
finished on SIGINT or SIGTERM. After a SIGKILL, ``--recover`` rewrites it from the
chunks that reached the disk.
Under ``use_sim_time`` (``-p use_sim_time:=true``) it records ``/clock`` too, and each
message's log time is the ROS clock when it is taken, as ``ros2 bag record
--use-sim-time`` does.
A stream (a topic whose messages came less than STREAM_NS apart) that falls silent for
more than GAP_NS and comes back is said once, with the gap's length (a cut link, a
stalled publisher): the bag holds nothing of that time.
On /diagnostics (``bag_recorder: recording``, each ``diagnostics.period``): the
messages written in the period and in all, and those dropped on the way: the jumps of
a topic's publication sequence numbers (counted while one writer publishes it; a
number that goes back, a second writer or a restarted one, stops the count for that
topic, as the values say). WARN when some were dropped in the period.
The bag is written on a thread of its own behind a queue of at most 100 MiB
(bag.queued_writer): a slow disk never stalls the executor; what the queue has no room
for is dropped, counted, said and in the metadata.
A full disk is said in one line (the file, the space), nothing more is written, and on
stop the bag is finished readable up to its last chunk, its metadata.yaml true to the
file with the count of what it does not hold (custom_data); the exit code is then 1.
Bag writing itself is bag.mcap_writer (no ROS).
"""
from __future__ import annotations

import operator
import sys

from rclpy.node import Node

from .. import rclpy_adapter as rcl
from ..diagnostics import ERROR, OK, WARN, Diagnostics
from ..startup import StartupError, plain_arguments, report, run

from .mcap_writer import BagError, BagWriter, recover
from .queued_writer import DEFAULT_MAX_BYTES, QueuedBagWriter
from .raw_topics import RawTopic, RawTopics, default_topics


#: A topic whose last two messages came less than this apart is a stream (ns).
STREAM_NS = 100_000_000
#: A stream silent for longer than this has a gap (ns).
GAP_NS = 250_000_000


class BagRecorder(Node):
    """Thin adapter: raw subscriptions in, scara_runtime.bag.mcap_writer out."""

    def __init__(self, output: str, topics: list[str], include_hidden: bool = False,
                 max_cache_size: int = DEFAULT_MAX_BYTES) -> None:
        super().__init__('bag_recorder')
        wanted = [self.resolve_topic_name(t) for t in topics]
        self.exit_code = 0  # 1 when the bag does not hold everything recorded (run)
        try:
            self.disk = BagWriter(output, on_full=self.get_logger().error)
        except (BagError, OSError) as error:
            raise StartupError(f'bag {output}: {error}') from None
        # written on a thread of its own: a slow disk never stalls the executor (the loop's,
        # hosted in the container)
        self.bag = QueuedBagWriter(self.disk, max_cache_size, self.get_logger().warning)
        if self.get_parameter('use_sim_time').value:  # as ros2 bag record --use-sim-time
            now = rcl.clock_reader(self.get_clock())
            self.log_time = lambda info: now().nanoseconds
        else:  # rmw's receive time
            self.log_time = operator.itemgetter('received_timestamp')
        self.topics = RawTopics(self, (lambda t: t in wanted) if wanted else
                                default_topics(self, include_hidden), self._writer_of)
        namespace = self.get_namespace().rstrip('/') + '/'
        what = (', '.join(wanted) if wanted else
                f'every topic under {namespace}, /tf and /tf_static'
                + (', hidden ones too' if include_hidden else ''))
        self.get_logger().info(f'recording {what} to {self.bag.directory}')
        self.written = self.dropped = 0  # in all
        self.period = [0, 0]  # taken, dropped on the way in the period
        self.queue_dropped = 0  # the writer's queue's drops, at the last report
        self.dropped_on: dict[str, int] = {}
        self.uncounted: set[str] = set()  # topics with several writers: drops not counted
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add('recording', self.check)

    def check(self):
        written, dropped = self.period
        self.period = [0, 0]
        queued = self.bag.dropped - self.queue_dropped
        self.queue_dropped = self.bag.dropped
        values = {'written in the period': written, 'dropped in the period': dropped,
                  'written': self.written, 'dropped': self.dropped,
                  'topics': len(self.topics.subscriptions),
                  'drops not counted (several writers)': ', '.join(sorted(self.uncounted)),
                  'queued for the disk (bytes)': self.bag.queued_bytes,
                  'dropped by the queue': self.bag.dropped}
        values.update({f'dropped on {t}': n for t, n in sorted(self.dropped_on.items())})
        if self.disk.full or self.disk.broken:
            return ERROR, self.disk.broken or self.disk.full, values
        if queued:
            return WARN, (f'{queued} messages dropped by the writer\'s queue in the period '
                          '(the disk is slower than the recording: they are not in the '
                          'bag)'), values
        if dropped:
            return WARN, (f'{dropped} messages dropped on the way in the period (a loaded '
                          'machine or link: they are not in the bag)'), values
        return OK, f'{written} messages written in the period, {self.written} in all', values

    def _writer_of(self, topic: RawTopic):
        self.bag.add_topic(topic.name, topic.type_name, topic.definition, topic.offered,
                           topic.type_hash)
        write, name, log_time = self.bag.write, topic.name, self.log_time
        last = [None, None]  # the log times of the last message, and of the one before
        sequence = [None]  # the last publication sequence number

        def on_message(data: bytes, info: dict) -> None:
            now = log_time(info)
            number = info['publication_sequence_number']
            if sequence[0] is not None and number != sequence[0] + 1:
                self._jump(name, number - sequence[0] - 1)
            sequence[0] = number
            self.written += 1
            self.period[0] += 1
            previous, before = last
            if (previous is not None and before is not None and now - previous > GAP_NS
                    and previous - before < STREAM_NS):
                self.get_logger().warning(
                    f'{name}: a gap of {(now - previous) * 1e-9:.3f} s (nothing recorded '
                    'between two messages of a stream: a cut link, a stalled or paused '
                    'publisher)')
            last[0], last[1] = now, previous
            write(name, data, now, info['source_timestamp'], number)
        return on_message

    def _jump(self, topic: str, missing: int) -> None:
        if missing < 0 or topic in self.uncounted:
            self.uncounted.add(topic)
            return
        self.dropped += missing
        self.period[1] += missing
        self.dropped_on[topic] = self.dropped_on.get(topic, 0) + missing

    def destroy_node(self) -> None:
        metadata = self.bag.close()['rosbag2_bagfile_information']
        counts = ', '.join(f"{t['topic_metadata']['name']} {t['message_count']}"
                           for t in metadata['topics_with_message_count'])
        print(f'[bag_recorder] {self.bag.directory}: {metadata["message_count"]} messages '
              f'({counts or "none"})', flush=True)
        if self.bag.dropped:
            print(f'[bag_recorder] {self.bag.directory}: {self.bag.dropped} messages dropped '
                  'by the writer\'s queue (a disk slower than the recording)', flush=True)
        if self.disk.unwritten or self.disk.broken:
            self.exit_code = 1
            print(f'[bag_recorder] {self.bag.directory}: {self.disk.unwritten} messages not '
                  f'written: {self.disk.broken or "the disk was full"}', flush=True)
        super().destroy_node()


USAGE = ('usage: bag_recorder OUTPUT_DIR [TOPIC ...] [--include-hidden-topics] '
         '[--ros-args ...] | --recover OUTPUT_DIR')


def main(args=None) -> int:
    argv = sys.argv if args is None else args
    try:
        plain = plain_arguments(argv)[1:]
    except StartupError as error:
        return report(argv, str(error))
    if plain[:1] == ['--recover']:
        if len(plain) != 2:
            return report(argv, USAGE)
        try:
            metadata = recover(plain[1])['rosbag2_bagfile_information']
        except (BagError, OSError) as error:
            return report(argv, str(error))
        print(f'[bag_recorder] recovered {plain[1]}: {metadata["message_count"]} messages')
        return 0
    include_hidden = '--include-hidden-topics' in plain
    plain = [a for a in plain if a != '--include-hidden-topics']
    if not plain or plain[0].startswith('-') or any(t.startswith('-') for t in plain[1:]):
        return report(argv, USAGE)
    # batched: one wake per 10 ms takes every message that came (not a wake a message)
    return run(lambda: BagRecorder(plain[0], plain[1:], include_hidden), argv,
               executor='batched')


if __name__ == '__main__':
    raise SystemExit(main())
