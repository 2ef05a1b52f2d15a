"""scara_container: several nodes of the suite in one process, on one executor.

    ros2 run scara_dynamics scara_container --nodes simulator,reference,controller \
        --ros-args --params-file config/scara.yaml -r __ns:=/scara

The rclpy counterpart of an rclcpp component container (DESIGN §3): each node
keeps its name, parameters and topics, but they share one process, one DDS
participant (messages between them skip the network stack) and one
StreamExecutor thread, so a 1 kHz loop wakes one process instead of three.
Topics between hosted nodes are delivered in-process (scara_kinematics.intra_process;
``--no-intra-process`` turns it off) and over DDS to every outside subscriber.
Node selection: ``--nodes`` with names from NODES (default: the control loop).
"""
from __future__ import annotations

import sys

from rclpy.utilities import remove_ros_args
from scara_kinematics.jacobian_publisher import JacobianPublisher
from scara_kinematics.kinematics_server import KinematicsServer
from scara_kinematics.node_support import run_nodes

from .computed_torque_controller import ComputedTorqueController
from .dynamics_server import DynamicsServer
from .joint_state_simulator import JointStateSimulator
from .reference_generator import ReferenceGenerator

#: The order matters: setpoints are published before the joint states of a tick.
NODES = {
    'reference': ReferenceGenerator,
    'simulator': JointStateSimulator,
    'controller': ComputedTorqueController,
    'jacobian': JacobianPublisher,
    'kinematics': KinematicsServer,
    'dynamics': DynamicsServer,
}
DEFAULT = 'reference,simulator,controller'


def parse(argv: list[str]) -> list[str]:
    """Names given with --nodes (a comma list, repeatable); SystemExit(2) if unknown."""
    names: list[str] = []
    args = remove_ros_args(argv)[1:]
    k = 0
    while k < len(args):
        arg = args[k]
        if arg == '--nodes' and k + 1 < len(args):
            names += [n for n in args[k + 1].split(',') if n]
            k += 2
        elif arg.startswith('--nodes='):
            names += [n for n in arg.split('=', 1)[1].split(',') if n]
            k += 1
        elif arg == '--no-intra-process':
            k += 1
        elif arg in ('-h', '--help'):
            print(__doc__ + f'\nnodes: {", ".join(NODES)}')
            raise SystemExit(0)
        else:
            print(f'[ERROR] scara_container: unknown argument {arg!r} (expected --nodes '
                  f'{",".join(NODES)})', file=sys.stderr)
            raise SystemExit(2)
    names = names or DEFAULT.split(',')
    unknown = [n for n in names if n not in NODES]
    if unknown or len(set(names)) != len(names):
        print(f'[ERROR] scara_container: --nodes {",".join(names)}: each of '
              f'{", ".join(NODES)} at most once', file=sys.stderr)
        raise SystemExit(2)
    return sorted(names, key=list(NODES).index)


def main(args=None) -> int:
    argv = sys.argv if args is None else args
    names = parse(argv)
    return run_nodes([NODES[name] for name in names], argv, executor='stream',
                     intra_process='--no-intra-process' not in argv)


if __name__ == '__main__':
    raise SystemExit(main())
