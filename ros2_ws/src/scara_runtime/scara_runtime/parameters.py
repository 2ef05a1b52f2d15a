"""Node parameters: declared once with descriptors, either read-only or live.

Each node declares from its schema (``scara_runtime.parameter_schema``): ``declare(node,
SCHEMA['name'])`` gives the parameter its type, descriptor, range or choices and check.

A read-only parameter is fixed for the node's life: ``ros2 param set`` is refused
by rclpy with the reason. A live one is validated before it takes effect: the
node's settings are one frozen object, rebuilt from the parameters by a ROS-free
``build(values)`` of the node's core (ValueError says what is wrong), and
swapped in whole once every value is set (``LiveSettings``). A node reads
``settings.current`` at the top of each message or tick, so a change applies
from the next one, as ``try_get_params`` does in ros2_controllers.
"""
from __future__ import annotations

import ipaddress
import math
import re
from typing import Any, Callable, Generic, Iterable, Mapping, TypeVar

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
from rclpy.exceptions import ParameterException
from rclpy.node import Node

from .parameter_schema import Parameter
from .startup import StartupError

Settings = TypeVar('Settings')
_NAMED = re.compile(r'([A-Za-z_][\w.]*)')  # the parameter a check's message starts with


def parameter_error(node: Node, message: str, name: str | None = None) -> StartupError:
    """A StartupError for ``node`` about parameter ``name`` (by default: the one that
    ``message`` starts with), so that ``run`` can say where the value came from."""
    if name is None:
        match = _NAMED.match(message)
        name = match[1] if match else None
    return StartupError(message, name, node.get_fully_qualified_name())


def _declare(node: Node, name: str, default, descriptor: ParameterDescriptor):
    try:
        return node.declare_parameter(name, default, descriptor).value
    except (ParameterException, TypeError, ValueError) as error:  # a bad override
        text = str(error)
        text = text[:-len(name) - 2] if text.endswith(f': {name}') else text  # rclpy's tail
        raise parameter_error(node, f'{name}: {text}', name) from None


def declare_float(node: Node, name: str, default: float, description: str,
                  low: float, high: float, *, live: bool = False) -> float:
    """Declare a double parameter in [low, high] (rclpy refuses values outside it)."""
    descriptor = ParameterDescriptor(
        type=ParameterType.PARAMETER_DOUBLE, description=description, read_only=not live,
        floating_point_range=[FloatingPointRange(from_value=low, to_value=high)])
    return float(_declare(node, name, float(default), descriptor))


def declare_floats(node: Node, name: str, default, description: str, size: int = 4,
                   minimum: float | None = None, *, live: bool = False) -> list[float]:
    """Declare a double[] parameter of ``size`` finite values (>= ``minimum``)."""
    constraints = ', '.join(
        ([f'{size} values in joint order'] if size else [])
        + ([f'each >= {minimum:g}'] if minimum is not None else []))
    descriptor = ParameterDescriptor(type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                                     description=description, read_only=not live,
                                     additional_constraints=constraints,
                                     dynamic_typing=True)  # [0, 1] in YAML is an int[]
    value = _declare(node, name, [float(v) for v in default], descriptor)
    if isinstance(value, (str, bytes, bool)) or not hasattr(value, '__iter__'):
        raise parameter_error(node, f'{name} = {value!r}: expected an array of numbers', name)
    try:  # dynamic typing: a YAML [0, 1] is an int[], a bad file may give anything
        values = [float(v) for v in value]
    except (TypeError, ValueError):
        raise parameter_error(node, f'{name} = {list(value)!r}: expected numbers',
                              name) from None
    problem = (f'expected {size} values in joint order' if size and len(values) != size else
               'not all finite' if not all(map(math.isfinite, values)) else
               f'every value must be >= {minimum:g}'
               if minimum is not None and any(v < minimum for v in values) else None)
    if problem is not None:
        raise parameter_error(node, f'{name} = {values}: {problem}', name)
    return values


def declare_choice(node: Node, name: str, default: str, choices, description: str, *,
                   live: bool = False) -> str:
    """Declare a string parameter that must be one of ``choices``."""
    listed = ' | '.join(choices)
    descriptor = ParameterDescriptor(type=ParameterType.PARAMETER_STRING, read_only=not live,
                                     description=f'{description}: {listed}',
                                     additional_constraints=f'one of {listed}')
    value = _declare(node, name, default, descriptor)
    if value not in choices:
        raise parameter_error(node, f'{name} = {value!r}: expected {listed}', name)
    return value


