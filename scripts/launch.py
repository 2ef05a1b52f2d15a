"""The suite's launcher for the pip runtime (no `launch` package there); see launch.sh.

Starts the nodes (by default in one scara_container: the 1 kHz loop needs it on
two cores, DESIGN §4) and, with --record, the bag recorder (hosted in the
container; its own process in the processes deployment); prints what it
started and where the logs are; on SIGINT/SIGTERM or at the end of --duration
stops the nodes, then the recorder (which finishes its bag), and exits 0; if a
process dies it says which, stops the rest and exits 1. Children run in their
own process group (a terminal's Ctrl-C reaches the launcher only) and get
SIGTERM if the launcher itself is killed, so none is left behind.
"""
from __future__ import annotations

import argparse
import ctypes
import os
import pathlib
import signal
import subprocess
import sys
import time

from scara_bringup.suite import BRIDGE, SUITE, VIEWER, layered_parameter_files
from scara_description.arms import UnknownArm, arm_file, arm_names
from scara_control.core.parameters import REFERENCE
from scara_dynamics.core.parameters import SIMULATOR
from scara_runtime.bag.snapshot import black_box_arguments
from scara_runtime.cli import ArgumentParser
from scara_runtime.parameter_files import ParameterFileError, check_readable
from scara_runtime.stop_signals import wait_or_abort

ROOT = pathlib.Path(__file__).resolve().parents[1]
INSTALL = ROOT / 'ros2_ws' / 'install'
DEFAULT_PARAMS = ROOT / 'config' / 'scara.yaml'
ARMS = ROOT / 'config' / 'arms'
_PR_SET_PDEATHSIG = 1


#: The black box's seconds before a fault (--black-box without SECONDS) and after it.
BLACK_BOX_S = 10.0
BLACK_BOX_AFTER_S = 2.0
#: Seconds after the start in which the nodes' "waiting for" lines are relayed (they
#: come at scara_runtime.input_wait.WAIT_NOTICE_S).
WAIT_NOTICES_S = 15.0


def executable(package: str, name: str) -> str:
    return str(INSTALL / package / 'lib' / package / name)


def _die_with_parent() -> None:
    os.setpgrp()
    try:
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    except (OSError, AttributeError):
        pass


