"""Singularity measures of any arm of the SCARA class, from its own planar arm. No rclpy.

A SCARA's tool moves in four independent directions: two in the plane across u, its
height along u and its turn about u. The task Jacobian keeps those rows of the geometric
Jacobian (dh.chain_jacobian), in the plane's basis (e1, e2) of scara_ik.planar_chain:
    Jr = [e1 . v; e2 . v; u . v; u . w]   (4x4).
The lift gives the height alone, so |det Jr| is the planar arm's determinant: a2 |sin
theta2| on the seed (jacobian.py), l1 l2 |sin theta_elbow| on a planar 3R. Near a
singularity is below ``threshold`` of the arm's largest |det Jr|, found once per arm over
a 5-degree grid of its planar revolute joints (the determinant depends on their angles
to one another and to the rail only): on the seed, |sin theta2| < threshold, as
jacobian.near_singular says. (The grid costs about a second an arm: fine for the core,
to be made cheaper before a node builds it at start.)
"""
from __future__ import annotations

import itertools
import math

import numpy as np
from scara_description.core.description import RobotDescription

from .dh import chain_jacobian
from .scara_ik import planar_chain

#: The grid over which the largest |det Jr| is found (rad).
GRID = np.radians(np.arange(-180.0, 180.0, 5.0))


class SingularityMeasures:
    """The task Jacobian's determinant, condition number and nearness to a singularity."""

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        chain = planar_chain(description)
        self.rows = np.vstack([chain.e1, chain.e2, chain.u])
        revolute = [k for k, r in enumerate(chain.roles) if r == 'revolute']
        # without a rail the first revolute joint turns the whole planar arm (no angle of
        # it matters); with one, its angle to the rail does
        varied = revolute if 'rail' in chain.roles else revolute[1:]
        largest = 0.0
        for angles in itertools.product(GRID, repeat=len(varied)):
            q = np.zeros(4)
            q[varied] = angles
            largest = max(largest, self.manipulability(q))
        self.largest = largest

    def task_jacobian(self, q) -> np.ndarray:
        j = chain_jacobian(self.description, q)
        return np.vstack([self.rows @ j[:3], self.rows[2] @ j[3:]])

    def manipulability(self, q) -> float:
        """|det Jr| (m^2 on a 3R arm, m with a rail)."""
        return abs(float(np.linalg.det(self.task_jacobian(q))))

    def condition_number(self, q) -> float:
        """2-norm condition number of Jr (inf at a singularity)."""
        singular = np.linalg.svd(self.task_jacobian(q), compute_uv=False)
        return math.inf if singular[-1] <= 1e-15 * singular[0] else float(
            singular[0] / singular[-1])

    def near_singular(self, q, threshold: float) -> bool:
        """|det Jr| below ``threshold`` of the arm's largest."""
        return self.manipulability(q) < threshold * self.largest
