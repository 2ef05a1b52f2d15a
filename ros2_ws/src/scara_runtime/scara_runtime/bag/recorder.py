"""bag_recorder: record topics to a rosbag2-compatible MCAP bag (the pip runtime has no
rosbag2; on a full install ``ros2 bag record -s mcap`` does the same).

    bag_recorder OUTPUT_DIR [TOPIC ...] [OPTIONS] --ros-args -r __ns:=/scara
    bag_recorder -o OUTPUT_DIR [TOPIC ...] [OPTIONS]       (every positional: a topic)
    bag_recorder --recover OUTPUT_DIR

``ros2 bag record``'s options, with its meanings (``bag_recorder --help``): topics,
``-a/--all``, ``-e/--regex``, ``-x/--exclude-regex``, ``--exclude-topics``,
``--include-hidden-topics``; ``--max-bag-size`` and ``--max-bag-duration`` split the bag
into NAME_0.mcap, NAME_1.mcap, ... (each split published on ``/events/write_split``,
rosbag2_interfaces/WriteSplitEvent); ``--max-cache-size``, ``--start-paused``,
``--use-sim-time``, ``--qos-profile-overrides-path``, ``--node-name``. Its services,
rosbag2's: ``~/pause``, ``~/resume``, ``~/is_paused``, ``~/split_bagfile``.

Subscribes raw (bag.raw_topics: serialized bytes, the QoS the publishers offer) to
every topic given, or by default to every topic under the node's namespace and
``/tf``, ``/tf_static`` (so that a bag with ``robot_description`` opens as a
scene), as publishers are discovered; hidden topics (an action's ``_action/...``)
only with ``--include-hidden-topics``, as ``ros2 bag record`` does. The bag is
finished on SIGINT or SIGTERM. After a SIGKILL, ``--recover`` rewrites it from the
chunks that reached the disk.
Under ``use_sim_time`` (``--use-sim-time``, or ``-p use_sim_time:=true``) it records
``/clock`` too, and each message's log time is the ROS clock when it is taken, as
``ros2 bag record --use-sim-time`` does.
A stream (a topic whose messages came less than STREAM_NS apart) that falls silent for
more than GAP_NS and comes back is said once, with the gap's length (a cut link, a
stalled publisher): the bag holds nothing of that time.
On /diagnostics (``bag_recorder: recording``, each ``diagnostics.period``): the
messages written in the period and in all, and those dropped on the way: the jumps of
a topic's publication sequence numbers (counted while one writer publishes it; a
number that goes back, a second writer or a restarted one, stops the count for that
topic, as the values say). WARN when some were dropped in the period.
The bag is written on a thread of its own behind a queue of at most ``--max-cache-size``
bytes (100 MiB; bag.queued_writer): a slow disk never stalls the executor; what the queue
has no room for is dropped, counted, said and in the metadata (0: no queue, written
where taken, as rosbag2 writes without a cache).
A full disk is said in one line (the file, the space), nothing more is written, and on
stop the bag is finished readable up to its last chunk, its metadata.yaml true to the
file with the count of what it does not hold (custom_data); the exit code is then 1.
Bag writing itself is bag.mcap_writer (no ROS).
"""
from __future__ import annotations

import argparse
import operator
import re
import sys

from rclpy.node import Node
from rclpy.parameter import Parameter
from rosbag2_interfaces.msg import WriteSplitEvent
from rosbag2_interfaces.srv import IsPaused, Pause, Resume, SplitBagfile

from .. import rclpy_adapter as rcl
from ..cli import ArgumentParser, check_patterns
from ..diagnostics import ERROR, OK, WARN, Diagnostics
from ..recording import recorded
from ..startup import StartupError, plain_arguments, report, run

from .mcap_writer import BagError, BagWriter, recover
from .player import overrides as overrides_of
from .queued_writer import DEFAULT_MAX_BYTES, DirectWriter, QueuedBagWriter
from .raw_topics import RawTopic, RawTopics, default_topics, hidden


#: A topic whose last two messages came less than this apart is a stream (ns).
STREAM_NS = 100_000_000
#: A stream silent for longer than this has a gap (ns).
GAP_NS = 250_000_000


