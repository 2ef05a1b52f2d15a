"""bag_player: put a recorded bag back on the graph, as ``ros2 bag play`` does (the pip
runtime has no rosbag2).

    bag_player BAG [--rate R] [--loop] [--delay S] [--clock [HZ]] [--topics T ...]
               [--exclude-topics T ...] [--regex RE] [--exclude-regex RE]
               [--start-offset S] [--playback-duration S] [--start-paused]
               [--remap FROM:=TO ...] [--qos-profile-overrides-path FILE]
               [--read-ahead-queue-size N] [--wait-for-subscribers S]
               [--disable-keyboard-controls] [--ros-args ...]

Messages are published at their log time (the recorder's receive time) mapped onto
the monotonic clock at ``--rate`` (bag.playback), as the bytes recorded: a raw
publish, never decoded. Each topic is offered the QoS its publishers offered when
it was recorded (reliable and transient-local only where all were, with a warning
where they differed), so a latched topic stays latched; ``--qos-profile-overrides-path``
(rosbag2's YAML: topic: {reliability, durability, history, depth}) overrides it.
Beyond rosbag2 (its issues #1049 and #1159): at the start, after ``--start-offset``
and at each loop, the last message before that point of each latched topic is
published first, so ``/tf_static`` and ``robot_description`` are never lost. Before
the first message it waits for a subscriber of each topic, then SETTLE_NS for their
readers to match it, ``--wait-for-subscribers`` seconds at most (2). ``--clock [HZ]``:
/clock at HZ (40 without a value) from the bag's time. Bad arguments, a missing or
foreign bag, a SQLite3 bag or one cut by SIGKILL: one line on stderr, exit 2. Reading
is bag.reader's. Keyboard controls (bag.keyboard) when standard input is a terminal:
space pauses and resumes, the right arrow plays the next message, up and down change
the rate by 10 %; ``--disable-keyboard-controls`` turns them off. rosbag2's services,
its names and rosbag2_interfaces' types: ``~/pause``, ``~/resume``, ``~/toggle_paused``,
``~/is_paused``, ``~/play_next`` (only while paused), ``~/set_rate`` (> 0),
``~/get_rate``, ``~/seek`` (a bag time; the start where earlier, refused after the end;
the latched topics' last message before it first); ``play_next`` and ``seek`` asked
before the first message are answered once playing begins, as rosbag2's are. On
/diagnostics (``bag_player: playback``, each ``diagnostics.period``): waiting, playing
or paused, the rate, where in the bag, the messages played in the period, and the
largest delay of one of them behind the time its bag stamp was due, or of the next
one, not played yet (WARN beyond LATE_WARN_NS).
"""
from __future__ import annotations

import argparse
import math
import sys
import time

import yaml
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbag2_interfaces.srv import (GetRate, IsPaused, Pause, PlayNext, Resume, Seek, SetRate,
                                    TogglePaused)
from rosgraph_msgs.msg import Clock

from .. import rclpy_adapter as rcl
from ..cli import ArgumentParser, check_patterns
from ..diagnostics import OK, WARN, Diagnostics
from ..services import Deferred, serve
from ..startup import StartupError, plain_arguments, report, run
from ..stream_executor import attach_schedule
from .keyboard import HELP as KEYS_HELP
from .keyboard import Keyboard
from .playback import Playback, playback_qos, selected
from .raw_topics import import_type
from .reader import BagReader, BagReadError

#: /clock's rate with --clock and no value (rosbag2's).
CLOCK_HZ = 40.0
#: After every topic has a subscriber, the time their readers get to match the player.
SETTLE_NS = 500_000_000
#: A message later than this against its schedule makes the playback status WARN.
LATE_WARN_NS = 10_000_000


