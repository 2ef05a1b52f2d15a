"""Parameter schemas: each node's parameters declared once, as data. No rclpy import here.

A ``Parameter`` holds what generate_parameter_library's ``*_parameters.yaml`` holds for
ros2_controllers: name, type, default, unit, range or choices, description, and whether
it is read-only or live (``ros2 param set`` takes effect from the next message or tick).
A ``NodeSchema`` is one node's list, with the shared blocks it includes (the lifecycle's
and /diagnostics' parameters). From it:

- the node declares (``scara_runtime.parameters.declare``: descriptor, range, check);
- ``launch.sh --print-params`` comments each value with its unit and meaning;
- ``docs/parameters.md`` and the commented defaults of ``config/scara.yaml`` are written
  (``scripts/generate_parameters.py``; a test fails when either is stale);
- the launch file and ``launch.sh`` take their choices (profiles, modes) from it.

The robot's own parameters (``robot.*``, read by every node) are the description's
(``scara_description.core.description.PARAMETERS``).
"""
from __future__ import annotations

import dataclasses
from typing import Any, Iterator

from .realtime import MAX_PRIORITY

TYPES = ('double', 'double[]', 'int', 'bool', 'string')


@dataclasses.dataclass(frozen=True)
class Parameter:
    """One parameter of a node.

    ``default`` is the value declared, or None where it is derived at start-up
    (``derived`` says from what, e.g. ``robot.initial_positions``). ``low``/``high``
    bound a double or an int; ``minimum`` bounds every element of a double[] of ``size``
    elements (0: any number). ``when`` names the case in which the node declares it
    at all (e.g. ``profile quintic``). A name may hold ``{joint}``: one parameter per
    joint of the robot, named by ``robot.joint_names``.
    """

    name: str
    type: str
    default: Any
    description: str
    unit: str = ''
    low: float | None = None
    high: float | None = None
    minimum: float | None = None
    size: int = 4
    choices: tuple[str, ...] = ()
    live: bool = False
    derived: str = ''
    when: str = ''

    def __post_init__(self) -> None:
        if self.type not in TYPES:
            raise ValueError(f'{self.name}: type {self.type!r} is not one of {TYPES}')
        if self.type in ('int', 'bool', 'string') and self.live and not self.choices:
            raise ValueError(f'{self.name}: only doubles, arrays and choices can be live')
        if self.type in ('double', 'int') and (self.low is None or self.high is None):
            raise ValueError(f'{self.name}: a {self.type} needs its range (low, high)')
        if self.default is None and not self.derived:
            raise ValueError(f'{self.name}: no default, and not said what it derives from')

    @property
    def descriptor_text(self) -> str:
        """The description as the ParameterDescriptor carries it (with the unit)."""
        return f'{self.description} ({self.unit})' if self.unit else self.description

    @property
    def constraints(self) -> str:
        """Its range or choices in words, '' when it has none."""
        if self.choices:
            return ' | '.join(self.choices)
        if self.type == 'int':
            return f'[{int(self.low)}, {int(self.high)}]'
        if self.low is not None:
            return f'[{self.low:g}, {self.high:g}]'
        if self.type == 'double[]':
            parts = ([f'{self.size} values'] if self.size else ['any length']) + (
                [f'each >= {self.minimum:g}'] if self.minimum is not None else [])
            return ', '.join(parts)
        return ''

    def names(self, joints: tuple[str, ...] | list[str] = ()) -> list[str]:
        """The parameter's names: one, or one per joint for a ``{joint}`` name."""
        if '{joint}' in self.name:
            return [self.name.format(joint=joint) for joint in joints]
        return [self.name]


@dataclasses.dataclass(frozen=True)
class NodeSchema:
    """A node's parameters: its own and those of the shared blocks it includes."""

    node: str
    summary: str
    own: tuple[Parameter, ...]
    includes: tuple['NodeSchema', ...] = ()

    def __post_init__(self) -> None:
        names = [p.name for p in self.parameters]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f'{self.node}: declared twice: {twice}')

    @property
    def parameters(self) -> tuple[Parameter, ...]:
        return self.own + tuple(p for block in self.includes for p in block.parameters)

    def __iter__(self) -> Iterator[Parameter]:
        return iter(self.parameters)

    def __getitem__(self, name: str) -> Parameter:
        for parameter in self.parameters:
            if parameter.name == name:
                return parameter
        raise KeyError(f'{self.node} has no parameter {name!r}')

    def live(self) -> tuple[str, ...]:
        """The names of its live parameters (a ``{joint}`` name as it stands)."""
        return tuple(p.name for p in self.parameters if p.live)


#: The managed nodes' own (scara_runtime.lifecycle).
LIFECYCLE = NodeSchema('lifecycle', 'every managed node', (
    Parameter('autostart', 'bool', True,
              'configure and activate at start; false: wait, unconfigured, for a lifecycle '
              'manager'),
    Parameter('realtime_priority', 'int', 0,
              'SCHED_FIFO priority (1-99) of this node\'s process on the wall clock, so that '
              'a loop split over processes is not kept waiting by other work; 0: the normal '
              'scheduler. Needs CAP_SYS_NICE (root) or an rtprio limit; not applied under '
              'use_sim_time', low=0, high=MAX_PRIORITY),
))

#: Every node that reports on /diagnostics (scara_runtime.diagnostics).
DIAGNOSTICS = NodeSchema('diagnostics', 'every node', (
    Parameter('diagnostics.period', 'double', 1.0,
              'time between two /diagnostics reports (steady clock)', unit='s',
              low=0.1, high=60.0),
))