def parse(argv: list[str]) -> argparse.Namespace:
    parser = ArgumentParser(
        prog='scripts/launch.sh', description='Run the SCARA suite: simulator, reference '
        'generator, computed-torque controller, Jacobian publisher, kinematics and dynamics '
        'servers, state publisher.')
    parser.add_argument('--params-file', action='append', default=[], metavar='FILE',
                        help='a ROS 2 parameter file applied on top of config/scara.yaml; '
                        'may be given several times, later files winning')
    parser.add_argument('--cell', metavar='FILE', help='a cell of arms (config/cells/): each '
                        'arm the suite in its namespace, its frames prefixed, its base in '
                        'the world on /tf_static, every arm in one container on one clock')
    parser.add_argument('--arm', metavar='NAME', help='an arm preset, config/arms/NAME.yaml '
                        f'({", ".join(arm_names(ARMS))}), layered over config/scara.yaml '
                        'and under any --params-file (default: the seed)')
    parser.add_argument('--no-default-params', action='store_true',
                        help='start from nothing instead of config/scara.yaml')
    parser.add_argument('--print-params', action='store_true',
                        help='print the parameters each node ends up with, then exit')
    parser.add_argument('--namespace', default='/scara', help='namespace (default: /scara)')
    mode, profile = SIMULATOR['mode'], REFERENCE['profile']  # their schemas' choices
    parser.add_argument('--mode', choices=mode.choices, default=mode.default,
                        help=f'simulator mode (default: {mode.default})')
    parser.add_argument('--profile', choices=profile.choices, default=profile.default,
                        help=f'reference profile (default: {profile.default})')
    parser.add_argument('--record', metavar='DIR', help='record every topic to this bag')
    parser.add_argument('--black-box', type=float, nargs='?', const=BLACK_BOX_S,
                        metavar='SECONDS', help='a black box: any status on /diagnostics at '
                        f'ERROR writes the SECONDS ({BLACK_BOX_S:g}) before it and the '
                        f'{BLACK_BOX_AFTER_S:g} after to a bag (--black-box-dir)')
    parser.add_argument('--black-box-dir', metavar='DIR', help="the black box's bag "
                        '(default: black_box_<time> here)')
    parser.add_argument('--view', action='store_true',
                        help='also the viewer: the arm live in the browser (prints the URL)')
    parser.add_argument('--foxglove', action='store_true',
                        help='also the Foxglove bridge (ws://127.0.0.1:8765; prints the URL)')
    parser.add_argument('--duration', type=float, metavar='SECONDS',
                        help='stop after this long (simulated seconds under --sim-time; '
                        'default: until SIGINT/SIGTERM)')
    parser.add_argument('--sim-time', action='store_true',
                        help='the simulator publishes /clock and every node runs on it '
                        '(use_sim_time)')
    parser.add_argument('--real-time-factor', metavar='R|max',
                        help='simulated seconds per wall second (default 1; max: as fast as '
                        'it goes); implies --sim-time')
    parser.add_argument('--lockstep', action='store_true',
                        help='the simulator waits for the controller\'s answer to each tick '
                        'before the next; implies --sim-time')
    parser.add_argument('--realtime-priority', type=int, metavar='N',
                        help='on the wall clock, run the loop\'s processes (simulator, '
                        'reference, controller, state_publisher) under SCHED_FIFO at N (1-99): '
                        'other work then cannot keep the loop waiting; needs root or an '
                        'rtprio limit')
    parser.add_argument('--no-autostart', action='store_true',
                        help='the managed nodes (simulator, reference, controller, '
                        'state_publisher) start unconfigured and wait for a lifecycle manager '
                        '(scripts/call.sh lifecycle NODE configure, then activate)')
    parser.add_argument('--log-dir', metavar='DIR', help='where the logs go (default: '
                        'log/launch-<time>)')
    parser.add_argument('--nodes', metavar='NAME[,NAME...]',
                        help='start only these nodes of the suite on this host (of '
                        f'{",".join(n.key for n in SUITE)}); the rest may run on another')
    parser.add_argument('--deployment', choices=['container', 'processes'],
                        default='container', help='one scara_container (default) or a '
                        'process per node')
    parser.add_argument('--replay', metavar='BAG', help='play BAG (scripts/play.sh, with '
                        '--clock) instead of simulating: the display nodes on its time')
    parser.add_argument('--rate', type=float, help='with --replay: the playback rate (1)')
    parser.add_argument('--loop', action='store_true', help='with --replay: play it again')
    parser.add_argument('--remap', nargs='+', default=[], metavar='FROM:=TO',
                        help="with --replay: play the bag's topic FROM as TO (another "
                        "robot's /arm/joint_states as /scara/joint_states)")
    args = parser.parse_args(argv)
    presets = []
    if args.arm is not None:
        try:
            presets = [arm_file(args.arm, ARMS)]
        except UnknownArm as error:
            parser.error(f'--arm {error}')
    args.params_files = [str(pathlib.Path(f).resolve()) for f in layered_parameter_files(
        str(DEFAULT_PARAMS), presets + args.params_file, not args.no_default_params)]
    for path in args.params_file:
        try:
            check_readable(path)
        except ParameterFileError as error:
            parser.error(f'--params-file {error}')
    if not args.namespace.startswith('/') or args.namespace.endswith('/') and \
            args.namespace != '/':
        parser.error(f'--namespace {args.namespace!r}: expected an absolute name like /scara')
    if args.duration is not None and not args.duration > 0:
        parser.error(f'--duration {args.duration}: expected a positive number of seconds')
    args.nodes = subset(parser, args.nodes)
    args.real_time_factor = real_time_factor(parser, args.real_time_factor)
    args.sim_time = args.sim_time or args.lockstep or args.real_time_factor is not None
    if args.realtime_priority is not None:
        if not 1 <= args.realtime_priority <= 99:
            parser.error(f'--realtime-priority {args.realtime_priority}: SCHED_FIFO takes '
                         '1..99')
        if args.sim_time:
            parser.error('--realtime-priority is for the wall clock: under --sim-time and '
                         '--lockstep the simulation waits for the loop\'s answers instead')
    replay(parser, args, argv)
    cell(parser, args, argv)
    if args.record and pathlib.Path(args.record).exists():
        parser.error(f'--record {args.record}: exists (a bag is never written into an '
                     'existing directory: give a new name)')
    if args.black_box is not None and not 0.0 < args.black_box <= 3600.0:
        parser.error(f'--black-box {args.black_box:g}: expected the seconds before a fault, '
                     'in (0, 3600]')
    if args.black_box_dir is not None and args.black_box is None:
        parser.error('--black-box-dir: only with --black-box')
    if args.black_box is not None:
        args.black_box_dir = str(pathlib.Path(args.black_box_dir or time.strftime(
            'black_box_%Y_%m_%d-%H_%M_%S')).resolve())
        if pathlib.Path(args.black_box_dir).exists():
            parser.error(f'--black-box-dir {args.black_box_dir}: exists (a bag is never '
                         'written into an existing directory: give a new name)')
        if args.record and pathlib.Path(args.record).resolve() == pathlib.Path(
                args.black_box_dir):
            parser.error('--black-box-dir: not the --record bag')
    return args


