"""The arm presets: ``config/arms/NAME.yaml``, each a ROS 2 parameter file layered over
``config/scara.yaml`` (the seed's), with a comment saying where its numbers come from.
No rclpy here.
"""
from __future__ import annotations

import pathlib


class UnknownArm(ValueError):
    """No preset of that name: the message lists those there are."""


def arm_names(directory: str | pathlib.Path) -> list[str]:
    """The presets in ``directory``, sorted."""
    return sorted(path.stem for path in pathlib.Path(directory).glob('*.yaml'))


def arm_file(name: str, directory: str | pathlib.Path) -> str:
    """The file of preset ``name`` in ``directory``; UnknownArm names the choices."""
    names = arm_names(directory)
    if name not in names:
        raise UnknownArm(f'{name!r}: no such arm preset (config/arms has '
                         f'{", ".join(names) or "none"})')
    return str(pathlib.Path(directory) / f'{name}.yaml')
