"""Where the viewer's camera looks, and from where: at the centre of the arm's workspace
(the box of the tool's reachable positions and the base), from a fixed direction, at
the nearest distance where every one of those positions is inside FILL of the view
(vertically, and horizontally for a window at least MIN_ASPECT wide), so the
workspace fills most of the view whatever the arm's size. Positions in m, in the
frame ``to_world`` maps the base frame into (the viewer's z-up world). No rclpy
import here.
"""
from __future__ import annotations

import itertools

import numpy as np
from scara_kinematics.core.batch import forward_batch
from scara_kinematics.core.model import KinematicModel

#: Meshcat's default camera: a vertical field of view of 75 degrees.
FOV_DEG = 75.0
#: The part of the view (of its half-height and half-width) the workspace may take.
FILL = 0.9
#: The narrowest window (width / height) the framing is for: 5:4.
MIN_ASPECT = 1.25
#: Where the camera looks from, seen from the target (world, z up): in front of the arm,
#: to its right, and above it.
VIEW_FROM = np.array([1.0, -0.4, 0.75])


def base_to_world(gravity) -> np.ndarray:
    """4x4: the base frame turned so that up (against ``gravity``, frame 0) is the world's
    z, the shortest turn (the seed's +y0 up: Rx(pi/2); a base with z up: the identity; no
    gravity: z0 taken as up)."""
    g = np.asarray(gravity, dtype=float)
    up = -g / np.linalg.norm(g) if np.linalg.norm(g) > 0 else np.array([0.0, 0.0, 1.0])
    axis = np.cross(up, [0.0, 0.0, 1.0])
    sine, cosine = float(np.linalg.norm(axis)), float(up[2])
    turn = np.eye(4)
    if sine < 1e-12:
        if cosine < 0:  # upside down: half a turn about x
            turn[1, 1] = turn[2, 2] = -1.0
        return turn
    k = axis / sine
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    turn[:3, :3] = np.eye(3) + sine * cross + (1.0 - cosine) * cross @ cross
    return turn


def workspace_points(model: KinematicModel, steps: int = 33) -> np.ndarray:
    """The base's origin and the tool positions (base frame, m, (N, 3)) of a grid over
    the joint limits: both limits of each prismatic joint (the tool moves linearly with
    it) and ``steps`` values of each revolute joint. The seed's x0 and z0 are sums of
    cosines and sines of theta2 and theta3: 33 steps over at most 2 pi are 0.2 rad apart,
    so a missed extreme is short by under 1 - cos(0.1) = 0.5 % of the arm's reach. An arm
    of three revolute joints takes 17 steps of each (0.4 rad: 2 %), for as many points."""
    lower, upper = np.asarray(model.limits.lower), np.asarray(model.limits.upper)
    if int(np.count_nonzero(model.revolute)) > 2:
        steps = (steps + 1) // 2
    axes = [np.linspace(lower[k], upper[k], steps if model.revolute[k] else 2)
            for k in range(4)]
    q = np.array(list(itertools.product(*axes)))
    position, _ = forward_batch(model, q)
    if model.chain is None:
        return np.vstack([position, np.zeros((1, 3))])
    return np.vstack([position, np.zeros((1, 3)), *_chain_points(model, q)])


def _chain_points(model: KinematicModel, q: np.ndarray) -> list[np.ndarray]:
    """Another arm's links too: every DH frame's origin, and both ends of each prismatic
    joint's rod (core.urdf draws it behind the link's origin, its travel and a beam
    long), so that a quill standing above the arm stays in view."""
    from scara_description.core.urdf import BEAM
    from scara_kinematics.core.dh import dh_chain_batch

    description = model.description
    chain = dh_chain_batch(description, q)
    points = [frame[:, :3, 3] for frame in chain]
    modified = description.dh_convention == 'modified'
    for k in np.flatnonzero(~model.revolute):
        rod = float(description.upper[k] - description.lower[k]) + BEAM
        if modified:  # link k is DH frame k
            origin, axis = chain[k][:, :3, 3], chain[k][:, :3, 2]
        else:  # link k is DH frame k-1 moved by q_k
            before = chain[k - 1] if k else np.broadcast_to(np.eye(4), chain[0].shape)
            axis = before[:, :3, 2]
            origin = before[:, :3, 3] + q[:, k, None] * axis
        points += [origin, origin - rod * axis]
    return points


def framing(model: KinematicModel, to_world: np.ndarray,
            fov_deg: float = FOV_DEG) -> tuple[np.ndarray, np.ndarray]:
    """(target, offset) in the world: the point the camera looks at, and the camera's
    place relative to it, along VIEW_FROM (z up). The distance is the nearest that keeps
    every workspace point inside FILL of the view (by bisection: a point's place in the
    view shrinks toward the centre as the camera backs away); the target starts at the
    centre of the workspace's box and is moved, a few times, across the view by the
    offset of the workspace's projection, so that the picture is centred on it
    (perspective makes the near side look larger)."""
    return frame_points(world_points(model, to_world), fov_deg)


def world_points(model: KinematicModel, to_world: np.ndarray) -> np.ndarray:
    """The arm's workspace points (workspace_points) in the world, (N, 3)."""
    points = workspace_points(model)
    return points @ np.asarray(to_world)[:3, :3].T + np.asarray(to_world)[:3, 3]


def frame_points(world: np.ndarray, fov_deg: float = FOV_DEG) -> tuple[np.ndarray, np.ndarray]:
    """framing's (target, offset) for points already in the world (several arms' of a
    cell, stacked)."""
    back = VIEW_FROM / np.linalg.norm(VIEW_FROM)
    forward = -back
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    half = np.tan(np.radians(fov_deg) / 2.0)
    scale = np.array([half * MIN_ASPECT, half])

    def in_view(target, distance):  # (x, y) of every point, 1 at the view's edge
        seen = world - (target + distance * back)
        depth = seen @ forward
        return np.column_stack([seen @ right, seen @ up]) / (depth[:, None] * scale), depth

    def fitted(target) -> float:
        near, far = 0.0, 10.0 * float(np.linalg.norm(world - target, axis=1).max()) / half
        for _ in range(60):
            middle = (near + far) / 2.0
            place, depth = in_view(target, middle)
            fits = np.all(depth > 0.0) and np.all(np.abs(place) <= FILL)
            near, far = (near, middle) if fits else (middle, far)
        return far

    target = (world.min(axis=0) + world.max(axis=0)) / 2.0
    for _ in range(8):
        distance = fitted(target)
        place, _ = in_view(target, distance)
        middle = (place.max(axis=0) + place.min(axis=0)) / 2.0 * scale * distance
        target = target + middle[0] * right + middle[1] * up
    return target, fitted(target) * back
