"""Workspace, manipulability and condition-number maps from the batch FK and Jacobian.

Configurations are drawn uniformly inside the joint limits (seeded). For each the
tool position comes from ``forward_batch`` and the Jacobian from ``jacobian_batch``;
the task Jacobian Jr is its (vx, vy, vz, wy) rows, whose determinant is a2 sin theta2
(DESIGN §1), so the arm is singular where sin theta2 = 0. Measures:
- manipulability w = |det Jr| (m^3/rad: the task rows are square), and the
  positional one sqrt(det(Jv Jv^T)) of the rows (vx, vy, vz);
- the condition number of Jr with its angular row scaled by the forearm length L
  (so that the four rows share the unit m/s: cond depends on that choice, and L is
  the arm's own length scale), infinite at a singularity.
Maps are 2-D histograms: in the arm plane (x0, z0), the section along the quill
(x0, y0), and over the joint plane (theta2, theta3), each cell holding the count of
configurations, the largest manipulability and the smallest condition number met.
Any other arm of the class: its task rows (core.singularity: the plane across u, the
height, the turn), the angular row scaled by the sum of its link lengths |a_k|, the arm
plane the two axes of frame 0 across u, the section one of them and u's, the joint plane
its first two revolute joints, the spans the box of its tool over a grid of its limits,
near singular below 1 % of its largest |det Jr|.
No rclpy import here.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .batch import forward_batch, jacobian_batch
from .model import KinematicModel

_CHUNK = 100_000
_TASK = [0, 1, 2, 4]


@dataclasses.dataclass
class Map:
    """One 2-D map: bin edges, and per cell count, max manipulability, min condition."""

    axes: tuple[str, str]
    edges: tuple[np.ndarray, np.ndarray]
    count: np.ndarray
    manipulability: np.ndarray
    condition: np.ndarray

    @classmethod
    def empty(cls, axes, low, high, bins: int) -> 'Map':
        edges = (np.linspace(low[0], high[0], bins + 1), np.linspace(low[1], high[1], bins + 1))
        return cls(axes, edges, np.zeros((bins, bins), dtype=np.int64),
                   np.zeros((bins, bins)), np.full((bins, bins), np.inf))

    def add(self, u, v, manipulability, condition) -> None:
        bins = len(self.edges[0]) - 1
        i = np.clip(np.searchsorted(self.edges[0], u, side='right') - 1, 0, bins - 1)
        j = np.clip(np.searchsorted(self.edges[1], v, side='right') - 1, 0, bins - 1)
        np.add.at(self.count, (i, j), 1)
        np.maximum.at(self.manipulability, (i, j), manipulability)
        np.minimum.at(self.condition, (i, j), condition)

    def to_json(self) -> dict:
        """Plain lists; a cell never reached (or only at a singularity) holds null."""
        reached = self.count > 0

        def cells(values, valid):
            return [[float(v) if ok else None for v, ok in zip(row, oks)]
                    for row, oks in zip(values, valid)]
        return {'axes': list(self.axes), 'edges': [e.tolist() for e in self.edges],
                'count': self.count.tolist(),
                'max_manipulability': cells(self.manipulability, reached),
                'min_condition': cells(self.condition, reached & np.isfinite(self.condition))}


def task_measures(model: KinematicModel, q: np.ndarray):
    """(tool positions (N, 3), |det Jr|, positional manipulability, cond of scaled Jr)."""
    position, _ = forward_batch(model, q)
    j = jacobian_batch(model, q)
    if model.chain is None:
        task = j[:, _TASK, :]
        length = model.forearm
    else:
        rows = model.chain.singularity.rows
        task = np.concatenate([rows @ j[:, :3, :], (rows[2] @ j[:, 3:, :])[:, None, :]],
                              axis=1)
        length = float(np.abs(model.description.dh_a).sum())
    w = np.abs(np.linalg.det(task))
    jv = j[:, :3, :]
    positional = np.sqrt(np.maximum(np.linalg.det(jv @ jv.transpose(0, 2, 1)), 0.0))
    scaled = task.copy()
    scaled[:, 3, :] *= length
    singular = np.linalg.svd(scaled, compute_uv=False)
    with np.errstate(divide='ignore'):
        condition = np.where(singular[:, -1] > 1e-12 * singular[:, 0],
                             singular[:, 0] / singular[:, -1], np.inf)
    return position, w, positional, condition


def workspace_maps(model: KinematicModel, count: int = 1_000_000, bins: int = 200,
                   seed: int = 0) -> dict:
    """The maps and summary figures over ``count`` random configurations (chunked)."""
    rng = np.random.default_rng(seed)
    lower, upper = np.asarray(model.limits.lower), np.asarray(model.limits.upper)
    plane, section, joints, spans, labels = _layout(model)
    names = 'x0', 'y0', 'z0'
    maps = {
        'arm_plane': Map.empty(tuple(f'{names[i]} (m)' for i in plane),
                               spans[plane, 0], spans[plane, 1], bins),
        'quill_section': Map.empty(tuple(f'{names[i]} (m)' for i in section),
                                   spans[section, 0], spans[section, 1], bins),
        'joint_plane': Map.empty(labels, lower[joints], upper[joints], bins),
    }
    largest = model.a2 if model.chain is None else model.chain.singularity.largest
    stats = {'w': [], 'positional': [], 'condition': []}
    low_box, high_box = np.full(3, np.inf), np.full(3, -np.inf)
    singular_points = []
    near = 0
    for start in range(0, count, _CHUNK):
        n = min(_CHUNK, count - start)
        q = lower + (upper - lower) * rng.random((n, 4))
        position, w, positional, condition = task_measures(model, q)
        maps['arm_plane'].add(position[:, plane[0]], position[:, plane[1]], w, condition)
        maps['quill_section'].add(position[:, section[0]], position[:, section[1]], w,
                                  condition)
        maps['joint_plane'].add(q[:, joints[0]], q[:, joints[1]], w, condition)
        low_box = np.minimum(low_box, position.min(axis=0))
        high_box = np.maximum(high_box, position.max(axis=0))
        close = w < 0.01 * largest  # the seed: |sin theta2| < 0.01, as w = a2 |sin theta2|
        near += int(close.sum())
        singular_points.append(position[close][:, plane])
        for name, values in (('w', w), ('positional', positional), ('condition', condition)):
            stats[name].append(values[::50])  # a 2 % subsample for the quantiles
    cell = {name: float(np.diff(m.edges[0])[0] * np.diff(m.edges[1])[0])
            for name, m in maps.items()}
    w_all, c_all = np.concatenate(stats['w']), np.concatenate(stats['condition'])
    finite = c_all[np.isfinite(c_all)]
    return {
        'configurations': count, 'seed': seed, 'bins': bins, 'maps': maps,
        'singular_points_arm_plane': np.concatenate(singular_points),
        'summary': {
            'tool_box_min_m': low_box.tolist(), 'tool_box_max_m': high_box.tolist(),
            'arm_plane_reached_area_m2': float((maps['arm_plane'].count > 0).sum()
                                               * cell['arm_plane']),
            'manipulability_max': float(w_all.max()),
            'manipulability_median': float(np.median(w_all)),
            'positional_manipulability_median': float(np.median(
                np.concatenate(stats['positional']))),
            'condition_median': float(np.median(finite)),
            'condition_p95': float(np.quantile(finite, 0.95)),
            'share_near_singular': near / count,  # |det Jr| below 1 % of its largest
            'singular_set': ('sin(theta2) = 0: theta2 in {-pi, 0, pi} (+ DH offset)'
                             if model.chain is None else
                             '|det Jr| = 0: the planar arm stretched or folded'),
        },
    }


def _layout(model: KinematicModel):
    """(arm plane axes, section axes, joint-plane joints, (3, 2) spans of x0 y0 z0 (m),
    joint-plane labels) of the maps."""
    lower, upper = np.asarray(model.limits.lower), np.asarray(model.limits.upper)
    if model.chain is None:  # the seed: the spans in closed form
        reach = model.a2 + abs(model.forearm)
        spans = np.array([
            (model.a1 - reach, model.a1 + reach),
            (-(model.y_offset + model.b4_offset) - upper[3],
             -(model.y_offset + model.b4_offset) - lower[3]),
            (lower[0] + model.b1_offset - reach, upper[0] + model.b1_offset + reach)])
        return [0, 2], [0, 1], [1, 2], spans, ('theta2 (rad)', 'theta3 (rad)')
    along = int(np.argmax(np.abs(model.chain.u)))
    plane = [i for i in range(3) if i != along]
    revolute = [int(k) for k in np.flatnonzero(model.revolute)[:2]]
    grid = [np.linspace(lower[k], upper[k], 17 if model.revolute[k] else 2) for k in range(4)]
    q = np.stack(np.meshgrid(*grid, indexing='ij'), axis=-1).reshape(-1, 4)
    position, _ = forward_batch(model, q)
    low, high = position.min(axis=0), position.max(axis=0)
    margin = 0.05 * float(np.max(high - low)) + 1e-3
    spans = np.column_stack([low - margin, high + margin])
    names = model.description.joint_names
    labels = tuple(f'{names[k]} (rad)' for k in revolute)
    return plane, [plane[0], along], revolute, spans, labels
