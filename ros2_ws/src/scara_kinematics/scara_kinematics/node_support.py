"""What every node of the suite shares: the robot from ROS parameters, and main().

This is the ROS side (it imports rclpy); the core modules never import it.
"""
from __future__ import annotations

import sys
from typing import Callable

import rclpy
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from .description import PARAMETERS, ConfigError, RobotDescription, from_parameters

_TYPES = {
    'string': ParameterType.PARAMETER_STRING,
    'string[]': ParameterType.PARAMETER_STRING_ARRAY,
    'double[]': ParameterType.PARAMETER_DOUBLE_ARRAY,
}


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


def run(node_factory: Callable[[], Node], args=None) -> int:
    """Init rclpy, build the node, spin until SIGINT/SIGTERM, shut down cleanly.

    Returns the process exit code: 0 on a clean stop, 2 on a start-up error.
    """
    rclpy.init(args=args)
    node = None
    try:
        node = node_factory()
        rclpy.spin(node)
    except StartupError as error:
        print(f'[ERROR] {error}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