#: What a cell cannot take: one namespace or one arm (each arm has its own), a process
#: per node (the cell's arms share one container and its clock), a replay, the parameters
#: printed.
CELL_REFUSES = ('--namespace', '--arm', '--deployment', '--replay', '--print-params')


def given_options(argv: list[str], options) -> list[str]:
    """Those of ``options`` that ``argv`` gives (``--x`` or ``--x=...``)."""
    return [option for option in options
            if any(a == option or a.startswith(option + '=') for a in argv)]


def cell(parser, args, argv: list[str]) -> None:
    """Check --cell FILE and what goes with it; ``args.cell_arms``: the cell's arms."""
    args.cell_arms = None
    if args.cell is None:
        return
    given = given_options(argv, CELL_REFUSES)
    if given:
        parser.error(f'--cell runs every arm in its own namespace, in one container on one '
                     f'clock: not with {", ".join(given)}')
    from scara_bringup.cell_file import CellError, load_cell

    try:
        cell = load_cell(args.cell, DEFAULT_PARAMS, ARMS)
    except CellError as error:
        parser.error(f'--cell {error}')
    args.cell = str(pathlib.Path(args.cell).resolve())
    args.cell_arms, args.world_frame = cell.arms, cell.world_frame


#: What --replay runs beside the player: the display nodes, state_publisher only where
#: the bag has no /tf of its own; never these options, which simulate or record.
REPLAY_REFUSES = ('--nodes', '--record', '--lockstep', '--real-time-factor', '--sim-time',
                  '--realtime-priority',
                  '--mode', '--profile', '--print-params', '--no-autostart')


def replay(parser, args, argv: list[str]) -> None:
    """Check --replay and its options; with it, ``args.bag_topics`` are the bag's topics
    and ``args.nodes`` the display nodes that derive what the bag lacks."""
    args.bag_topics = None
    if args.replay is None:
        if args.rate is not None or args.loop or args.remap:
            parser.error('--rate, --loop and --remap go with --replay BAG')
        return
    for item in args.remap:
        source, sep, target = item.partition(':=')
        if not sep or not source.startswith('/') or not target.startswith('/'):
            parser.error(f'--remap {item}: expected /FROM:=/TO')
    given = given_options(argv, REPLAY_REFUSES)
    if given:
        parser.error(f'--replay plays a recorded run: not with {", ".join(given)}')
    if args.rate is not None and not (args.rate > 0.0 and args.rate < float('inf')):
        parser.error(f'--rate {args.rate:g}: expected a positive number')
    from scara_runtime.bag.reader import BagReader, BagReadError

    try:
        args.bag_topics = set(BagReader(args.replay).topics)
    except BagReadError as error:
        parser.error(f'--replay {error}')
    args.nodes = () if '/tf' in args.bag_topics else tuple(n for n in SUITE
                                                           if n.key == 'state')


