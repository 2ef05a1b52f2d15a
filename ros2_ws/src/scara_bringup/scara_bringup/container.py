"""scara_container: several nodes of the suite in one process, on one executor.

    ros2 run scara_bringup scara_container --nodes simulator,reference,controller \
        --ros-args --params-file config/scara.yaml -r __ns:=/scara

The rclpy counterpart of an rclcpp component container (DESIGN §3): each node
keeps its name, parameters and topics, but they share one process, one DDS
participant (messages between them skip the network stack) and one
StreamExecutor thread, so a 1 kHz loop wakes one process instead of three.
Topics between hosted nodes are delivered in-process (runtime.intra_process;
``--no-intra-process`` turns it off) and over DDS to every outside subscriber.
Node selection: ``--nodes`` with names from nodes.HOSTABLE (default: the control loop).
``--record DIR`` hosts the bag recorder too (bag.recorder: every topic of the
namespace): its raw subscriptions are taken after every tick of the hosted
schedules, so a 1 kHz recording costs no DDS hop to another process and no
wake-up of its own; ``bag_recorder`` stays the standalone recorder.
"""
from __future__ import annotations

import argparse
import sys

from scara_runtime.cli import ArgumentParser
from scara_runtime.startup import StartupError, plain_arguments, report, run

from .suite import HOSTABLE, LOOP

_BY_KEY = {node.key: node for node in HOSTABLE}


def parse(argv: list[str]) -> argparse.Namespace:
    """The container's own arguments (``argv`` without the ROS ones); exits 2 with one line
    if bad."""
    parser = ArgumentParser(
        prog='scara_container', description='Several nodes of the SCARA suite in one process.',
        epilog=f'nodes: {", ".join(_BY_KEY)}; ROS arguments follow --ros-args')
    parser.add_argument('--nodes', action='append', default=[], metavar='NAME[,NAME...]',
                        help=f'nodes to host, in any order (default: {",".join(LOOP)})')
    parser.add_argument('--no-intra-process', action='store_true',
                        help='deliver the hosted nodes\' topics to one another over DDS too')
    parser.add_argument('--record', metavar='DIR',
                        help='also record every topic of the namespace to this bag')
    parser.add_argument('--black-box', metavar='DIR',
                        help='also a black box to this bag: a status at ERROR on /diagnostics '
                        'writes the seconds around it (bag.recorder --snapshot-on)')
    parser.add_argument('--black-box-seconds', type=float, nargs=2, default=[10.0, 2.0],
                        metavar=('BEFORE', 'AFTER'),
                        help="the black box's seconds before and after a fault (10 2)")
    args = parser.parse_args(argv[1:])
    if args.black_box is not None:
        from scara_runtime.bag.snapshot import black_box_arguments
        from scara_runtime.bag.recorder import parse as recorder_options
        args.black_box = recorder_options(black_box_arguments(args.black_box,
                                                              *args.black_box_seconds))
    names = [n for group in args.nodes for n in group.split(',') if n] or list(LOOP)
    unknown = [n for n in names if n not in _BY_KEY]
    if unknown or len(set(names)) != len(names):
        parser.error(f'--nodes {",".join(names)}: each of {", ".join(_BY_KEY)} at most once')
    args.nodes = sorted(names, key=list(_BY_KEY).index)
    return args


def main(args=None) -> int:
    argv = sys.argv if args is None else args
    try:
        options = parse(plain_arguments(argv))
    except StartupError as error:
        return report(argv, str(error))
    factories = [_BY_KEY[name].node_class() for name in options.nodes]
    if options.record:
        from scara_runtime.bag.recorder import BagRecorder, defaults
        factories.append(lambda: BagRecorder(defaults(options.record)))
    if options.black_box is not None:
        from scara_runtime.bag.recorder import BagRecorder as BlackBox
        factories.append(lambda: BlackBox(options.black_box))
    return run(factories, argv, intra_process=not options.no_intra_process)


if __name__ == '__main__':
    raise SystemExit(main())
