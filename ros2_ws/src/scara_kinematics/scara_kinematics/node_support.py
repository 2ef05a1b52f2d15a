"""What every node of the suite shares: the robot from ROS parameters, and main().

This is the ROS side (it imports rclpy); the core modules never import it.
"""
from __future__ import annotations

import math
import os
import sys
from typing import Callable

import rclpy
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType)
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .intra_process import connect as intra_process_connect
from .stream_executor import StreamExecutor
from .description import PARAMETERS, ConfigError, RobotDescription, from_parameters

_TYPES = {
    'string': ParameterType.PARAMETER_STRING,
    'string[]': ParameterType.PARAMETER_STRING_ARRAY,
    'double[]': ParameterType.PARAMETER_DOUBLE_ARRAY,
}


#: Streams (joint states, setpoints, efforts, Jacobians): reliable, volatile, keep last 10.
#: A reliable publisher matches both reliable and best-effort subscribers.
STREAM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
#: The same for the stream publishers, keeping the last 100 (0.1 s at 1 kHz): a reliable
#: reader (a recorder, an observer) that falls behind by less than that loses nothing.
PUBLISH_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)


class StartupError(RuntimeError):
    """A node cannot start (bad configuration); the message is one line for the user."""


def declare_robot(node: Node) -> RobotDescription:
    """Declare the ``robot.*`` parameters (read-only, with descriptors) and validate them.

    Raises StartupError with one line naming the bad parameter.
    """
    values = {}
    for spec in PARAMETERS:
        descriptor = ParameterDescriptor(
            type=_TYPES[spec.kind], description=spec.description,
            read_only=spec.read_only, dynamic_typing=True)
        parameter = node.declare_parameter(spec.name, None, descriptor)
        if parameter.type_ != parameter.Type.NOT_SET:
            values[spec.name] = parameter.value
    if 'robot.joint_names' not in values:
        raise StartupError('robot.joint_names: missing; start the node with '
                           '--ros-args --params-file config/scara.yaml')
    try:
        return from_parameters(values)
    except ConfigError as error:
        raise StartupError(str(error)) from None


def declare_float(node: Node, name: str, default: float, description: str,
                  low: float, high: float) -> float:
    """Declare a double parameter with its range; a value outside it stops the node."""
    descriptor = ParameterDescriptor(
        type=ParameterType.PARAMETER_DOUBLE, description=description,
        floating_point_range=[FloatingPointRange(from_value=low, to_value=high)])
    try:
        value = node.declare_parameter(name, float(default), descriptor).value
    except Exception as error:  # rclpy raises several types for a bad override
        raise StartupError(f'{name}: {error}') from None
    return float(value)


def declare_floats(node: Node, name: str, default, description: str, size: int = 4,
                   minimum: float | None = None) -> list[float]:
    """Declare a read-only double[] parameter of ``size`` finite values (>= ``minimum``)."""
    descriptor = ParameterDescriptor(type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                                     description=description, read_only=True,
                                     dynamic_typing=True)
    try:
        value = node.declare_parameter(name, [float(v) for v in default], descriptor).value
        values = [float(v) for v in value]
    except Exception as error:  # a string or a bool where numbers belong
        raise StartupError(f'{name}: {error}') from None
    if size and len(values) != size:
        raise StartupError(f'{name} = {values}: expected {size} values in joint order')
    if not all(math.isfinite(v) for v in values):
        raise StartupError(f'{name} = {values}: not all finite')
    if minimum is not None and any(v < minimum for v in values):
        raise StartupError(f'{name} = {values}: every value must be >= {minimum:g}')
    return values


def declare_choice(node: Node, name: str, default: str, choices, description: str) -> str:
    """Declare a read-only string parameter that must be one of ``choices``."""
    listed = ' | '.join(choices)
    descriptor = ParameterDescriptor(type=ParameterType.PARAMETER_STRING, read_only=True,
                                     description=f'{description}: {listed}')
    try:
        value = node.declare_parameter(name, default, descriptor).value
    except Exception as error:
        raise StartupError(f'{name}: {error}') from None
    if value not in choices:
        raise StartupError(f'{name} = {value!r}: expected {listed}')
    return value


def declare_int(node: Node, name: str, default: int, description: str,
                low: int, high: int) -> int:
    """Declare a read-only integer parameter with its range."""
    descriptor = ParameterDescriptor(
        type=ParameterType.PARAMETER_INTEGER, description=description, read_only=True,
        integer_range=[IntegerRange(from_value=low, to_value=high, step=1)])
    try:
        return int(node.declare_parameter(name, int(default), descriptor).value)
    except Exception as error:
        raise StartupError(f'{name}: {error}') from None


def stamp_ns(stamp) -> int:
    """builtin_interfaces/Time as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def set_stamp(stamp, nanoseconds: int) -> None:
    """Write integer nanoseconds into a builtin_interfaces/Time in place."""
    stamp.sec, stamp.nanosec = divmod(nanoseconds, 1_000_000_000)


EXECUTORS = ('single', 'stream', 'events')


def make_executor(kind: str):
    """``single`` (rclpy's SingleThreadedExecutor), ``stream`` (StreamExecutor: stream nodes)
    or ``events`` (rclpy.experimental.EventsExecutor; only for measurements, DESIGN §4).
    $SCARA_EXECUTOR overrides ``kind`` (for benchmarks)."""
    kind = os.environ.get('SCARA_EXECUTOR') or kind
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    if kind == 'stream':
        return StreamExecutor()
    if kind != 'single':
        raise StartupError(f'SCARA_EXECUTOR = {kind!r}: expected {" | ".join(EXECUTORS)}')
    return SingleThreadedExecutor()


def run(node_factory: Callable[[], Node], args=None, executor: str = 'single') -> int:
    """Init rclpy, build the node, spin until SIGINT/SIGTERM, shut down cleanly.

    Returns the process exit code: 0 on a clean stop, 2 on a start-up error.
    """
    return run_nodes([node_factory], args, executor)


def run_nodes(node_factories, args=None, executor: str = 'stream',
              intra_process: bool = False) -> int:
    """Several nodes in one process on one executor (the container); as ``run``.

    With ``intra_process`` the nodes' own topics are delivered among them directly
    (scara_kinematics.intra_process) and over DDS only to outside subscribers.
    """
    rclpy.init(args=args)
    nodes: list[Node] = []
    try:
        for factory in node_factories:
            nodes.append(factory())
        if intra_process:
            wired = intra_process_connect(nodes)
            nodes[0].get_logger().info(f'intra-process delivery of {", ".join(wired)}')
        spinner = make_executor(executor)
        for node in nodes:
            spinner.add_node(node)
        spinner.spin()
    except StartupError as error:
        print(f'[ERROR] {error}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
