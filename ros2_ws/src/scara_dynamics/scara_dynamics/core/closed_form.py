"""Closed-form Euler-Lagrange model of the PRRP SCARA: M(q) qdd + C(q, qd) qd + g(q) = tau.

Derivation (the seed's Part 5, done in the fixed frame F with frame 1's axes,
where the arm is planar: the rail moves along y_F, the revolute axes and the
quill are along z_F). With b1' = q1 + d1, theta2, gamma = theta2 + theta3 and,
for link k, its centre of mass c_k = (cx, cy, cz) in DH frame k:
    u2 = a2 + cx2,  u3 = a3 + cx3,  u4 = a3 + a4 + cx4,  v_k = cy_k,  w_k = u_k^2 + v_k^2
the planar centres of mass are
    r2 = (a1, b1') + Rz(theta2) (u2, v2)
    r3 = (a1, b1') + a2 (c2, s2) + Rz(gamma) (u3, v3)
    r4 = r3 with (u4, v4), plus z = d2 + d3 + b4' + cz4 along the quill,
and every link k >= 2 spins about z_F, so only its I_zz (about its centre of
mass, DH-frame axes) enters the kinetic energy. Differentiating
T = 1/2 sum m_k |r_k'|^2 + 1/2 sum I_zz,k omega_k^2 gives, with
P = Pu c_gamma - Pv s_gamma, Q = Pu c3 - Pv s3, Pu = m3 u3 + m4 u4, Pv = m3 v3 + m4 v4:
    M11 = m1 + m2 + m3 + m4                    M44 = m4
    M12 = m2 (u2 c2 - v2 s2) + (m3 + m4) a2 c2 + P
    M13 = P
    M22 = m2 w2 + (m3 + m4) a2^2 + m3 w3 + m4 w4 + Izz2 + Izz3 + Izz4 + 2 a2 Q
    M23 = m3 w3 + m4 w4 + Izz3 + Izz4 + a2 Q
    M33 = m3 w3 + m4 w4 + Izz3 + Izz4           M14 = M24 = M34 = 0
C comes from the Christoffel symbols of M: with dM_j = dM/dq_j (only j = 2, 3
nonzero) and G the matrix whose column j is dM_j qd,
    C = 1/2 (Mdot + G - G^T),   C qd = Mdot qd - 1/2 G^T qd
so that Mdot - 2C = G^T - G is skew-symmetric. Gravity: g = dV/dq with
V = -sum m_k g . r_k, g_F = R1^T g_0 (R1 = Rx(pi/2)).
No rclpy import here.
"""
from __future__ import annotations

import math

import numpy as np
from scara_description.core.description import RobotDescription
from scara_kinematics.core.dh import dh_chain


