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
rosbag2's: ``~/pause``, ``~/resume``, ``~/is_paused``, ``~/split_bagfile``, ``~/snapshot``.
``--snapshot-mode`` holds the messages in memory (bag.snapshot) and writes them only on
``~/snapshot``, each snapshot a file of its own; ``--snapshot-on ERROR`` (or WARN) is the
black box: a status on /diagnostics that reaches the level writes the
``--snapshot-duration`` seconds before it and the ``--snapshot-after`` seconds after.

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
A stream (a topic whose last STREAM_SPAN messages came less than STREAM_NS apart on
average) that falls silent for more than GAP_NS (and GAP_MEANS of that mean) and comes
back is said once, with the gap's length (a cut link, a stalled publisher): the bag holds
nothing of that time.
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
import collections
import operator
import re
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.parameter import Parameter
from rosbag2_interfaces.msg import WriteSplitEvent
from rosbag2_interfaces.srv import IsPaused, Pause, Resume, Snapshot, SplitBagfile

from .. import rclpy_adapter as rcl
from ..cli import ArgumentParser, check_patterns
from ..diagnostics import ERROR, OK, WARN, Diagnostics
from ..intra_process import over_dds
from ..recording import recorded
from ..startup import StartupError, plain_arguments, report, run

from .mcap_writer import BagError, BagWriter, recover
from .player import overrides as overrides_of
from .queued_writer import DEFAULT_MAX_BYTES, DirectWriter, QueuedBagWriter
from .raw_topics import RawTopic, RawTopics, default_topics, hidden
from .snapshot import LEVELS, BlackBox, Capture, SnapshotBuffer
from .storage import PRESETS


