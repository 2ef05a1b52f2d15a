"""FK, Jacobians, IK and singularity measures of any arm of the SCARA class, from its DH
chain (either convention). No rclpy here.

What the seed's closed forms give in the PRRP's own terms, this gives for every arm of
the class (core.scara_class), in the same shapes, so that core.forward, core.jacobian
and core.inverse answer for either:
- the tool angle gamma is the arm's turn about u, the sum of s_k theta_k over its
  revolute joints (the full DH angle, offset included; s_k = +1 or -1 as the axis is u or
  -u): on the seed theta2 + theta3;
- the task rows are (vx, vy, vz, u . w), so that the tool's task velocity is (xdot,
  ydot, zdot, gamma dot); on the seed (u = -y0) the last is -wy;
- the geometric Jacobian's derivative: every revolute axis and the lift are parallel to
  u, fixed in space, so only the positions move, and a rail's direction turns with the
  revolute joints before it:
      revolute column j: d/dt (z_j x (p - o_j), z_j) = (z_j x (pdot - odot_j), 0)
      prismatic column j: d/dt (z_j, 0) = (omega_j x z_j, 0)
  with odot_j and omega_j what the joints before j give the joint's frame.
"""
from __future__ import annotations

import math

import numpy as np
from scara_description.core.description import REVOLUTE, RobotDescription
from scara_description.core.rotations import rotation_quaternion

from .dh import dh_chain, joint_frames
from .scara_ik import inverse_with_reach, planar_chain
from .singularity import SingularityMeasures


def axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` (rad) about the unit ``axis`` (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                  [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def cross(a, b) -> np.ndarray:
    """a x b of two 3-vectors (np.cross costs 20x as much on one pair)."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


class ChainKinematics:
    """The kinematics of one arm of the class, built once from its description."""

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        self.chain = planar_chain(description)
        self.u = self.chain.u
        self.revolute = np.array([t == REVOLUTE for t in description.joint_types])
        self.signs = np.array(self.chain.signs, dtype=float)
        #: gamma at q = 0: the sum of s_k theta_k of the table's revolute rows
        self.gamma0 = float(sum(self.signs[k] * description.dh_theta[k]
                                for k in range(4) if self.revolute[k]))
        self.rotation0 = self.chain.tool0[:3, :3]
        self.task_rows = np.vstack([np.eye(3), np.zeros((1, 3))])
        self.singularity = SingularityMeasures(description)

    # -- forward ------------------------------------------------------------------------
    def gamma(self, q) -> float:
        """The tool angle (rad): the turn about u, sum of s_k theta_k over revolute joints."""
        return self.gamma0 + float(np.dot(self.signs[self.revolute],
                                          np.asarray(q, dtype=float)[self.revolute]))

    def tool(self, q) -> np.ndarray:
        """The tool (DH frame 4) in frame 0, 4x4."""
        return dh_chain(self.description, q)[-1]

    def frames(self, q) -> list[np.ndarray]:
        """DH frames 1..4 in frame 0, 4x4 each."""
        return dh_chain(self.description, q)

    def pose(self, transform: np.ndarray):
        """(position, rotation, quaternion (x, y, z, w)) of a 4x4 transform."""
        rotation = transform[:3, :3]
        return transform[:3, 3].copy(), rotation.copy(), rotation_quaternion(rotation)

    # -- Jacobians ----------------------------------------------------------------------
    def _axes(self, q):
        """Each joint's axis, the origin of its frame, and the tool's origin (frame 0), from
        one product of the chain."""
        q = np.asarray(q, dtype=float)
        chain = dh_chain(self.description, q)
        frames = joint_frames(self.description, q, chain)
        return [f[:3, 2] for f in frames], [f[:3, 3] for f in frames], chain[-1][:3, 3]

    def jacobian(self, q) -> np.ndarray:
        """6x4 geometric Jacobian of the tool in frame 0 (rows vx vy vz wx wy wz)."""
        return self._jacobian(*self._axes(q))

    def _jacobian(self, axes, origins, tool) -> np.ndarray:
        j = np.zeros((6, 4))
        for k in range(4):
            if self.revolute[k]:
                j[:3, k] = cross(axes[k], tool - origins[k])
                j[3:, k] = axes[k]
            else:
                j[:3, k] = axes[k]
        return j

    def jacobian_dot(self, q, qd) -> np.ndarray:
        """dJ/dt (6x4, frame 0) at positions q and velocities qd (see the module's text)."""
        qd = np.asarray(qd, dtype=float)
        axes, origins, tool = self._axes(q)
        tool_velocity = self._jacobian(axes, origins, tool)[:3] @ qd
        j_dot = np.zeros((6, 4))
        for k in range(4):
            # what the joints before k give the point origins[k] and the frame's spin
            point_velocity = np.zeros(3)
            spin = np.zeros(3)
            for i in range(k):
                if self.revolute[i]:
                    point_velocity += cross(axes[i], origins[k] - origins[i]) * qd[i]
                    spin += axes[i] * qd[i]
                else:
                    point_velocity += axes[i] * qd[i]
            if self.revolute[k]:
                j_dot[:3, k] = cross(axes[k], tool_velocity - point_velocity)
            else:
                j_dot[:3, k] = cross(spin, axes[k])
        return j_dot

    def task_jacobian(self, q) -> np.ndarray:
        """4x4: the rows (vx, vy, vz, u . w) of the Jacobian, for (xdot, ydot, zdot,
        gamma dot)."""
        j = self.jacobian(q)
        return np.vstack([j[:3], self.u @ j[3:]])

    def task_jacobian_dot(self, q, qd) -> np.ndarray:
        j_dot = self.jacobian_dot(q, qd)
        return np.vstack([j_dot[:3], self.u @ j_dot[3:]])

    # -- inverse ------------------------------------------------------------------------
    def turn(self, gamma: float) -> np.ndarray:
        """The tool's rotation at tool angle ``gamma`` (rad)."""
        return axis_rotation(self.u, gamma - self.gamma0) @ self.rotation0

    def orientation_residual(self, rotation) -> tuple[float, float]:
        """(gamma, error): the nearest tool angle and ||R - turn(gamma)||_F."""
        relative = np.asarray(rotation, dtype=float) @ self.rotation0.T
        e1, e2 = self.chain.e1, self.chain.e2
        psi = math.atan2(e2 @ relative @ e1 - e1 @ relative @ e2,
                         e1 @ relative @ e1 + e2 @ relative @ e2)
        gamma = self.gamma0 + psi
        return gamma, float(np.linalg.norm(np.asarray(rotation) - self.turn(gamma)))

    def solve(self, x: float, y: float, z: float, gamma: float
              ) -> tuple[list[np.ndarray], float]:
        """Every joint solution of the tool at (x, y, z) (m) with tool angle gamma (rad):
        (solutions, reach_excess (m)), as inverse.solve_position_gamma gives the seed's."""
        target = np.eye(4)
        target[:3, :3] = self.turn(gamma)
        target[:3, 3] = (x, y, z)
        return inverse_with_reach(self.description, target, self.chain)
