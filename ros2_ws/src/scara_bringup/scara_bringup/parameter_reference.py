"""The suite's parameters as people read them, written from the schemas (no rclpy).

One source, three readers: ``docs/parameters.md`` (``markdown``), the commented node
defaults at the end of ``config/scara.yaml`` (``commented_defaults``), and
``launch.sh --print-params`` (``parameter_file``: the values a node ends up with, each
commented with its unit, range and whether it is live). scripts/generate_parameters.py
writes the first two; a test fails when either is stale.
"""
from __future__ import annotations

import math
from typing import Any, Iterable, Mapping

from scara_description.core.description import PARAMETERS as ROBOT, RobotDescription
from scara_runtime.parameter_schema import DIAGNOSTICS, LIFECYCLE, NodeSchema, Parameter

from .suite import HOSTABLE

SHARED = (LIFECYCLE, DIAGNOSTICS)
_SPECIAL = set(':#{}[],&*!|>\'"%@`~')


def derived_default(parameter: Parameter, schema: NodeSchema, robot: RobotDescription) -> Any:
    """The value a derived default takes with ``robot`` (None: it is not a value to set)."""
    values = {'robot.initial_positions': robot.initial_positions,
              'robot.friction.viscous': robot.viscous, 'robot.friction.coulomb': robot.coulomb}
    if parameter.derived in values:
        return [float(v) for v in values[parameter.derived]]
    if parameter.derived == '2 / rate_hz':
        return 2.0 / schema['rate_hz'].default
    return None


def yaml_value(value: Any) -> str:
    """``value`` as a ROS 2 parameter file writes it, in flow style."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        # float(): numpy's floats are floats too, but their repr says np.float64(...)
        return repr(float(value)) if math.isfinite(value) else '.nan'
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        plain = (value and value.strip() == value and not any(c in _SPECIAL for c in value)
                 and value.lower() not in ('true', 'false', 'yes', 'no', 'null', 'on', 'off'))
        return value if plain else "'" + value.replace("'", "''") + "'"
    if value is None:
        return 'null'
    return '[' + ', '.join(yaml_value(v) for v in value) + ']'


def note(parameter: Parameter) -> str:
    """Unit, range or choices, live, and when: the comment beside a value."""
    parts = [parameter.unit, parameter.constraints if parameter.type != 'double[]' or
             parameter.minimum is not None or parameter.size != 4 else '']
    parts += ['live' if parameter.live else '']
    parts += [f'with {parameter.when}' if parameter.when else '']
    parts += [f'default {parameter.derived}' if parameter.derived else '']
    return '; '.join(p for p in parts if p)


def _nested(items: Iterable[tuple[str, Any]]) -> dict:
    tree: dict = {}
    for name, leaf in items:
        *path, last = name.split('.')
        place = tree
        for key in path:
            place = place.setdefault(key, {})
        place[last] = leaf
    return tree


def _lines(tree: dict, indent: int) -> list[str]:
    lines = []
    for key, value in tree.items():
        if isinstance(value, dict):
            lines.append(' ' * indent + f'{key}:')
            lines += _lines(value, indent + 2)
        else:
            text, comment = value
            line = ' ' * indent + f'{key}: {text}'
            lines.append(f'{line:<36}  # {comment}' if comment else line)
    return lines


def schema_of(node_name: str) -> NodeSchema | None:
    """The schema of the suite's node ``node_name`` (its last name component)."""
    for node in HOSTABLE:
        schema = node.schema()
        if schema.node == node_name.rsplit('/', 1)[-1]:
            return schema
    return None