#: A topic whose last STREAM_SPAN messages came less than STREAM_NS apart on average is a
#: stream (a burst, such as /diagnostics' statuses of many nodes each second, is not).
STREAM_NS = 100_000_000
STREAM_SPAN = 20
#: A stream silent for longer than GAP_NS and GAP_MEANS of its mean interval has a gap (ns).
GAP_NS = 250_000_000
GAP_MEANS = 10
#: The black box's seconds before a fault, without --snapshot-duration.
BLACK_BOX_BEFORE_S = 10.0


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
    parser.add_argument('--storage-preset-profile', choices=list(PRESETS), default='none',
                        metavar='PRESET', help="rosbag2's MCAP presets: none (zstd chunks of "
                        '256 KiB), fastwrite (no chunks, no CRCs), zstd_fast (zstd\'s fastest '
                        'level, no CRCs), zstd_small (4 MiB chunks, zstd\'s highest level)')
    parser.add_argument('--snapshot-mode', action='store_true',
                        help='hold the last messages in memory (bounded by --max-cache-size '
                        'and --snapshot-duration) and write them only on ~/snapshot')
    parser.add_argument('--snapshot-duration', type=float, default=0.0, metavar='S',
                        help='snapshot mode: hold at most S seconds of log time (0: the '
                        'size bound only); the black box: the seconds before a fault')
    parser.add_argument('--snapshot-on', choices=sorted(LEVELS), metavar='LEVEL',
                        help='the black box (snapshot mode): a snapshot whenever a status on '
                        '/diagnostics reaches LEVEL (WARN or ERROR)')
    parser.add_argument('--snapshot-after', type=float, default=2.0, metavar='S',
                        help='the black box: the seconds after the fault its bag holds (2)')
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
    for name in ('snapshot_duration', 'snapshot_after'):
        if not getattr(args, name) >= 0.0:
            parser.error(f'--{name.replace("_", "-")} {getattr(args, name):g}: expected a '
                         'number of seconds >= 0')
    if args.snapshot_on:
        args.snapshot_mode = True
        args.snapshot_duration = args.snapshot_duration or BLACK_BOX_BEFORE_S
    if args.snapshot_mode and not (args.max_cache_size or args.snapshot_duration):
        parser.error('--snapshot-mode with --max-cache-size 0: expected a bound, a size or '
                     '--snapshot-duration')
    if args.snapshot_mode and args.start_paused:
        parser.error('--snapshot-mode writes only on ~/snapshot: not with --start-paused')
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
                                  on_split=self._on_split,
                                  storage=PRESETS[options.storage_preset_profile])
        except (BagError, OSError) as error:
            raise StartupError(f'bag {output}: {error}') from None
        # written on a thread of its own: a slow disk never stalls the executor (the loop's,
        # hosted in the container)
        self.bag = (QueuedBagWriter(self.disk, options.max_cache_size or DEFAULT_MAX_BYTES,
                                    self.get_logger().warning)
                    if options.max_cache_size or options.snapshot_mode
                    else DirectWriter(self.disk))
        try:
            self._start(options, forced)
        except BaseException:  # a stop (SIGTERM) or a refusal in the middle of the start-up:
            self.bag.close()  # the bag is finished (readable, empty), never left half-made
            raise

    def _start(self, options: argparse.Namespace, forced: dict) -> None:
        """The rest of the start-up, once the bag is open."""
        # snapshot mode: held in memory, written on ~/snapshot or by the black box
        self.snapshots = (SnapshotBuffer(options.max_cache_size,
                                         int(options.snapshot_duration * 1e9))
                          if options.snapshot_mode else None)
        self.before_ns = int(options.snapshot_duration * 1e9)
        self.after_ns = int(options.snapshot_after * 1e9)
        self.captures: list[Capture] = []  # the black box's, taking their seconds after
        self.snapshots_written = 0
        if self.get_parameter('use_sim_time').value:  # as ros2 bag record --use-sim-time
            now = rcl.clock_reader(self.get_clock())
            self.log_time = lambda info: now().nanoseconds
            self.now_ns = lambda: now().nanoseconds
        else:  # rmw's receive time (the system clock)
            self.log_time = operator.itemgetter('received_timestamp')
            self.now_ns = time.time_ns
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
        if options.snapshot_mode:
            bounds = ' and '.join(
                ([f'{options.max_cache_size / 1048576:g} MiB'] if options.max_cache_size
                 else []) + ([f'{options.snapshot_duration:g} s'] if self.before_ns else []))
            what += f', held in memory (the last {bounds})'
        self.get_logger().info(f'recording {what} to {self.disk.directory}')
        self.black_box = None
        if options.snapshot_on:
            level = LEVELS[options.snapshot_on]
            self.black_box = BlackBox(level, ignore={_status_key(
                f'{self.get_name()}: recording', self.get_namespace())})
            # over DDS even when hosted: a status of another process or host fires it too
            over_dds(self.create_subscription(
                DiagnosticArray, '/diagnostics', self._on_diagnostics,
                QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)))
            self.get_logger().info(
                f'the black box: a status on /diagnostics at {options.snapshot_on} or above '
                f'writes the {options.snapshot_duration:g} s before it and the '
                f'{options.snapshot_after:g} s after')
        if self.snapshots is not None:
            self.create_timer(0.05, self._finish_captures,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
            if not options.snapshot_on:
                self.get_logger().info('snapshot mode: nothing is written until '
                                       f'{self.get_fully_qualified_name()}/snapshot')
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
        self.create_service(Snapshot, '~/snapshot', self._snapshot)
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add('recording', self.check)

    def _wants(self, options: argparse.Namespace, wanted: list[str]):
        """Which topics are recorded (ros2 bag record's selection)."""
        include_hidden = options.include_hidden_topics
        if not (options.all or wanted or options.regex):
            base = default_topics(self, include_hidden,
                                  ('/diagnostics',) if options.snapshot_on else ())
        else:
            regex = re.compile(options.regex) if options.regex else None
            if options.snapshot_on:  # the black box's bag holds the status that fired
                wanted = wanted + ['/diagnostics']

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

    def _snapshot(self, request, response):
        """rosbag2's ~/snapshot: the buffer's window to a file of its own, then emptied."""
        if self.snapshots is None:
            self.get_logger().warning('~/snapshot: not in snapshot mode (--snapshot-mode): '
                                      'every message is written as it comes')
            response.success = False
            return response
        window = self.snapshots.window()
        self.snapshots.clear()
        self.bag.write_window(window, self._said('snapshot'))
        response.success = True
        return response

    def _said(self, what: str):
        """The line a written snapshot says (on the writer's thread)."""
        def on_written(path, count):
            if path is None:
                why = self.disk.full or self.disk.broken
                self.get_logger().error(f'{what}: not written ({why})')
                return
            self.snapshots_written += 1
            self.get_logger().info(f'{what}: {path}: {count} messages')
        return on_written

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        at = self.now_ns()
        fired = self.black_box.observe(
            [(_status_key(s.name, s.hardware_id), s.level[0] if isinstance(s.level, bytes)
              else int(s.level), s.message) for s in msg.status], at)
        for fault in fired:
            level = 'ERROR' if fault.level >= LEVELS['ERROR'] else 'WARN'
            if self.captures:  # one bag holds the faults of its seconds
                self.captures[-1].also.append(fault)
                self.get_logger().warning(f'black box: {fault.name} is {level} too: '
                                          f'{fault.message}')
                continue
            self.get_logger().warning(
                f'black box: {fault.name} is {level}: {fault.message}; writing the '
                f'{self.before_ns * 1e-9:g} s before and {self.after_ns * 1e-9:g} s after to '
                f'{self.disk.directory}')
            capture = Capture(fault, at + self.after_ns,
                              self.snapshots.window(at - self.before_ns
                                                    if self.before_ns else None))
            self.captures.append(capture)

    def _finish_captures(self, everything: bool = False) -> None:
        now = self.now_ns()
        while self.captures and (everything or self.captures[0].due(now)):
            capture = self.captures.pop(0)
            fault = capture.fired
            also = ''.join(f', then {f.name}' for f in capture.also)
            self.bag.write_window(capture.messages, self._said(
                f'black box: {fault.name} ({fault.message}){also}'))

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
        if self.snapshots is not None:
            values.update({'held in memory (messages)': len(self.snapshots.messages),
                           'held in memory (bytes)': self.snapshots.bytes,
                           'snapshots written': self.snapshots_written})
        if self.disk.full or self.disk.broken:
            return ERROR, self.disk.broken or self.disk.full, values
        if queued:
            return WARN, (f'{queued} messages dropped by the writer\'s queue in the period '
                          '(the disk is slower than the recording: they are not in the '
                          'bag)'), values
        if dropped:
            return WARN, (f'{dropped} messages dropped on the way in the period (a loaded '
                          'machine or link: they are not in the bag)'), values
        if self.snapshots is not None:
            return OK, (f'{written} messages taken in the period, '
                        f'{len(self.snapshots.messages)} held, {self.snapshots_written} '
                        'snapshots written'), values
        return OK, f'{written} messages written in the period, {self.written} in all', values

    def _writer_of(self, topic: RawTopic):
        recorded(self.get_fully_qualified_name(), topic.name)  # (a lockstep tick 0 waits)
        self.bag.add_topic(topic.name, topic.type_name, topic.definition, topic.offered,
                           topic.type_hash)
        write, name, log_time = self.bag.write, topic.name, self.log_time
        snapshots = self.snapshots
        if snapshots is not None and any(q.get('durability') == 'transient_local'
                                         for q in topic.offered):
            snapshots.latch(name)  # its newest message is in every snapshot
        recent = collections.deque(maxlen=STREAM_SPAN + 1)  # the last messages' log times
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
            if len(recent) > STREAM_SPAN:
                previous = recent[-1]
                mean = (previous - recent[0]) // STREAM_SPAN
                if mean < STREAM_NS and now - previous > max(GAP_NS, GAP_MEANS * mean):
                    self.get_logger().warning(
                        f'{name}: a gap of {(now - previous) * 1e-9:.3f} s (nothing recorded '
                        'between two messages of a stream: a cut link, a stalled or paused '
                        'publisher)')
            recent.append(now)
            if snapshots is None:
                write(name, data, now, info['source_timestamp'], number)
                return
            item = (name, data, now, info['source_timestamp'], number)
            snapshots.add(*item)
            for capture in self.captures:
                capture.add(item)
        return on_message

    def _jump(self, topic: str, missing: int) -> None:
        if missing < 0 or topic in self.uncounted:
            self.uncounted.add(topic)
            return
        self.dropped += missing
        self.period[1] += missing
        self.dropped_on[topic] = self.dropped_on.get(topic, 0) + missing

    def destroy_node(self) -> None:
        if self.captures:  # the black box's seconds after, cut short by the stop
            self._finish_captures(everything=True)
        metadata = self.bag.close()['rosbag2_bagfile_information']
        if len(metadata['relative_file_paths']) > 1:
            print(f'[bag_recorder] {self.disk.directory}: '
                  f'{len(metadata["relative_file_paths"])} files', flush=True)
        counts = ', '.join(f"{t['topic_metadata']['name']} {t['message_count']}"
                           for t in metadata['topics_with_message_count'])
        print(f'[bag_recorder] {self.bag.directory}: {metadata["message_count"]} messages '
              f'({counts or "none"})', flush=True)
        if self.dropped:  # (the jumps of the publication sequence numbers: never taken)
            on = ', '.join(f'{t} {n}' for t, n in sorted(self.dropped_on.items()))
            print(f'[bag_recorder] {self.bag.directory}: {self.dropped} messages dropped on '
                  f'the way while it recorded ({on}: a loaded machine or link)', flush=True)
        if self.bag.dropped:
            print(f'[bag_recorder] {self.bag.directory}: {self.bag.dropped} messages dropped '
                  'by the writer\'s queue (a disk slower than the recording)', flush=True)
        if self.disk.unwritten or self.disk.broken:
            self.exit_code = 1
            print(f'[bag_recorder] {self.bag.directory}: {self.disk.unwritten} messages not '
                  f'written: {self.disk.broken or "the disk was full"}', flush=True)
        super().destroy_node()


def _status_key(name: str, hardware_id: str) -> str:
    """A status as the black box tells them apart: its name and its hardware (namespace)."""
    return f'{name} [{hardware_id}]' if hardware_id else name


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
