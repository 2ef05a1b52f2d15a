"""The robot's parameters on a node: ``robot.*`` declared read-only, with descriptors,
and validated into the one RobotDescription every node of the suite is built on."""
from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.node import Node
from scara_runtime.parameters import parameter_error

from .core.description import PARAMETERS, ConfigError, RobotDescription, from_parameters

_TYPES = {
    'string': ParameterType.PARAMETER_STRING,
    'string[]': ParameterType.PARAMETER_STRING_ARRAY,
    'double[]': ParameterType.PARAMETER_DOUBLE_ARRAY,
}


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
        raise parameter_error(node, 'robot.joint_names: missing: no parameter file given '
                              'describes the robot (config/scara.yaml does)')
    try:
        return from_parameters(values)
    except ConfigError as error:
        raise parameter_error(node, str(error)) from None