class ClosedFormDynamics:
    """The written-out model; constants are folded once from the description."""

    name = 'closed_form'

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        m1, m2, m3, m4 = (float(v) for v in description.mass)
        a = description.dh_a
        com = description.com
        izz = [float(description.inertia[k][2, 2]) for k in range(4)]
        self.a2 = float(a[1])
        self.u2, self.v2 = float(a[1] + com[1, 0]), float(com[1, 1])
        u3, v3 = float(a[2] + com[2, 0]), float(com[2, 1])
        u4, v4 = float(a[2] + a[3] + com[3, 0]), float(com[3, 1])
        self.m2, self.m4 = m2, m4
        self.m34 = m3 + m4
        self.m_total = m1 + m2 + m3 + m4
        self.pu = m3 * u3 + m4 * u4
        self.pv = m3 * v3 + m4 * v4
        w = m3 * (u3 * u3 + v3 * v3) + m4 * (u4 * u4 + v4 * v4) + izz[2] + izz[3]
        self.k33 = w
        self.k22 = m2 * (self.u2 ** 2 + self.v2 ** 2) + self.m34 * self.a2 ** 2 + izz[1] + w
        self.theta2_offset = float(description.dh_theta[1])
        self.theta3_offset = float(description.dh_theta[2])
        # gravity in frame 0 (m/s^2); in frame F it is (g0x, g0z, -g0y)
        g0 = description.gravity
        self.gx, self.gy, self.gz = float(g0[0]), float(g0[2]), float(-g0[1])

    # -- the trigonometric state -------------------------------------------------------
    def _angles(self, q):
        theta2 = q[1] + self.theta2_offset
        theta3 = q[2] + self.theta3_offset
        gamma = theta2 + theta3
        return (math.cos(theta2), math.sin(theta2), math.cos(theta3), math.sin(theta3),
                math.cos(gamma), math.sin(gamma))

    def _terms(self, c2, s2, c3, s3, cg, sg):
        """P, Q, P' = dP/dtheta, Q' = dQ/dtheta3, M12 and dM12/dtheta2."""
        pu, pv, a2 = self.pu, self.pv, self.a2
        p = pu * cg - pv * sg
        q = pu * c3 - pv * s3
        dp = -pu * sg - pv * cg
        dq = -pu * s3 - pv * c3
        m12 = self.m2 * (self.u2 * c2 - self.v2 * s2) + self.m34 * a2 * c2 + p
        dm12 = -self.m2 * (self.u2 * s2 + self.v2 * c2) - self.m34 * a2 * s2 + dp
        return p, q, dp, dq, m12, dm12

    # -- the model ---------------------------------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        """M(q), 4x4 symmetric positive definite (kg, kg m, kg m^2)."""
        p, qq, _, _, m12, _ = self._terms(*self._angles(q))
        m23 = self.k33 + self.a2 * qq
        return np.array([
            [self.m_total, m12, p, 0.0],
            [m12, self.k22 + 2.0 * self.a2 * qq, m23, 0.0],
            [p, m23, self.k33, 0.0],
            [0.0, 0.0, 0.0, self.m4],
        ])

    def _mass_derivatives(self, q):
        """(P', a2 Q', dM12/dtheta2): the nonzero entries of dM/dtheta2 and dM/dtheta3.

        dM/dtheta2: M12 -> dM12/dtheta2, M13 -> P';
        dM/dtheta3: M12, M13 -> P', M22 -> 2 a2 Q', M23 -> a2 Q'.
        """
        _, _, dp, dq, _, dm12 = self._terms(*self._angles(q))
        return dp, dq * self.a2, dm12

    @staticmethod
    def _mdot(dp, a2dq, dm12, v2, v3):
        """Entries (12, 13, 23) of Mdot = dM/dtheta2 v2 + dM/dtheta3 v3; Mdot22 = 2 Mdot23."""
        return dm12 * v2 + dp * v3, dp * (v2 + v3), a2dq * v3

    @staticmethod
    def _coriolis_terms(dp, a2dq, dm12, qd):
        """C qd = Mdot qd - 1/2 [qd^T dM_j qd]_j, first three entries.

        With qd^T dM2 qd = 2 v1 Mdot12 and qd^T dM3 qd = 2 v1 Mdot13 + 2 a2 Q' v2 (v2 + v3)
        the v1 terms cancel in rows 2 and 3:
            (C qd)1 = Mdot12 v2 + Mdot13 v3
            (C qd)2 = a2 Q' v3 (2 v2 + v3)
            (C qd)3 = -a2 Q' v2^2   (the shoulder's centrifugal push on the elbow)
        """
        v2, v3 = qd[1], qd[2]
        md12, md13, md23 = ClosedFormDynamics._mdot(dp, a2dq, dm12, v2, v3)
        return (md12 * v2 + md13 * v3, md23 * (2.0 * v2 + v3), -a2dq * v2 * v2)

    def _gravity_terms(self, c2, s2, cg, sg):
        """(g2, g3) = dV/dtheta2, dV/dtheta3; g1 and g4 are the constants below.

        Uses g_F . Rz(phi) (-v, u) = gx (-v c - u s) + gy (u c - v s).
        """
        gx, gy = self.gx, self.gy
        link2 = self.m2 * (gx * (-self.v2 * c2 - self.u2 * s2)
                           + gy * (self.u2 * c2 - self.v2 * s2))
        elbow = self.m34 * self.a2 * (-gx * s2 + gy * c2)
        forearm = gx * (-self.pv * cg - self.pu * sg) + gy * (self.pu * cg - self.pv * sg)
        return -(link2 + elbow + forearm), -forearm

    def coriolis_matrix(self, q, qd) -> np.ndarray:
        """C(q, qd) = 1/2 (Mdot + G - G^T): Mdot - 2C is skew-symmetric."""
        dp, a2dq, dm12 = self._mass_derivatives(q)
        v1, v2, v3 = qd[0], qd[1], qd[2]
        # dM2 qd and dM3 qd: columns 2 and 3 of G
        g2 = (dm12 * v2 + dp * v3, dm12 * v1, dp * v1)
        g3 = (dp * (v2 + v3), dp * v1 + 2.0 * a2dq * v2 + a2dq * v3, dp * v1 + a2dq * v2)
        md12, md13, md23 = self._mdot(dp, a2dq, dm12, v2, v3)
        mdot = ((0.0, md12, md13), (md12, 2.0 * md23, md23), (md13, md23, 0.0))
        g = ((0.0, g2[0], g3[0]), (0.0, g2[1], g3[1]), (0.0, g2[2], g3[2]))
        c = np.zeros((4, 4))
        for k in range(3):
            for j in range(3):
                c[k, j] = 0.5 * (mdot[k][j] + g[k][j] - g[j][k])
        return c

    def coriolis(self, q, qd) -> np.ndarray:
        """C(q, qd) qd (N, N m)."""
        c1, c2, c3 = self._coriolis_terms(*self._mass_derivatives(q), qd)
        return np.array([c1, c2, c3, 0.0])

    def gravity(self, q) -> np.ndarray:
        """g(q) = dV/dq (N, N m), V = -sum m_k g . r_k."""
        c2, s2, _, _, cg, sg = self._angles(q)
        g2, g3 = self._gravity_terms(c2, s2, cg, sg)
        return np.array([-self.m_total * self.gy, g2, g3, -self.m4 * self.gz])

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """tau = M qdd + C qd + g (N, N m), fused: the trigonometry is evaluated once."""
        angles = self._angles(q)
        p, qq, dp, dq, m12, dm12 = self._terms(*angles)
        c2, s2, _, _, cg, sg = angles
        m22 = self.k22 + 2.0 * self.a2 * qq
        m23 = self.k33 + self.a2 * qq
        k1, k2, k3 = self._coriolis_terms(dp, dq * self.a2, dm12, qd)
        g2, g3 = self._gravity_terms(c2, s2, cg, sg)
        w1, w2, w3, w4 = qdd[0], qdd[1], qdd[2], qdd[3]
        return np.array([
            self.m_total * (w1 - self.gy) + m12 * w2 + p * w3 + k1,
            m12 * w1 + m22 * w2 + m23 * w3 + k2 + g2,
            p * w1 + m23 * w2 + self.k33 * w3 + k3 + g3,
            self.m4 * (w4 - self.gz),
        ])

    def law_terms(self, q, qd, qdd, v) -> tuple[list[float], list[float]]:
        """(M qdd + C qd + g, M v), fused: the computed-torque law's two products of M with
        one evaluation of the trigonometry. Takes and returns plain floats (sequences of
        4): on 4-vectors Python's arithmetic is cheaper than numpy's calls (a 1 kHz loop)."""
        angles = self._angles(q)
        p, qq, dp, dq, m12, dm12 = self._terms(*angles)
        c2, s2, _, _, cg, sg = angles
        m1, k33 = self.m_total, self.k33
        m22 = self.k22 + 2.0 * self.a2 * qq
        m23 = k33 + self.a2 * qq
        k1, k2, k3 = self._coriolis_terms(dp, dq * self.a2, dm12, qd)
        g2, g3 = self._gravity_terms(c2, s2, cg, sg)
        w1, w2, w3, w4 = qdd
        v1, v2, v3, v4 = v
        return ([m1 * (w1 - self.gy) + m12 * w2 + p * w3 + k1,
                 m12 * w1 + m22 * w2 + m23 * w3 + k2 + g2,
                 p * w1 + m23 * w2 + k33 * w3 + k3 + g3,
                 self.m4 * (w4 - self.gz)],
                [m1 * v1 + m12 * v2 + p * v3,
                 m12 * v1 + m22 * v2 + m23 * v3,
                 p * v1 + m23 * v2 + k33 * v3,
                 self.m4 * v4])

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        """qdd = M^-1 (tau - C qd - g), fused. M is block-diagonal (the arm's 3x3 and m4):
        the 3x3 symmetric system is solved by its adjugate, the quill directly."""
        angles = self._angles(q)
        p, qq, dp, dq, m12, dm12 = self._terms(*angles)
        c2, s2, _, _, cg, sg = angles
        a, b, c = self.m_total, m12, p
        d, e, f = self.k22 + 2.0 * self.a2 * qq, self.k33 + self.a2 * qq, self.k33
        k1, k2, k3 = self._coriolis_terms(dp, dq * self.a2, dm12, qd)
        g2, g3 = self._gravity_terms(c2, s2, cg, sg)
        r1 = tau[0] - k1 + self.m_total * self.gy
        r2 = tau[1] - k2 - g2
        r3 = tau[2] - k3 - g3
        a11, a12, a13 = d * f - e * e, c * e - b * f, b * e - c * d
        a22, a23, a33 = a * f - c * c, b * c - a * e, a * d - b * b
        det = a * a11 + b * a12 + c * a13
        return np.array([(a11 * r1 + a12 * r2 + a13 * r3) / det,
                         (a12 * r1 + a22 * r2 + a23 * r3) / det,
                         (a13 * r1 + a23 * r2 + a33 * r3) / det,
                         tau[3] / self.m4 + self.gz])

    def kinetic_energy(self, q, qd) -> float:
        """T = 1/2 qd^T M qd (J)."""
        qd = np.asarray(qd, dtype=float)
        return 0.5 * float(qd @ self.mass_matrix(q) @ qd)

    def potential_energy(self, q) -> float:
        """V = -sum m_k g_0 . r_k (J), centres of mass in frame 0."""
        total = 0.0
        g0 = self.description.gravity
        for k, transform in enumerate(dh_chain(self.description, q)):
            centre = transform[:3, :3] @ self.description.com[k] + transform[:3, 3]
            total -= self.description.mass[k] * float(g0 @ centre)
        return total
