"""Joint position limits: the suite's one check against them, with one named tolerance.

IK solutions, trajectories, profiles and the batch solvers all ask ``JointLimits``;
a value computed exactly at a limit (an IK solution at the rail's end, say) may
come out a rounding error beyond it, so LIMIT_TOLERANCE is allowed on either side.
No rclpy import here.
"""
from __future__ import annotations

import dataclasses

import numpy as np

#: How far (m | rad) outside a position limit a value still counts as within it.
LIMIT_TOLERANCE = 1e-9


@dataclasses.dataclass(frozen=True, eq=False)
class JointLimits:
    """Lower and upper position limits in joint order (m | rad), with the joint names."""

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self) -> None:
        # plain floats for the scalar hot path (one IK solution: no numpy call)
        object.__setattr__(self, '_bounds', tuple(zip(self.lower.tolist(),
                                                      self.upper.tolist())))

    def contains(self, q) -> bool:
        """True when every joint of one configuration ``q`` lies within its limits."""
        values = q.tolist() if isinstance(q, np.ndarray) else q
        return all(lo - LIMIT_TOLERANCE <= v <= hi + LIMIT_TOLERANCE
                   for v, (lo, hi) in zip(values, self._bounds))

    def outside(self, q) -> np.ndarray:
        """Boolean mask of the joints outside their limits; ``q`` is (..., 4)."""
        q = np.asarray(q, dtype=float)
        return (q < self.lower - LIMIT_TOLERANCE) | (q > self.upper + LIMIT_TOLERANCE)

    def violations(self, q) -> str:
        """The joints of one configuration outside their limits, in words ('' if none)."""
        q = np.asarray(q, dtype=float)
        return ', '.join(f'{self.names[k]} = {q[k]:.6g} outside [{self.lower[k]:g}, '
                         f'{self.upper[k]:g}]' for k in np.flatnonzero(self.outside(q)))

    def first_violation(self, rows, what: str = 'points') -> str | None:
        """The first row of ``rows`` (n x 4) with a joint outside its limits, in words."""
        outside = np.argwhere(self.outside(rows))
        if not len(outside):
            return None
        k, j = outside[0]
        return (f'{what}[{k}] {self.names[j]} = {rows[k][j]:.6g} outside the limits '
                f'[{self.lower[j]:g}, {self.upper[j]:g}]')