def subset(parser, given: str | None) -> tuple:
    """``--nodes`` as the SUITE entries it names, in SUITE's order (all of SUITE without it)."""
    if given is None:
        return SUITE
    names = [name.strip() for name in given.split(',') if name.strip()]
    keys = [n.key for n in SUITE]
    unknown = [name for name in names if name not in keys]
    if unknown or not names or len(set(names)) != len(names):
        what = f'unknown {", ".join(unknown)}' if unknown else 'expected'
        parser.error(f'--nodes {given}: {what} (each of {", ".join(keys)} at most once)')
    return tuple(n for n in SUITE if n.key in names)


def real_time_factor(parser, given: str | None) -> float | None:
    """``--real-time-factor`` as the simulator's clock.real_time_factor (max: 0)."""
    if given is None:
        return None
    if given == 'max':
        return 0.0
    try:
        factor = float(given)
    except ValueError:
        factor = float('nan')
    if not 0.0 < factor <= 1000.0:
        parser.error(f'--real-time-factor {given}: expected a number in (0, 1000] or max')
    return factor


def time_arguments(args) -> list[str]:
    """The overrides of --sim-time, --real-time-factor and --lockstep (for every node: a
    node that does not declare one ignores it)."""
    if not args.sim_time:
        return []
    ros = ['-p', 'use_sim_time:=true', '-p', 'clock.publish:=true']
    if args.real_time_factor is not None:
        ros += ['-p', f'clock.real_time_factor:={args.real_time_factor!r}']
    if args.lockstep:
        ros += ['-p', 'lockstep:=true']
        if args.record:  # tick 0 waits for the recorder: the bag holds every tick from 0
            recorder = '/bag_recorder' if args.cell_arms else 'bag_recorder'  # (a cell's: /)
            ros += ['-p', f'lockstep_recorder:={recorder}']
    return ros


def ros_arguments(args) -> list[str]:
    """Every node's ROS arguments: the layered parameter files, namespace and overrides
    (with --replay: the display nodes on the bag's time, nothing simulated)."""
    ros = ['--ros-args']
    for path in args.params_files:
        ros += ['--params-file', path]
    if args.cell_arms is None:  # (a cell's arms each have their own)
        ros += ['-r', f'__ns:={args.namespace}']
    if args.replay is not None:
        return ros + ['-p', 'use_sim_time:=true']
    if args.no_autostart:
        ros += ['-p', 'autostart:=false']
    if args.realtime_priority is not None:
        ros += ['-p', f'realtime_priority:={args.realtime_priority}']
    return ros + ['-p', f'mode:={args.mode}', '-p', f'profile:={args.profile}',
                  *time_arguments(args)]


def print_params(args) -> int:
    """The parameters each node ends up with, as a ROS 2 parameter file on stdout."""
    from scara_bringup.parameter_reference import parameter_file
    from scara_runtime.startup import StartupError, parameters_of, report

    try:
        found = parameters_of([n.node_class() for n in args.nodes],
                              ['scripts/launch.sh', *ros_arguments(args)])
    except StartupError as error:
        return report(['launch.sh'], str(error))
    print(f'# what each node gets from {", ".join(args.params_files) or "no file"}; each '
          'value commented from its schema (unit; range or choices; live) or the robot\'s '
          'table (docs/parameters.md)')
    print('\n'.join(parameter_file(found)))
    return 0