def parse(argv: list[str]) -> argparse.Namespace:
    parser = ArgumentParser(prog='scripts/play.sh', description='Play a bag back on the graph.')
    parser.add_argument('bag', help='a bag directory or a .mcap file')
    parser.add_argument('--rate', type=float, default=1.0, help='playback rate (1)')
    parser.add_argument('--loop', action='store_true', help='play again from the start')
    parser.add_argument('--delay', type=float, default=0.0, metavar='S',
                        help='wait S seconds before playing')
    parser.add_argument('--clock', nargs='?', type=float, const=CLOCK_HZ, metavar='HZ',
                        help=f'publish /clock from the bag time at HZ ({CLOCK_HZ:g})')
    parser.add_argument('--topics', nargs='+', default=[], metavar='TOPIC')
    parser.add_argument('--exclude-topics', nargs='+', default=[], metavar='TOPIC')
    parser.add_argument('--regex', metavar='RE')
    parser.add_argument('--exclude-regex', metavar='RE')
    parser.add_argument('--start-offset', type=float, default=0.0, metavar='S')
    parser.add_argument('--playback-duration', type=float, metavar='S')
    parser.add_argument('--start-paused', action='store_true')
    parser.add_argument('--remap', nargs='+', default=[], metavar='FROM:=TO')
    parser.add_argument('--qos-profile-overrides-path', metavar='FILE')
    parser.add_argument('--read-ahead-queue-size', type=int, default=1000, metavar='N',
                        help="rosbag2's; accepted, bounds nothing here: the bag is read one "
                        'chunk (256 KiB from the suite\'s recorder) ahead of what plays')
    parser.add_argument('--wait-for-subscribers', type=float, default=2.0, metavar='S')
    parser.add_argument('--disable-keyboard-controls', action='store_true')
    args = parser.parse_args(argv)
    for name in ('rate', 'clock'):
        value = getattr(args, name)
        if value is not None and not value > 0.0:
            parser.error(f'--{name} {value:g}: expected a positive number')
    for name in ('delay', 'start_offset', 'wait_for_subscribers'):
        if not getattr(args, name) >= 0.0:
            parser.error(f'--{name.replace("_", "-")} {getattr(args, name):g}: expected a '
                         'number of seconds >= 0')
    if args.playback_duration is not None and not args.playback_duration > 0.0:
        parser.error(f'--playback-duration {args.playback_duration:g}: expected a positive '
                     'number of seconds')
    if args.read_ahead_queue_size < 1:
        parser.error(f'--read-ahead-queue-size {args.read_ahead_queue_size}: expected >= 1')
    check_patterns(parser, args.regex, args.exclude_regex)
    remaps = {}
    for item in args.remap:
        source, sep, target = item.partition(':=')
        if not sep or not source.startswith('/') or not target.startswith('/'):
            parser.error(f'--remap {item}: expected /FROM:=/TO')
        remaps[source] = target
    args.remap = remaps
    return args


def _qos(settings: dict) -> QoSProfile:
    return QoSProfile(
        history=(HistoryPolicy.KEEP_ALL if settings.get('history') == 'keep_all'
                 else HistoryPolicy.KEEP_LAST),
        depth=int(settings.get('depth', 10)),
        reliability=(ReliabilityPolicy.BEST_EFFORT if settings['reliability'] == 'best_effort'
                     else ReliabilityPolicy.RELIABLE),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL
                    if settings['durability'] == 'transient_local'
                    else DurabilityPolicy.VOLATILE))


def overrides(path: str | None) -> dict:
    """rosbag2's QoS override file: topic: {reliability, durability, history, depth}."""
    if path is None:
        return {}
    try:
        document = yaml.safe_load(open(path, encoding='utf-8')) or {}
    except (OSError, yaml.YAMLError) as error:
        raise StartupError(f'--qos-profile-overrides-path {path}: {error}') from None
    if not isinstance(document, dict) or not all(isinstance(v, dict)
                                                 for v in document.values()):
        raise StartupError(f'--qos-profile-overrides-path {path}: expected topic: '
                           '{reliability, durability, history, depth} entries')
    return {topic: {k: str(v).lower() if k != 'depth' else int(v) for k, v in value.items()}
            for topic, value in document.items()}


