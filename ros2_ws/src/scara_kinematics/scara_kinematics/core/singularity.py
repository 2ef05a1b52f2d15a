"""Singularity measures of any arm of the SCARA class, from its own planar arm. No rclpy.

A SCARA's tool moves in four independent directions: two in the plane across u, its
height along u and its turn about u. The task Jacobian keeps those rows of the geometric
Jacobian (dh.chain_jacobian), in the plane's basis (e1, e2) of scara_ik.planar_chain:
    Jr = [e1 . v; e2 . v; u . v; u . w]   (4x4).
The lift gives the height alone, so |det Jr| is the planar arm's determinant: a2 |sin
theta2| on the seed (jacobian.py), l1 l2 |sin theta_elbow| on a planar 3R. Near a
singularity is below ``threshold`` of the arm's largest |det Jr|: on the seed, |sin
theta2| < threshold, as jacobian.near_singular says. The determinant is twice the area
of the triangle of the planar arm's three joints (3R), or the rail's direction dotted
with the link between the revolute joints (a rail and 2R), so it depends on the planar
arm's middle joint alone: an angle (3R, P R R, R R P: a sinusoid of it, whose largest is
the hypot of its values at 0 and pi/2) or a rail's slide (R P R: a line, largest at a
limit).
"""
from __future__ import annotations

import math

import numpy as np
from scara_description.core.description import RobotDescription

from .dh import chain_jacobian
from .scara_ik import planar_chain


class SingularityMeasures:
    """The task Jacobian's determinant, condition number and nearness to a singularity."""

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        chain = planar_chain(description)
        self.rows = np.vstack([chain.e1, chain.e2, chain.u])
        planar = [k for k, r in enumerate(chain.roles) if r != 'lift']
        roles = [chain.roles[k] for k in planar]
        self.largest = self._largest(planar, roles)

    def _largest(self, planar: list[int], roles: list[str]) -> float:
        at = np.zeros(4)
        middle = planar[1]  # the planar arm's middle joint
        if roles[1] == 'rail':  # R P R: |det Jr| is a line in the slide
            values = []
            for end in (self.description.lower[middle], self.description.upper[middle]):
                at[middle] = end
                values.append(self.manipulability(at))
            return max(values)
        # 3R, P R R or R R P: a sinusoid of the middle joint's angle
        at[middle] = math.pi / 2
        quarter = self.manipulability(at)
        at[middle] = 0.0
        return math.hypot(self.manipulability(at), quarter)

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
