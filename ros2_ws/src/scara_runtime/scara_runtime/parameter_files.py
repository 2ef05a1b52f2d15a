"""ROS 2 parameter files as rcl reads them, for the one-line answers about them.

Which blocks of a file apply to a node (``/**``, ``/*``, a full name, with rcl's
wildcards), the values a node gets from several files (later files win, as ROS
applies several ``--params-file`` arguments), and the file and line that set a
value. ``rcl_error_line`` turns rcl's multi-part error text into one line. No
rclpy import here.
"""
from __future__ import annotations

import os
import re
from typing import Any, Iterable, Sequence

import yaml


_PARAMS = 'ros__parameters'


class ParameterFileError(ValueError):
    """A parameter file is missing, unreadable or malformed; the message is one line."""


def _not_yaml(path: str, error: Exception) -> str:
    """``PATH: line N: not valid YAML (problem)``: PyYAML's (or the decoder's) error in one
    line."""
    mark = getattr(error, 'problem_mark', None) or getattr(error, 'context_mark', None)
    where = '' if mark is None else f'line {mark.line + 1}: '
    problem = getattr(error, 'problem', None) or ' '.join(str(error).split())
    return f'{path}: {where}not valid YAML ({problem})'


def check_readable(path: str) -> None:
    """ParameterFileError (``PATH: no such file`` or why it cannot be read) unless ``path``
    is a readable file."""
    if not os.path.exists(path):
        raise ParameterFileError(f'{path}: no such file')
    if os.path.isdir(path):
        raise ParameterFileError(f'{path}: cannot read (is a directory)')
    try:
        with open(path, 'rb'):
            pass
    except OSError as error:
        raise ParameterFileError(f'{path}: cannot read ({error.strerror})') from None


def params_file_arguments(argv: Sequence[str]) -> list[str]:
    """The files of every ``--params-file FILE`` among the ROS arguments of ``argv``."""
    files, ros = [], False
    for k, arg in enumerate(argv):
        if arg == '--ros-args':
            ros = True
        elif arg == '--':
            ros = False
        elif ros and arg == '--params-file' and k + 1 < len(argv):
            files.append(argv[k + 1])
    return files


def _name_pattern(key: str) -> re.Pattern:
    """rcl's node-name keys: '/**' any number of tokens, '/*' one, a leading '/' added."""
    key = key if key.startswith('/') else '/' + key
    parts = []
    for token in key.strip('/').split('/'):
        if token == '**':
            parts.append(r'(?:/[^/]+)*')
        else:
            parts.append('/' + re.escape(token).replace(r'\*', '[^/]*'))
    return re.compile(''.join(parts) + '$')


def applies(key: str, node: str) -> bool:
    """True when the block ``key`` of a parameter file applies to the node named ``node``
    (fully qualified, e.g. /scara/computed_torque_controller)."""
    return bool(_name_pattern(str(key)).match(node))


def _load(path: str) -> yaml.Node | None:
    check_readable(path)
    try:
        with open(path, encoding='utf-8') as stream:
            return yaml.compose(stream)
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        raise ParameterFileError(_not_yaml(path, error)) from None


def _flatten(node: yaml.Node, prefix: str, out: dict) -> None:
    for key, value in node.value:
        name = f'{prefix}{key.value}'
        if isinstance(value, yaml.MappingNode):
            _flatten(value, name + '.', out)
        else:
            out[name] = value


def located_parameters(files: Iterable[str], node: str) -> dict[str, tuple[Any, str, int]]:
    """``{name: (value, file, line)}`` of what ``files`` give the node ``node``, layered
    in order (later files, and later blocks of one file, win)."""
    found: dict[str, tuple[Any, str, int]] = {}
    for path in files:
        document = _load(path)
        if not isinstance(document, yaml.MappingNode):
            continue
        for key, block in document.value:
            if not applies(key.value, node) or not isinstance(block, yaml.MappingNode):
                continue
            for inner_key, params in block.value:
                if inner_key.value != _PARAMS or not isinstance(params, yaml.MappingNode):
                    continue
                flat: dict[str, yaml.Node] = {}
                _flatten(params, '', flat)
                for name, value in flat.items():
                    found[name] = (yaml.safe_load(yaml.serialize(value)), path,
                                   value.start_mark.line + 1)
    return found


def where_set(files: Iterable[str], node: str, name: str) -> str | None:
    """``FILE:LINE`` of the last file that sets parameter ``name`` for ``node``, or None."""
    try:
        found = located_parameters(files, node).get(name)
    except ParameterFileError:
        return None
    return None if found is None else f'{found[1]}:{found[2]}'


_RCL_FILE = re.compile(r"Couldn't parse params file: '--params-file (?P<file>.*?)'\. "
                       r"Error: (?P<reason>.*)", re.S)
_RCL_LINE = re.compile(r'[.,]? *(?:Error at line|near line) (?P<line>\d+)')
_RCL_WHERE = re.compile(r',? at /\S+:\d+')


def rcl_error_line(text: str) -> str:
    """One line from an rcl error (rclpy's RCLError text): the parameter file and its line
    where rcl names them, the reason, without rcl's source locations."""
    text = _RCL_WHERE.sub('', str(text)).replace('failed to initialize rcl: ', '')
    text = ' '.join(text.split())
    match = _RCL_FILE.search(text)
    if match is None:
        return f'bad ROS arguments: {text}'
    reason = match['reason'].strip()
    if reason.startswith('Error parsing a event'):  # rcl's word for a YAML syntax error
        try:
            _load(match['file'])
        except ParameterFileError as error:  # PyYAML says what the syntax error is
            detail = str(error).split('not valid YAML ', 1)[-1]
            reason = reason.replace('Error parsing a event', f'not valid YAML {detail}')
    line = _RCL_LINE.search(reason)
    if line is not None:
        reason = (reason[:line.start()] + reason[line.end():]).strip(' .,')
        return f"{match['file']}:{line['line']}: {reason}"
    if reason.startswith('Error opening YAML file'):
        return f"{match['file']}: cannot read"
    return f"{match['file']}: {reason.rstrip('.')}"


def robot_parameter_file(description, header: Sequence[str] = ()) -> str:
    """The text of a parameter file in the format of config/scara.yaml: a ``/**`` block
    with the description's ``robot.*`` parameters (``header`` lines become comments)."""
    nested: dict[str, Any] = {}
    for name, value in description.to_parameters().items():
        node = nested
        *parents, leaf = name.split('.')
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    body = yaml.safe_dump({'/**': {_PARAMS: nested}}, default_flow_style=None,
                          sort_keys=False, width=100)
    return ''.join(f'# {line}\n' if line else '#\n' for line in header) + body