def parse(argv: list[str]) -> argparse.Namespace:
    """The recorder's own arguments (``argv`` without the ROS ones); exits 2 in one line."""
    parser = ArgumentParser(
        prog='bag_recorder', description="Record topics to an MCAP bag, with ros2 bag "
        "record's options (SIGINT or SIGTERM finishes it).",
        epilog='without -o, the first positional is the output directory')
    parser.add_argument('positionals', nargs='*', metavar='[DIR] TOPIC',
                        help='the output directory (without -o), then the topics to record')
    parser.add_argument('-o', '--output', metavar='DIR', help='the bag directory to write')
    parser.add_argument('-a', '--all', action='store_true', help='every topic on the graph')
    parser.add_argument('-e', '--regex', metavar='RE', help='the topics RE matches, too')
    parser.add_argument('-x', '--exclude-regex', metavar='RE', help='not the topics RE matches')
    parser.add_argument('--exclude-topics', nargs='+', default=[], metavar='TOPIC',
                        help='not these topics')
    parser.add_argument('--include-hidden-topics', action='store_true',
                        help="hidden topics too (an action's _action/status, ...)")
    parser.add_argument('--max-bag-size', type=int, default=0, metavar='BYTES',
                        help='begin a new file once one holds BYTES (0: never)')
    parser.add_argument('--max-bag-duration', type=float, default=0.0, metavar='S',
                        help='begin a new file every S seconds of log time (0: never)')
    parser.add_argument('--max-cache-size', type=int, default=DEFAULT_MAX_BYTES,
                        metavar='BYTES', help='the writer queue\'s bound (100 MiB; 0: no '
                        'queue, written where taken)')
    parser.add_argument('--start-paused', action='store_true',
                        help='write nothing until ~/resume is called')
    parser.add_argument('--use-sim-time', action='store_true',
                        help='log times on the ROS clock of /clock (and record /clock)')
    parser.add_argument('--qos-profile-overrides-path', metavar='FILE',
                        help='a YAML file, topic: {reliability, durability, history, depth}: '
                        'the QoS to subscribe those topics with')
    parser.add_argument('--node-name', default='bag_recorder', metavar='NAME',
                        help="the recorder node's name (bag_recorder)")
    args = parser.parse_args(argv)
    if args.output is None:
        if not args.positionals:
            parser.error('expected an output directory: DIR [TOPIC ...] or -o DIR [TOPIC ...]')
        args.output, args.topics = args.positionals[0], args.positionals[1:]
    else:
        args.topics = list(args.positionals)
    bad = [t for t in args.topics + args.exclude_topics if not t or t.startswith('-')]
    if bad:
        parser.error(f'{bad[0]!r}: not a topic name')
    for name in ('max_bag_size', 'max_cache_size'):
        if getattr(args, name) < 0:
            parser.error(f'--{name.replace("_", "-")} {getattr(args, name)}: expected a number '
                         'of bytes >= 0')
    if not args.max_bag_duration >= 0.0:
        parser.error(f'--max-bag-duration {args.max_bag_duration:g}: expected a number of '
                     'seconds >= 0')
    check_patterns(parser, args.regex, args.exclude_regex)
    if not re.fullmatch(r'[A-Za-z][A-Za-z0-9_]*', args.node_name):
        parser.error(f'--node-name {args.node_name!r}: expected a ROS node name (letters, '
                     'digits and _, a letter first)')
    return args


def defaults(output: str) -> argparse.Namespace:
    """The options of ``bag_recorder OUTPUT`` (the container's hosted recorder)."""
    return parse([output])


