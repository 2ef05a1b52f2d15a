"""Reading joint states by name (never by position in the message), checked."""
from __future__ import annotations

import numpy as np

from .checks import InputError, NonFiniteInput


class JointStateReader:
    """Maps a message's (names, values) into the robot's joint order.

    The permutation is cached for the last name list seen, so a stream with a
    fixed order costs one comparison per message.
    """

    def __init__(self, joint_names) -> None:
        self.joint_names = tuple(joint_names)
        self._names: tuple[str, ...] | None = None
        self._order: np.ndarray | None = None

    def order(self, names) -> np.ndarray:
        """Index of each robot joint in ``names``, or InputError naming what is wrong."""
        names = tuple(names)
        if names == self._names:
            return self._order
        index = {}
        for i, name in enumerate(names):
            if name in index:
                raise InputError(f'joint {name!r} appears twice in name')
            index[name] = i
        missing = [n for n in self.joint_names if n not in index]
        if missing:
            raise InputError(f'joints {missing} missing from name {list(names)}')
        unknown = [n for n in names if n not in self.joint_names]
        if unknown:
            raise InputError(f'unknown joints {unknown} in name (expected '
                             f'{list(self.joint_names)})')
        self._order = np.array([index[n] for n in self.joint_names])
        self._names = names
        return self._order

    def read(self, names, position, velocity=()) -> tuple[np.ndarray, np.ndarray | None]:
        """(q, qd) in joint order; qd is None when ``velocity`` is empty. InputError if bad."""
        order = self.order(names)
        count = len(self._names)
        if len(position) != count:
            raise InputError(f'position has {len(position)} values for {count} names')
        q = np.asarray(position, dtype=float)[order]
        if not np.isfinite(q).all():
            raise NonFiniteInput(f'position {q.tolist()} is not finite')
        if len(velocity) == 0:
            return q, None
        if len(velocity) != count:
            raise InputError(f'velocity has {len(velocity)} values for {count} names')
        qd = np.asarray(velocity, dtype=float)[order]
        if not np.isfinite(qd).all():
            raise NonFiniteInput(f'velocity {qd.tolist()} is not finite')
        return q, qd
