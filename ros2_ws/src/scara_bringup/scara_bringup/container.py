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

``--cell FILE`` (scara_bringup.cell_file) hosts the nodes of every arm of a cell: each
arm's in its namespace (/NAME, not the global ``__ns``) with its parameter files (its
preset and its own, over the global ones), its state_publisher prefixing its frames
(NAME/) and placing its base in the cell's world, its viewer drawing it there (the
viewers of a cell share one page); the Foxglove bridge is hosted once, in the root
namespace, and serves every arm. The arms' simulators share one clock
(joint_state_simulator.share_clock: the first publishes /clock, each tick steps every
arm; in lockstep a tick waits for every arm's controller). A hosted recorder then sits in
the root namespace: it records the whole cell.
"""
from __future__ import annotations

import argparse
import functools
import os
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
    parser.add_argument('--cell', metavar='FILE',
                        help='host the nodes of every arm of this cell (config/cells/), each '
                        'arm in its namespace, on one clock')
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
    args.cell_arms = None
    if args.cell is not None:
        from .cell_file import CellError, load_cell
        try:
            cell = load_cell(args.cell, *shared_config())
        except CellError as error:
            parser.error(f'--cell {error}')
        args.cell_arms, args.world_frame = cell.arms, cell.world_frame
    return args


def shared_config() -> tuple[str, str]:
    """config/scara.yaml and config/arms, from scara_description's share folder."""
    from ament_index_python.packages import get_package_share_directory

    config = os.path.join(get_package_share_directory('scara_description'), 'config')
    return os.path.join(config, 'scara.yaml'), os.path.join(config, 'arms')


def arm_factories(options: argparse.Namespace) -> list:
    """The factories of the hosted nodes: one each, or with ``--cell`` one each per arm,
    arm by arm (each arm's in its namespace, with its own files over the global ones)."""
    classes = [(name, _BY_KEY[name].node_class()) for name in options.nodes]
    if options.cell_arms is None:
        return [cls for _, cls in classes]
    from rclpy.parameter import Parameter

    placed = {'state', 'viewer'}  # the nodes told where the arm stands in the cell
    factories = []
    for arm in options.cell_arms:
        local = ['--ros-args', '-r', f'__ns:={arm.namespace}',
                 *(a for path in arm.files[1:] for a in ('--params-file', path))]
        placement = [Parameter('frame_prefix', value=arm.frame_prefix),
                     Parameter('base.parent_frame', value=options.world_frame),
                     Parameter('base.xyz', value=list(arm.xyz)),
                     Parameter('base.rpy', value=list(arm.rpy))]
        for name, cls in classes:
            if name == 'foxglove' or arm.nodes is not None and name not in arm.nodes:
                continue  # (run elsewhere, as the cell file says)
            factories.append(functools.partial(
                cls, cli_args=local,
                **({'parameter_overrides': placement} if name in placed else {})))
    # one bridge for the cell, in the root namespace: it serves every arm's topics
    return factories + [cls for name, cls in classes if name == 'foxglove']


def join_cell(nodes) -> None:
    """The cell's simulators on one clock."""
    from scara_dynamics.nodes.joint_state_simulator import JointStateSimulator, share_clock

    share_clock([node for node in nodes if isinstance(node, JointStateSimulator)])


def main(args=None) -> int:
    argv = sys.argv if args is None else args
    try:
        options = parse(plain_arguments(argv))
    except StartupError as error:
        return report(argv, str(error))
    factories = arm_factories(options)
    if options.record:
        from scara_runtime.bag.recorder import BagRecorder, defaults
        factories.append(lambda: BagRecorder(defaults(options.record)))
    if options.black_box is not None:
        from scara_runtime.bag.recorder import BagRecorder as BlackBox
        factories.append(lambda: BlackBox(options.black_box))
    return run(factories, argv, intra_process=not options.no_intra_process,
               joined=join_cell if options.cell_arms is not None else None)


if __name__ == '__main__':
    raise SystemExit(main())