class BagRecorder(Node):
    """Thin adapter: raw subscriptions in, scara_runtime.bag.mcap_writer out."""

    def __init__(self, options: argparse.Namespace) -> None:
        overrides = [Parameter('use_sim_time', value=True)] if options.use_sim_time else []
        super().__init__(options.node_name, parameter_overrides=overrides)
        output = options.output
        self.exit_code = 0  # 1 when the bag does not hold everything recorded (run)
        self.events = self.create_publisher(WriteSplitEvent, '/events/write_split', 10)
        forced = overrides_of(options.qos_profile_overrides_path)  # (checked before the bag)
        try:
            self.disk = BagWriter(output, on_full=self.get_logger().error,
                                  max_file_bytes=options.max_bag_size,
                                  max_file_duration_ns=int(options.max_bag_duration * 1e9),
                                  on_split=self._on_split)
        except (BagError, OSError) as error:
            raise StartupError(f'bag {output}: {error}') from None
        # written on a thread of its own: a slow disk never stalls the executor (the loop's,
        # hosted in the container)
        self.bag = (QueuedBagWriter(self.disk, options.max_cache_size,
                                    self.get_logger().warning)
                    if options.max_cache_size else DirectWriter(self.disk))
        if self.get_parameter('use_sim_time').value:  # as ros2 bag record --use-sim-time
            now = rcl.clock_reader(self.get_clock())
            self.log_time = lambda info: now().nanoseconds
        else:  # rmw's receive time
            self.log_time = operator.itemgetter('received_timestamp')
        wanted = [self.resolve_topic_name(t) for t in options.topics]
        self.topics = RawTopics(self, self._wants(options, wanted), self._writer_of,
                                overrides=forced)
        namespace = self.get_namespace().rstrip('/') + '/'
        what = ('every topic' if options.all else ', '.join(
            wanted + ([f'those matching {options.regex}'] if options.regex else []))
            if wanted or options.regex else f'every topic under {namespace}, /tf and /tf_static')
        what += ', hidden ones too' if options.include_hidden_topics else ''
        if options.exclude_topics or options.exclude_regex:
            what += ' but ' + ', '.join(options.exclude_topics + (
                [f'those matching {options.exclude_regex}'] if options.exclude_regex else []))
        self.get_logger().info(f'recording {what} to {self.disk.directory}')
        self.paused = options.start_paused
        if self.paused:
            self.get_logger().info('paused (--start-paused): nothing is written until '
                                   f'{self.get_fully_qualified_name()}/resume')
        self.written = self.dropped = 0  # in all
        self.period = [0, 0]  # taken, dropped on the way in the period
        self.queue_dropped = 0  # the writer's queue's drops, at the last report
        self.dropped_on: dict[str, int] = {}
        self.uncounted: set[str] = set()  # topics with several writers: drops not counted
        self.create_service(Pause, '~/pause', self._pause)
        self.create_service(Resume, '~/resume', self._resume)
        self.create_service(IsPaused, '~/is_paused', self._is_paused)
        self.create_service(SplitBagfile, '~/split_bagfile', self._split)
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add('recording', self.check)

    def _wants(self, options: argparse.Namespace, wanted: list[str]):
        """Which topics are recorded (ros2 bag record's selection)."""
        include_hidden = options.include_hidden_topics
        if not (options.all or wanted or options.regex):
            base = default_topics(self, include_hidden)
        else:
            regex = re.compile(options.regex) if options.regex else None

            def base(topic: str) -> bool:
                if hidden(topic) and not include_hidden and topic not in wanted:
                    return False
                return (options.all or topic in wanted or
                        (regex is not None and regex.search(topic) is not None))
        drop = re.compile(options.exclude_regex) if options.exclude_regex else None
        excluded = {self.resolve_topic_name(t) for t in options.exclude_topics}
        return lambda topic: (base(topic) and topic not in excluded
                              and not (drop is not None and drop.search(topic)))

    def _on_split(self, closed: str, opened: str) -> None:
        """A new file began (on the writer's thread): /events/write_split, and a line."""
        self.events.publish(WriteSplitEvent(closed_file=closed, opened_file=opened,
                                            node_name=self.get_fully_qualified_name()))
        self.get_logger().info(f'split: {closed} finished, {opened} begun')

    def _pause(self, request, response):
        if not self.paused:
            self.paused = True
            self.get_logger().info('paused: nothing is written until resumed')
        return response

    def _resume(self, request, response):
        if self.paused:
            self.paused = False
            self.get_logger().info('resumed: recording')
        return response

    def _is_paused(self, request, response):
        response.paused = self.paused
        return response

    def _split(self, request, response):
        self.bag.split()
        return response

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
        recorded(self.get_fully_qualified_name(), topic.name)  # (a lockstep tick 0 waits)
        self.bag.add_topic(topic.name, topic.type_name, topic.definition, topic.offered,
                           topic.type_hash)
        write, name, log_time = self.bag.write, topic.name, self.log_time
        last = [None, None]  # the log times of the last message, and of the one before
        sequence = [None]  # the last publication sequence number

        def on_message(data: bytes, info: dict) -> None:
            if self.paused:
                return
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
        if len(metadata['relative_file_paths']) > 1:
            print(f'[bag_recorder] {self.disk.directory}: '
                  f'{len(metadata["relative_file_paths"])} files', flush=True)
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


def main(args=None) -> int:
    argv = sys.argv if args is None else args
    try:
        plain = plain_arguments(argv)[1:]
    except StartupError as error:
        return report(argv, str(error))
    if plain[:1] == ['--recover']:
        if len(plain) != 2:
            return report(argv, 'usage: bag_recorder --recover OUTPUT_DIR')
        try:
            metadata = recover(plain[1])['rosbag2_bagfile_information']
        except (BagError, OSError) as error:
            return report(argv, str(error))
        print(f'[bag_recorder] recovered {plain[1]}: {metadata["message_count"]} messages')
        return 0
    options = parse(plain)
    # batched: one wake per 10 ms takes every message that came (not a wake a message)
    return run(lambda: BagRecorder(options), argv, executor='batched')


if __name__ == '__main__':
    raise SystemExit(main())