def suite(args) -> tuple:
    """The nodes this launch starts, in the container's order."""
    return args.nodes + ((VIEWER,) if args.view else ()) + ((BRIDGE,) if args.foxglove else ())


def player_command(args) -> list[str]:
    """The bag player of --replay: /clock from the bag's time, every topic of the bag but
    those state_publisher owns when it runs (one source of each)."""
    owned = {'/tf_static', f'{args.namespace.rstrip("/")}/robot_description'}
    excluded = sorted(owned & args.bag_topics) if args.nodes else []
    return [executable('scara_runtime', 'bag_player'), str(pathlib.Path(args.replay).resolve()),
            '--clock', '--disable-keyboard-controls',
            # the display nodes' subscriptions, before the first message (5 s at most)
            *(['--wait-for-subscribers', '5'] if suite(args) else []),
            *(['--rate', repr(args.rate)] if args.rate is not None else []),
            *(['--loop'] if args.loop else []),
            *(['--remap', *args.remap] if args.remap else []),
            *(['--exclude-topics', *excluded] if excluded else []),
            '--ros-args', '-r', f'__ns:={args.namespace}']


def commands(args) -> list[tuple[str, list[str]]]:
    ros = ros_arguments(args)
    started = [('bag_player', player_command(args))] if args.replay is not None else []
    if not suite(args):  # --replay of a bag with its own /tf, no display node
        return started
    if args.deployment == 'container':  # the recorder is hosted too
        record = ['--record', str(pathlib.Path(args.record).resolve())] if args.record else []
        if args.black_box is not None:
            record += ['--black-box', args.black_box_dir, '--black-box-seconds',
                       repr(args.black_box), repr(BLACK_BOX_AFTER_S)]
        cell = ['--cell', args.cell] if args.cell_arms else []
        started += [('scara_container', [executable('scara_bringup', 'scara_container'),
                                         '--nodes', ','.join(n.key for n in suite(args)),
                                         *cell, *record, *ros])]
    else:
        started += [(n.executable, [executable(n.package, n.executable), *ros])
                    for n in suite(args)]
    return started