def declare_string(node: Node, name: str, default: str, description: str) -> str:
    """Declare a read-only string parameter."""
    descriptor = ParameterDescriptor(type=ParameterType.PARAMETER_STRING, read_only=True,
                                     description=description)
    return _declare(node, name, default, descriptor)


def declare_host(node: Node, spec: Parameter, exposed: str) -> str:
    """Declare the read-only ``host`` a server listens on (``spec``: default 127.0.0.1,
    loopback); an address that is not loopback is allowed, with a warning that
    ``exposed``."""
    host = declare_string(node, spec.name, spec.default, spec.descriptor_text)
    try:
        loopback = ipaddress.ip_address(host).is_loopback
    except ValueError:
        raise parameter_error(node, f'host = {host!r}: expected an IP address', 'host') from None
    if not loopback:
        node.get_logger().warning(f'listening on {host}: {exposed} (default 127.0.0.1)')
    return host


def declare_bool(node: Node, name: str, default: bool, description: str) -> bool:
    """Declare a read-only boolean parameter."""
    descriptor = ParameterDescriptor(type=ParameterType.PARAMETER_BOOL, read_only=True,
                                     description=description)
    return bool(_declare(node, name, bool(default), descriptor))


def declare_int(node: Node, name: str, default: int, description: str,
                low: int, high: int) -> int:
    """Declare a read-only integer parameter in [low, high]."""
    descriptor = ParameterDescriptor(
        type=ParameterType.PARAMETER_INTEGER, description=description, read_only=True,
        integer_range=[IntegerRange(from_value=low, to_value=high, step=1)])
    return int(_declare(node, name, int(default), descriptor))


_MISSING = object()


def declare(node: Node, spec: Parameter, default: Any = _MISSING, *, name: str | None = None,
            live: bool | None = None) -> Any:
    """Declare ``spec`` on ``node`` and return its value, checked.

    ``default`` replaces the schema's where it is derived at start-up (``spec.derived``);
    ``name`` is the concrete name of a ``{joint}`` parameter; ``live`` overrides whether
    it is live (a profile's parameters are live only while that profile runs).
    """
    name = spec.name if name is None else name
    value = spec.default if default is _MISSING else default
    if value is None:
        raise ValueError(f'{name}: derived from {spec.derived}: the node must give it')
    live = spec.live if live is None else live
    text = spec.descriptor_text
    if spec.choices:
        return declare_choice(node, name, value, spec.choices, text, live=live)
    if spec.type == 'double':
        return declare_float(node, name, value, text, spec.low, spec.high, live=live)
    if spec.type == 'double[]':
        return declare_floats(node, name, value, text, spec.size, spec.minimum, live=live)
    if spec.type == 'int':
        return declare_int(node, name, value, text, spec.low, spec.high)
    if spec.type == 'bool':
        return declare_bool(node, name, value, text)
    return declare_string(node, name, value, text)


class LiveSettings(Generic[Settings]):
    """A node's live parameters as one frozen settings object, swapped in whole.

    ``build(values)`` (the node core's constructor of its settings, ROS-free) gets
    ``{name: value}`` of every name in ``names`` and raises ValueError for a bad
    combination: a ``param set`` is then refused with that reason and the old
    settings stay in force. ``on_change(settings)`` runs after each swap.
    """

    def __init__(self, node: Node, names: Iterable[str],
                 build: Callable[[Mapping[str, Any]], Settings],
                 on_change: Callable[[Settings], None] | None = None) -> None:
        self._node = node
        self._names = tuple(names)
        self._build = build
        self._on_change = on_change
        try:
            self.current: Settings = build(self._values())
        except ValueError as error:
            raise parameter_error(node, str(error)) from None
        node.add_on_set_parameters_callback(self._validate)
        node.add_post_set_parameters_callback(self._swap)

    def _values(self, changes=()) -> dict[str, Any]:
        values = {name: self._node.get_parameter(name).value for name in self._names}
        values.update((p.name, p.value) for p in changes if p.name in values)
        return values

    def _validate(self, parameters) -> SetParametersResult:
        if not any(p.name in self._names for p in parameters):
            return SetParametersResult(successful=True)
        try:
            self._build(self._values(parameters))
        except ValueError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _swap(self, parameters) -> None:
        if not any(p.name in self._names for p in parameters):
            return
        self.current = self._build(self._values())
        changed = ', '.join(f'{p.name} = {p.value!r}' for p in parameters
                            if p.name in self._names)
        self._node.get_logger().info(f'parameters set: {changed}')
        if self._on_change is not None:
            self._on_change(self.current)