def parameter_file(values: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """``{node full name: {parameter: value}}`` as a parameter file, each value commented
    from its schema (the robot's from the description's table)."""
    robot = {spec.name: spec for spec in ROBOT}
    lines = []
    for node, parameters in values.items():
        schema = schema_of(node)
        notes = {}
        for parameter in schema or ():
            for name in parameter.names(parameters.get('robot.joint_names', ())):
                notes[name] = note(parameter)
        for name, spec in robot.items():
            notes[name] = spec.description
        lines += [f'{node}:', '  ros__parameters:']
        lines += _lines(_nested((name, (yaml_value(value), notes.get(name, '')))
                                for name, value in parameters.items()), 4)
    return lines


def _default_items(schema: NodeSchema, robot: RobotDescription, own_only: bool = True):
    for parameter in schema.own if own_only else schema.parameters:
        value = parameter.default
        if value is None:
            value = derived_default(parameter, schema, robot)
            if value is None:
                continue
        for name in parameter.names(robot.joint_names):
            yield name, (yaml_value(value), note(parameter))


def commented_defaults(robot: RobotDescription) -> list[str]:
    """Every node's own parameters with their defaults, commented out, for the end of
    config/scara.yaml."""
    lines = []
    for node in HOSTABLE:
        schema = node.schema()
        lines += [f'# /**/{schema.node}:', '#   ros__parameters:']
        lines += ['# ' + line for line in _lines(
            _nested(_default_items(schema, robot)), 4)]
        lines.append('#')
    lines += ['# Every managed node (simulator, reference, controller, state publisher), and '
              'every node:', '# /**:', '#   ros__parameters:']
    for block in SHARED:
        lines += ['# ' + line for line in _lines(_nested(_default_items(block, robot)), 4)]
    return lines


def _cell(text: str) -> str:
    return text.replace('|', '\\|')


def _table(parameters: Iterable[Parameter], schema: NodeSchema,
           robot: RobotDescription) -> list[str]:
    lines = ['| parameter | type | default | unit | range or choices | set | description |',
             '|---|---|---|---|---|---|---|']
    for parameter in parameters:
        default = parameter.default
        shown = (f'`{yaml_value(default)}`' if default is not None else
                 f'{parameter.derived}' + (
                     f' (`{yaml_value(derived_default(parameter, schema, robot))}`)'
                     if derived_default(parameter, schema, robot) is not None else ''))
        description = parameter.description + (
            f' (declared with {parameter.when})' if parameter.when else '')
        lines.append(' | '.join([
            f'| `{parameter.name}`', parameter.type, _cell(shown), _cell(parameter.unit),
            _cell(parameter.constraints), 'live' if parameter.live else 'read-only',
            _cell(description)]) + ' |')
    return lines


def markdown(robot: RobotDescription) -> list[str]:
    """docs/parameters.md."""
    lines = [
        '# Parameters',
        '',
        'Every parameter of every node, from the schemas the nodes declare from',
        '(`scara_runtime.parameter_schema`; each package\'s `core/parameters.py`). Written',
        'by `scripts/generate_parameters.py`: do not edit; a test fails when this page or',
        'the commented defaults of `config/scara.yaml` are stale.',
        '',
        '*Read-only* parameters are fixed for the node\'s life (`ros2 param set` is refused',
        'with the reason); *live* ones are checked, then take effect from the next message',
        'or tick. A bad value stops the node at start with one line naming the parameter',
        'and the file it came from. `{joint}` stands for each of `robot.joint_names`.',
        '`scripts/launch.sh --print-params` prints what each node ends up with.',
        '',
        '## The robot: every node',
        '',
        'From `config/scara.yaml` (DESIGN §2), read-only, in joint order.',
        '',
        '| parameter | type | length | description |',
        '|---|---|---|---|',
    ]
    for spec in ROBOT:
        lines.append(f'| `{spec.name}` | {spec.kind} | {spec.length or ""} | '
                     f'{_cell(spec.description)}{"" if spec.required else " (optional)"} |')
    for node in HOSTABLE:
        schema = node.schema()
        shared = [block for block in SHARED if block in schema.includes]
        lines += ['', f'## {schema.node}', '', f'`{node.package} {node.executable}`: '
                  f'{schema.summary}.' + (' Also: ' + ', '.join(
                      f'[{block.node}](#{block.node})' for block in shared) + '.'
                      if shared else ''), '']
        lines += _table(schema.own, schema, robot)
    for block in SHARED:
        users = [n.executable for n in HOSTABLE if block in n.schema().includes]
        lines += ['', f'## {block.node}', '', f'Shared by {", ".join(users)}.', '']
        lines += _table(block.own, block, robot)
    return lines