class Launcher:
    def __init__(self, args) -> None:
        self.args = args
        stamp = time.strftime('%Y%m%d-%H%M%S')
        self.log_dir = pathlib.Path(args.log_dir or ROOT / 'log' / f'launch-{stamp}').resolve()
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.nodes: dict[str, subprocess.Popen] = {}
        self.recorder: subprocess.Popen | None = None
        self.black_box: subprocess.Popen | None = None
        self.stopping = False

    def start(self, name: str, command: list[str]) -> subprocess.Popen:
        log = open(self.log_dir / f'{name}.log', 'wb')
        # faulthandler on: a node that does not stop is sent SIGABRT before SIGKILL, and its
        # log then ends with every thread's Python stack (a rare stop hang under load)
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, preexec_fn=_die_with_parent,
                                   env={**os.environ, 'PYTHONFAULTHANDLER': '1'})
        print(f'[launch] started {name} (pid {process.pid}), log {log.name}', flush=True)
        return process

    @staticmethod
    def said(logs, openings: set) -> list[str]:
        """The first line of the logs that starts with each of ``openings`` (removed from
        the set once found): the URLs the nodes print."""
        found = []
        for opening in list(openings):
            for log in logs:
                text = log.read_text(errors='replace') if log.exists() else ''
                line = next((x for x in text.splitlines() if x.startswith(opening)), None)
                if line is not None:
                    found.append(line.split('] ', 1)[1])
                    openings.discard(opening)
                    break
        return found

    @staticmethod
    def fired(logs, read: dict) -> list[str]:
        """The black box's lines written since the last look (which status fired, where its
        bag is); ``read``: each log's bytes already looked at (whole lines only)."""
        found = []
        for log in logs:
            if not log.exists():
                continue
            with open(log, 'rb') as stream:
                stream.seek(read.get(log, 0))
                text = stream.read()
            whole = text[:text.rfind(b'\n') + 1]
            read[log] = read.get(log, 0) + len(whole)
            found += [x.split(']: ', 1)[1] for x in whole.decode(errors='replace').splitlines()
                      if ']: black box: ' in x]
        return found

    @staticmethod
    def waiting(logs, relayed: set) -> list[str]:
        """Each node's one "waiting for" line (scara_runtime.input_wait), once: a node
        started without the nodes that feed it says which topic it waits for."""
        found = []
        for log in logs:
            if log in relayed or not log.exists():
                continue
            line = next((x for x in log.read_text(errors='replace').splitlines()
                         if ']: waiting for ' in x), None)
            if line is not None:
                relayed.add(log)
                node = line.split(']: ', 1)[0].rsplit('[', 1)[-1]
                found.append(f'{node}: {line.split("]: ", 1)[1]}')
        return found

    def on_signal(self, signum, frame) -> None:
        if not self.stopping:
            print(f'[launch] {signal.Signals(signum).name}: stopping', flush=True)
        self.stopping = True

    def stop(self, processes: dict[str, subprocess.Popen], timeout: float = 15.0) -> bool:
        for process in processes.values():
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
        clean = True
        for name, process in processes.items():
            if not wait_or_abort(process, timeout):  # its stacks into its log (start)
                print(f'[launch] {name} did not stop in {timeout:g} s: aborted, its threads\' '
                      f'stacks are at the end of {self.log_dir / (name + ".log")}', flush=True)
            code = process.returncode
            if code != 0:
                clean = False
                print(f'[launch] {name} exited {code}', flush=True)
        return clean

    def run(self) -> int:
        signal.signal(signal.SIGINT, self.on_signal)
        signal.signal(signal.SIGTERM, self.on_signal)
        args = self.args
        only = '' if args.nodes == SUITE else f' (here: {",".join(n.key for n in args.nodes)})'
        if args.replay is not None:
            shown = ', '.join(n.key for n in suite(args)) or 'no display node'
            tf = ('its own /tf' if '/tf' in args.bag_topics
                  else '/tf from its joint states (state_publisher)')
            print(f'[launch] replay of {args.replay} in {args.namespace} on its time (/clock), '
                  f'{tf}; {shown}; logs in {self.log_dir}', flush=True)
        elif args.cell_arms:
            arms = ', '.join(f'{arm.name} in {arm.namespace}' for arm in args.cell_arms)
            clock = (' on one /clock' + (', lockstep' if args.lockstep else '')
                     if args.sim_time else ' on the wall clock')
            print(f'[launch] cell {args.cell}: {len(args.cell_arms)} arms ({arms}) in one '
                  f'container{clock}{only}, their bases in the frame {args.world_frame}; '
                  f'simulator {args.mode}, reference {args.profile}; logs in {self.log_dir}',
                  flush=True)
        else:
            print(f'[launch] {args.deployment} deployment in {args.namespace}{only}, simulator '
                  f'{args.mode}, reference {args.profile}; logs in {self.log_dir}', flush=True)
            if args.no_autostart:
                print('[launch] --no-autostart: the simulator, reference, controller and '
                      'state_publisher wait, unconfigured, for a manager: scripts/call.sh '
                      'lifecycle NODE configure, then activate', flush=True)
        if args.record and args.deployment == 'processes':
            self.recorder = self.start('bag_recorder', [
                executable('scara_runtime', 'bag_recorder'), str(pathlib.Path(
                    args.record).resolve()), '--ros-args', '-r', f'__ns:={args.namespace}',
                *(['-p', 'use_sim_time:=true'] if args.sim_time else [])])
        if args.black_box is not None:
            print(f'[launch] black box: a status at ERROR on /diagnostics writes the '
                  f'{args.black_box:g} s before it and the {BLACK_BOX_AFTER_S:g} s after to '
                  f'{args.black_box_dir}', flush=True)
            if args.deployment == 'processes':
                self.black_box = self.start('black_box', [
                    executable('scara_runtime', 'bag_recorder'), *black_box_arguments(
                        args.black_box_dir, args.black_box, BLACK_BOX_AFTER_S),
                    '--ros-args', '-r', f'__ns:={args.namespace}',
                    *(['-p', 'use_sim_time:=true'] if args.sim_time else [])])
        for name, command in commands(args):
            self.nodes[name] = self.start(name, command)
        end = time.monotonic() + args.duration if args.duration else None
        clock = None
        if args.sim_time and args.duration:
            from scara_runtime.clock_reader import LatestClock
            clock = LatestClock('launch_clock')
        watch = None
        if args.replay is None and not args.sim_time and not args.cell_arms and any(
                n.key in ('simulator', 'reference') for n in args.nodes):
            from scara_runtime.loop_watch import LoopWatch
            watch = LoopWatch(args.namespace)  # one line if the loop cannot keep its rate
        died = None
        logs = [self.log_dir / f'{name}.log' for name in self.nodes]
        urls = ({'[viewer] the arm live: '} if args.view else set()) | (
            {'[foxglove_bridge] Foxglove: '} if args.foxglove else set())
        relayed: set = set()
        fired: dict = {}  # log: its bytes looked at for black box lines
        if self.black_box is not None:
            logs.append(self.log_dir / 'black_box.log')
        notices_until = time.monotonic() + WAIT_NOTICES_S
        while not self.stopping:
            for line in self.said(logs, urls) + self.fired(logs, fired):
                print(f'[launch] {line}', flush=True)
            if time.monotonic() < notices_until:  # what a subset of the suite waits for
                for line in self.waiting(logs, relayed):
                    print(f'[launch] {line}', flush=True)
            for name, process in list(self.nodes.items()) + (
                    [('bag_recorder', self.recorder)] if self.recorder else []) + (
                    [('black_box', self.black_box)] if self.black_box else []):
                if process.poll() is not None:
                    died = (name, process.returncode)
                    break
            if died == ('bag_player', 0):  # the bag played to its end
                print('[launch] the bag has been played: stopping', flush=True)
                del self.nodes['bag_player']
                died = None
                break
            if died or (clock is None and end is not None and time.monotonic() >= end):
                break
            if clock is not None and clock.seconds() >= args.duration:
                break
            for line in watch.poll() if watch is not None else ():
                print(f'[launch] {line}', flush=True)
            time.sleep(0.1)
        if clock is not None:
            clock.close()
        if watch is not None:
            watch.close()
        startup_error = None
        if died:
            name, code = died
            log = (self.log_dir / f'{name}.log').read_text(errors='replace')
            errors = [line for line in log.splitlines() if line.startswith('[ERROR] ')]
            if code == 2 and errors:  # it could not start: its one line says why
                startup_error = errors[-1]
            else:
                print(f'[launch] {name} died (exit {code}); its log ends:\n{log[-1500:]}\n'
                      '[launch] stopping the rest', file=sys.stderr, flush=True)
        clean = self.stop(self.nodes)
        if self.recorder is not None:
            clean = self.stop({'bag_recorder': self.recorder}) and clean
        if self.black_box is not None:
            clean = self.stop({'black_box': self.black_box}) and clean
        if args.black_box is not None:
            for line in self.fired(logs, fired):  # the seconds after, cut short by the stop
                print(f'[launch] {line}', flush=True)
        if args.record and (died is None or died[0] not in ('bag_recorder', 'scara_container')):
            print(f'[launch] bag written to {pathlib.Path(args.record).resolve()}', flush=True)
        if startup_error is not None:
            print(startup_error, file=sys.stderr, flush=True)
            return 2
        if died:
            return 1
        print('[launch] all stopped' + ('' if clean else ' (not all cleanly)'), flush=True)
        return 0 if clean else 1


def main(argv: list[str]) -> int:
    args = parse(argv)
    if args.print_params:
        return print_params(args)
    return Launcher(args).run()


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