class BagPlayer(Node):
    """Thin adapter: bag.reader's messages, bag.playback's schedule, raw publishers."""

    event_driven = False

    def __init__(self, args: argparse.Namespace) -> None:
        super().__init__('bag_player')
        try:
            self.bag = BagReader(args.bag)
        except BagReadError as error:
            raise StartupError(str(error)) from None
        unknown = [t for t in args.topics + args.exclude_topics if t not in self.bag.topics]
        if unknown:
            raise StartupError(f'{", ".join(unknown)}: not in {args.bag} (its topics: '
                               f'{", ".join(sorted(self.bag.topics))})')
        self.args = args
        self.topics = selected(list(self.bag.topics), args.topics, args.exclude_topics,
                               args.regex, args.exclude_regex)
        forced = overrides(args.qos_profile_overrides_path)
        self.publishers_of: dict[str, object] = {}
        self.write: dict[str, object] = {}
        self.latched: set[str] = set()
        for name in self.topics:
            topic = self.bag.topics[name]
            qos, warning = playback_qos(topic.offered)
            qos.update(forced.get(name, {}))
            if warning:
                self.get_logger().warning(f'{name}: {warning}')
            try:
                msg_type = import_type(topic.type_name)
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(f'{name} not played: its type {topic.type_name} is '
                                          'not installed here')
                continue
            publisher = self.create_publisher(msg_type, args.remap.get(name, name), _qos(qos))
            self.publishers_of[name] = publisher
            self.write[name] = rcl.publish_raw(publisher)  # the bytes as recorded
            if qos['durability'] == 'transient_local':
                self.latched.add(name)
        self.clock_pub = (self.create_publisher(Clock, '/clock', 10)
                          if args.clock is not None else None)
        self.clock_msg = Clock()
        self.first_ns = self.bag.start_ns + int(args.start_offset * 1e9)
        self.last_ns = (self.bag.end_ns if args.playback_duration is None
                        else min(self.bag.end_ns,
                                 self.first_ns + int(args.playback_duration * 1e9)))
        self.playback: Playback | None = None
        self.messages = None
        self.pending = None  # the next message, read ahead
        self.next_clock_ns = None
        self.started = time.monotonic_ns() + int(args.delay * 1e9)
        self.played = 0
        self.played_reported = 0  # self.played at the last /diagnostics report
        self.late_ns = 0  # the worst lateness of a wake's first message, in the period
        self.matched_at = None  # when every topic had a subscriber
        self.commands: list[str] = []  # the keyboard's, applied between ticks
        self.held_answers: list = []  # service answers held until playing begins
        self.keyboard = (Keyboard(self.commands.append)
                         if Keyboard.wanted(args.disable_keyboard_controls) else None)
        self._create_services()
        self.diagnostics = Diagnostics(self)
        self.diagnostics.add('playback', self.check)
        attach_schedule(self, self)
        what = ', '.join(f'{t} -> {args.remap[t]}' if t in args.remap else t
                         for t in self.publishers_of)
        self.get_logger().info(
            f'playing {args.bag} ({(self.last_ns - self.first_ns) * 1e-9:.3f} s from '
            f'{args.start_offset:g} s, rate {args.rate:g}{", loop" if args.loop else ""}'
            f'{", /clock at %g Hz" % args.clock if args.clock else ""}'
            f'{", paused" if args.start_paused else ""}): {what}'
            + (f'; {KEYS_HELP}' if self.keyboard else ''))

    # -- the schedule the StreamExecutor runs ----------------------------------------------

    def start(self) -> None:
        pass

    def next_deadline(self) -> int | None:
        if self.playback is None:  # before the start: the delay, then subscribers
            return max(self.started, time.monotonic_ns() + 10_000_000)
        deadlines = [self.playback.due_ns(self.pending[0])] if self.pending else []
        if self.next_clock_ns is not None and not self.playback.paused:
            deadlines.append(self.next_clock_ns)
        deadlines = [d for d in deadlines if d is not None]
        return min(deadlines) if deadlines else time.monotonic_ns() + 100_000_000

    def run_due(self, now_ns: int) -> int:
        while self.commands:
            self._command(self.commands.pop(0), now_ns)
        if self.playback is None:
            if now_ns < self.started or not self._subscribers_or_waited(now_ns):
                return 0
            self._begin(now_ns)
        ran = 0
        if not self.playback.paused:  # every message up to the bag's time now, as recorded
            horizon, write, messages = self.playback.bag_ns(now_ns), self.write, self.messages
            pending = self.pending
            if pending is not None and pending[0] <= horizon:  # (once a wake: cheap)
                late = now_ns - self.playback.due_ns(pending[0])
                if late > self.late_ns:
                    self.late_ns = late
            while pending is not None and pending[0] <= horizon:
                write[pending[1]](pending[2])
                ran += 1
                pending = next(messages, None)
            self.pending = pending
            self.played += ran
        if self.clock_pub is not None and self.next_clock_ns is not None \
                and now_ns >= self.next_clock_ns and not self.playback.paused:
            # never past the bag's end: a late wake would put /clock after its last message
            self._publish_clock(min(self.playback.bag_ns(now_ns), self.last_ns))
            self.next_clock_ns += int(1e9 / self.args.clock)
            if self.next_clock_ns < now_ns:
                self.next_clock_ns = now_ns + int(1e9 / self.args.clock)
        if self.pending is None:
            if self.args.loop:
                self._begin(now_ns)
            else:
                self.get_logger().info(f'played {self.played} messages: done')
                self.context.try_shutdown()
        return ran

    def check(self) -> tuple[bytes, str, dict]:
        played, self.played_reported = self.played - self.played_reported, self.played
        late, self.late_ns = self.late_ns * 1e-6, 0
        values = {'bag': self.args.bag, 'messages played in the period': played,
                  'messages played': self.played, 'late at worst (ms)': late}
        playback = self.playback
        if playback is None:
            values['state'] = 'waiting'
            return OK, ('waiting: the delay, then a subscriber on each topic '
                        f'(--wait-for-subscribers {self.args.wait_for_subscribers:g} s)'), values
        now = time.monotonic_ns()
        at = (playback.bag_ns(now) - self.bag.start_ns) * 1e-9
        values.update({'state': 'paused' if playback.paused else 'playing',
                       'rate': playback.rate, 'bag time (s from its start)': at})
        if playback.paused:
            return OK, f'paused at {at:.3f} s of the bag', values
        if self.pending is not None:  # a stalled player: the next message is late already
            late = max(late, (now - playback.due_ns(self.pending[0])) * 1e-6)
            values['late at worst (ms)'] = late
        said = (f'playing at rate {playback.rate:g}, {at:.3f} s into the bag: {played} '
                f'messages in the period, at worst {late:.2f} ms late')
        if late * 1e6 > LATE_WARN_NS:
            return WARN, said + (': behind the bag\'s schedule (a lower --rate, fewer topics, '
                                 'or a less busy machine)'), values
        return OK, said, values

    # -- controls: the keyboard's and the services' (between ticks, on the executor) ------

    def _command(self, command: str, now_ns: int) -> None:
        """A key's command (bag.keyboard)."""
        if command == 'toggle':
            self.toggle_paused(now_ns)
        elif command == 'next':
            self.play_next(now_ns)
        elif command in ('faster', 'slower'):
            rate = self.playback.rate if self.playback else self.args.rate
            self.set_rate(rate * (1.1 if command == 'faster' else 1 / 1.1), now_ns)

    def _at(self, now_ns: int) -> str:
        return f'{(self.playback.bag_ns(now_ns) - self.bag.start_ns) * 1e-9:.3f} s'

    def is_paused(self) -> bool:
        return self.playback.paused if self.playback else self.args.start_paused

    def pause(self, now_ns: int) -> None:
        if self.playback is None:  # before the start (delay, subscribers): start paused
            self.args.start_paused = True
            self.get_logger().info('will start paused')
        elif not self.playback.paused:
            self.playback.pause(now_ns)
            self.get_logger().info(f'paused at {self._at(now_ns)}')

    def resume(self, now_ns: int) -> None:
        if self.playback is None:
            self.args.start_paused = False
            self.get_logger().info('will start playing')
        elif self.playback.paused:
            self.playback.resume(now_ns)
            self.get_logger().info(f'resumed at {self._at(now_ns)}')

    def toggle_paused(self, now_ns: int) -> None:
        (self.resume if self.is_paused() else self.pause)(now_ns)

    def set_rate(self, rate: float, now_ns: int) -> bool:
        if not (rate > 0.0 and math.isfinite(rate)):
            self.get_logger().warning(f'rate {rate:g} refused: expected a positive number')
            return False
        if self.playback is None:
            self.args.rate = rate
        else:
            self.playback.set_rate(rate, now_ns)
        self.get_logger().info(f'rate {rate:.3g}')
        return True

    def play_next(self, now_ns: int) -> bool:
        """The next message, now, its log time the bag's time: only while paused."""
        if not self.is_paused():
            self.get_logger().warning('play next refused: not paused')
            return False
        if self.playback is None or self.pending is None:
            self.get_logger().warning('play next refused: ' + (
                'not started yet' if self.playback is None else 'no message left'))
            return False
        self.playback.seek(self.pending[0], now_ns)
        self._publish(*self.pending)
        self.pending = next(self.messages, None)
        return True

    def seek(self, bag_ns: int, now_ns: int) -> bool:
        """To bag time ``bag_ns`` (the start where earlier, as rosbag2): the latched topics'
        last message before it first, paused or playing as before. Refused beyond the
        played part's end."""
        if self.playback is None:
            self.get_logger().warning('seek refused: not started yet')
            return False
        if bag_ns > self.last_ns:
            self.get_logger().warning(
                f'seek to {bag_ns * 1e-9:.9f} s refused: after the end of what plays '
                f'({self.last_ns * 1e-9:.9f} s)')
            return False
        self._play_from(max(bag_ns, self.first_ns), now_ns)
        self.get_logger().info(f'seek to {self._at(now_ns)}')
        return True

    def _create_services(self) -> None:
        """rosbag2's control services, with its names and rosbag2_interfaces' types."""
        def now():
            return time.monotonic_ns()

        def empty(action):
            def answer(request, response):
                action(now())
                return response
            return answer

        def is_paused(request, response):
            response.paused = self.is_paused()
            return response

        def get_rate(request, response):
            response.rate = self.playback.rate if self.playback else self.args.rate
            return response

        def set_rate(request, response):
            response.success = self.set_rate(request.rate, now())
            return response

        def once_started(compute):  # as rosbag2's, answered once playing has begun
            def answer(request, response):
                if self.playback is not None:
                    return compute(request, response)
                deferred = Deferred()
                self.held_answers.append(lambda: deferred.answer(compute(request, response)))
                return deferred
            return answer

        @once_started
        def play_next(request, response):
            response.success = self.play_next(now())
            return response

        @once_started
        def seek(request, response):
            response.success = self.seek(
                request.time.sec * 1_000_000_000 + request.time.nanosec, now())
            return response

        for srv_type, name, callback in (
                (Pause, '~/pause', empty(self.pause)),
                (Resume, '~/resume', empty(self.resume)),
                (TogglePaused, '~/toggle_paused', empty(self.toggle_paused)),
                (IsPaused, '~/is_paused', is_paused), (GetRate, '~/get_rate', get_rate),
                (SetRate, '~/set_rate', set_rate), (PlayNext, '~/play_next', play_next),
                (Seek, '~/seek', seek)):
            serve(self, srv_type, name, callback)

    # -- playing ---------------------------------------------------------------------------

    def _subscribers_or_waited(self, now_ns: int) -> bool:
        """Every topic has a subscriber, and SETTLE_NS has passed since (a publisher sees
        its reader matched before the reader has matched it, and a volatile reader drops
        what comes before: the first messages would be lost), or the wait is over."""
        limit = self.started + int(self.args.wait_for_subscribers * 1e9)
        if now_ns >= limit:
            return True
        if self.matched_at is None and all(p.get_subscription_count() > 0
                                           for p in self.publishers_of.values()):
            self.matched_at = now_ns
        return self.matched_at is not None and now_ns >= self.matched_at + SETTLE_NS

    def _begin(self, now_ns: int) -> None:
        """From the first message (again, on a loop): the latched topics' last message
        before that point first, then the messages in order."""
        if self.playback is None:
            self.playback = Playback(self.first_ns, now_ns, self.args.rate,
                                     self.args.start_paused)
        self._play_from(self.first_ns, now_ns)
        while self.held_answers:
            self.held_answers.pop(0)()

    def _play_from(self, bag_ns: int, now_ns: int) -> None:
        """Bag time ``bag_ns`` now: the latched topics' last message before it first, then
        the messages from it in order (/clock from now)."""
        self._publish_latched_before(bag_ns)
        self.playback.seek(bag_ns, now_ns)
        self.messages = self.bag.messages(list(self.publishers_of), bag_ns, self.last_ns)
        self.pending = next(self.messages, None)
        if self.clock_pub is not None:
            self.next_clock_ns = now_ns

    def _publish_latched_before(self, point_ns: int) -> None:
        if point_ns <= self.bag.start_ns or not self.latched:
            return
        last = {}
        for log_time, topic, data in self.bag.messages(sorted(self.latched), None,
                                                       point_ns - 1):
            last[topic] = (log_time, topic, data)
        for message in last.values():
            self._publish(*message)

    def _publish(self, log_time: int, topic: str, data: bytes) -> None:
        self.write[topic](data)
        self.played += 1

    def destroy_node(self) -> None:
        if self.keyboard is not None:
            self.keyboard.close()  # the terminal as it was
        super().destroy_node()

    def _publish_clock(self, bag_ns: int) -> None:
        self.clock_msg.clock.sec, self.clock_msg.clock.nanosec = divmod(bag_ns, 1_000_000_000)
        self.clock_pub.publish(self.clock_msg)


def split_arguments(argv: list[str]) -> tuple[list[str], list[str]]:
    """(the player's own arguments, the ROS ones from ``--ros-args`` to ``--`` or the end).
    Split here, not by rcl: outside ``--ros-args`` rcl takes every ``FROM:=TO`` for a
    remapping of its own (deprecated syntax), which would eat ``--remap``'s values."""
    own, ros, inside = [], [], False
    for arg in argv[1:]:
        if arg == '--ros-args':
            inside = True
        elif inside and arg == '--':
            inside = False
            continue
        (ros if inside else own).append(arg)
    return own, ros


def main(args=None) -> int:
    argv = sys.argv if args is None else args
    own, ros = split_arguments(argv)
    try:
        plain_arguments([argv[0], *ros])  # the ROS arguments, checked by rcl
        options = parse(own)
    except StartupError as error:
        return report(argv, str(error))
    return run(lambda: BagPlayer(options), [argv[0], *ros], intra_process=False)


if __name__ == '__main__':
    raise SystemExit(main())
