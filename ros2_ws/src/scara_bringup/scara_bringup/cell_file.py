"""A cell of arms (issue 37): the file that lists them, checked, and where each stands in
the cell's world frame. No rclpy here.

A cell file is YAML:

    cell:
      world_frame: world            # optional, 'world' by default
      arms:
        - name: left                # its namespace (/left) and tf prefix (left/)
          arm: seed                 # a preset of config/arms (optional)
          params_files: [mine.yaml] # layered after it (optional; relative to the file)
          base: {xyz: [0.0, 0.0, 0.0], rpy: [1.5707963267948966, 0.0, 0.0]}
          nodes: [reference, simulator, state]  # optional: only these of the arm's
                                    # nodes here (its controller runs elsewhere)

Each arm's parameter files are config/scara.yaml, its preset, then its own files, as
launch.sh layers them for one arm; ``base`` places its base frame in the world (m, rad,
URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll)). A bad file is refused in one line naming the
entry and why (CellError).
"""
from __future__ import annotations

import dataclasses
import math
import pathlib
import re
from typing import Any

import numpy as np
from scara_description.arms import UnknownArm, arm_file
from scara_description.core.description import rpy_matrix
from scara_description.core.rotations import rpy_quaternion

#: A name ROS takes as one namespace token (and tf as a frame prefix).
_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')
_KEYS = {'name', 'arm', 'params_files', 'base', 'nodes'}


class CellError(ValueError):
    """A cell file that cannot be run: one line, naming the entry and why."""


@dataclasses.dataclass(frozen=True)
class CellArm:
    """One arm of the cell: its name, parameter files (in order) and base pose."""

    name: str
    files: tuple[str, ...]
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    nodes: tuple[str, ...] | None = None  # those of the suite hosted here (None: all)

    @property
    def namespace(self) -> str:
        return f'/{self.name}'

    @property
    def frame_prefix(self) -> str:
        return f'{self.name}/'

    def base_in_world(self) -> np.ndarray:
        """4x4: the arm's base frame in the world frame."""
        transform = np.eye(4)
        transform[:3, :3] = rpy_matrix(*self.rpy)
        transform[:3, 3] = self.xyz
        return transform

    def base_quaternion(self) -> tuple[float, float, float, float]:
        return rpy_quaternion(*self.rpy)


@dataclasses.dataclass(frozen=True)
class Cell:
    world_frame: str
    arms: tuple[CellArm, ...]


def _vector(where: str, value: Any) -> tuple[float, float, float]:
    if isinstance(value, (str, bytes)) or not hasattr(value, '__len__') or len(value) != 3:
        raise CellError(f'{where} = {value!r}: expected 3 numbers')
    try:
        numbers = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise CellError(f'{where} = {value!r}: expected 3 numbers') from None
    if not all(math.isfinite(v) for v in numbers):
        raise CellError(f'{where} = {value!r}: not all finite')
    return numbers


def _arm(path: pathlib.Path, k: int, entry: Any, default: str, arms_dir) -> CellArm:
    where = f'{path}: cell.arms[{k}]'
    if not isinstance(entry, dict):
        raise CellError(f'{where}: expected a mapping (name, arm, params_files, base)')
    unknown = sorted(set(entry) - _KEYS)
    if unknown:
        raise CellError(f'{where}.{unknown[0]}: unknown key (expected one of '
                        f'{", ".join(sorted(_KEYS))})')
    name = entry.get('name')
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise CellError(f'{where}.name = {name!r}: expected a name like arm1 (a letter, then '
                        'letters, digits or _): it is the arm\'s namespace and tf prefix')
    where = f'{path}: arm {name!r}'
    files = [default]
    if entry.get('arm') is not None:
        try:
            files.append(arm_file(str(entry['arm']), arms_dir))
        except UnknownArm as error:
            raise CellError(f'{where}: arm {error}') from None
    extra = entry.get('params_files') or []
    if isinstance(extra, str) or not isinstance(extra, list):
        raise CellError(f'{where}: params_files = {extra!r}: expected a list of files')
    for item in extra:
        file = (path.parent / str(item)).resolve()
        if not file.is_file():
            raise CellError(f'{where}: params_files: {file}: no such file')
        files.append(str(file))
    base = entry.get('base') or {}
    if not isinstance(base, dict) or set(base) - {'xyz', 'rpy'}:
        raise CellError(f'{where}: base = {base!r}: expected {{xyz: [x, y, z], rpy: '
                        '[roll, pitch, yaw]}')
    return CellArm(name, tuple(files), _vector(f'{where}: base.xyz', base.get('xyz', [0] * 3)),
                   _vector(f'{where}: base.rpy', base.get('rpy', [0] * 3)),
                   _nodes(where, entry.get('nodes')))


def _nodes(where: str, given: Any) -> tuple[str, ...] | None:
    from .suite import HOSTABLE

    if given is None:
        return None
    keys = [node.key for node in HOSTABLE]
    if (isinstance(given, str) or not isinstance(given, list) or not given
            or any(n not in keys for n in given) or len(set(given)) != len(given)):
        raise CellError(f'{where}: nodes = {given!r}: expected a list of the suite\'s nodes '
                        f'({", ".join(keys)}), each at most once')
    return tuple(given)


def load_cell(path: str | pathlib.Path, default: str | pathlib.Path,
              arms_dir: str | pathlib.Path) -> Cell:
    """The cell of ``path``: its arms over ``default`` (config/scara.yaml) and the presets
    of ``arms_dir``. CellError says what is wrong, in one line."""
    import yaml

    path = pathlib.Path(path)
    try:
        document = yaml.safe_load(path.read_text(encoding='utf-8'))
    except OSError as error:
        raise CellError(f'{path}: cannot read ({error.strerror})') from None
    except yaml.YAMLError as error:
        mark = getattr(error, 'problem_mark', None)
        line = f'line {mark.line + 1}: ' if mark is not None else ''
        raise CellError(f'{path}: {line}not valid YAML') from None
    cell = document.get('cell') if isinstance(document, dict) else None
    if not isinstance(cell, dict):
        raise CellError(f'{path}: expected a mapping with a "cell:" block')
    world = cell.get('world_frame', 'world')
    if not isinstance(world, str) or not _NAME.fullmatch(world):
        raise CellError(f'{path}: cell.world_frame = {world!r}: expected a frame name')
    entries = cell.get('arms')
    if not isinstance(entries, list) or not entries:
        raise CellError(f'{path}: cell.arms: expected a list of one arm or more')
    arms = tuple(_arm(path, k, entry, str(default), arms_dir)
                 for k, entry in enumerate(entries))
    names = [arm.name for arm in arms]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise CellError(f'{path}: arm {twice[0]!r} named twice: each arm needs a namespace '
                        'of its own')
    if world in names:
        raise CellError(f'{path}: arm {world!r} has the world frame\'s name')
    return Cell(world, arms)
