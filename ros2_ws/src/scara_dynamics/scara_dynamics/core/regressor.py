"""The dynamics, linear in the parameters: tau = Y(q, qd, qdd) pi, from the closed form.

The standard parameters ``pi`` (48 values) are, for each link k in joint order, the
ten inertial parameters in DH frame k, about its origin and in its axes, in
Pinocchio's order (``pin.Inertia.toDynamicParameters``)
    m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz      (kg, kg m, kg m^2)
followed by the viscous friction of the four joints (N s/m | N m s/rad) and their
Coulomb friction (N | N m): tau_friction = viscous qd + coulomb sign(qd).

The closed form (core.closed_form) depends on the inertial parameters only through
nine lumped constants L = A pi (A is fixed by the link lengths a2, a3, a4):
    m_total = m1 + m2 + m3 + m4
    mu2     = m2 (a2 + cx2)                  = a2 m2 + hx2
    mv2     = m2 cy2                         = hy2
    m34     = m3 + m4
    pu      = m3 u3 + m4 u4                  = a3 m3 + hx3 + (a3 + a4) m4 + hx4
    pv      = m3 v3 + m4 v4                  = hy3 + hy4
    k33     = m3 w3 + m4 w4 + Izz3 + Izz4    = Izz3^O + 2 a3 hx3 + a3^2 m3
                                               + Izz4^O + 2 (a3 + a4) hx4 + (a3 + a4)^2 m4
    k22     = m2 w2 + m34 a2^2 + Izz2 + k33  = Izz2^O + 2 a2 hx2 + a2^2 (m2 + m3 + m4) + k33
    m4
(h = m c, I^O the inertia about the frame origin, Izz_k about the centre of mass in
the closed form's notation). Writing its tau_1..tau_4 out term by term, with
w = qdd, v = qd, gamma = theta2 + theta3 and g_F = (gx, gy, gz) gravity in frame F,
gives the 4 x 9 matrix Y_L with tau = Y_L L (``lumped_regressor``); then
Y = [Y_L A | diag(qd) | diag(sign qd)]. ``pinocchio_regressor`` is the twin, from
``pin.computeJointTorqueRegressor`` with its joint-frame parameters moved to DH frame
k (test/core/test_identification.py proves the two equal); on any other arm of the class
it is the regressor (``ChainRegressor``; ``make_regressor`` chooses).
No rclpy import here.
"""
from __future__ import annotations

import numpy as np
from scara_description.core.description import RobotDescription

NUM_STANDARD = 48
INERTIAL = 40
LUMPED = ('m_total', 'mu2', 'mv2', 'm34', 'pu', 'pv', 'k22', 'k33', 'm4')
_LINK_FIELDS = ('m', 'mcx', 'mcy', 'mcz', 'Ixx', 'Ixy', 'Iyy', 'Ixz', 'Iyz', 'Izz')
#: Names of the 48 standard parameters: 'm2', 'mcx3', 'Izz4', 'fv1', 'fc4', ...
STANDARD_NAMES = tuple([f'{field}{k + 1}' for k in range(4) for field in _LINK_FIELDS]
                       + [f'fv{k + 1}' for k in range(4)] + [f'fc{k + 1}' for k in range(4)])


def _index(field: str, link: int) -> int:
    return 10 * link + _LINK_FIELDS.index(field)


def link_parameters(mass: float, com, inertia) -> np.ndarray:
    """(m, m c, I about the origin) of one link from its mass, centre of mass and the
    3x3 inertia about the centre of mass (parallel axes: I^O = I + m (c.c 1 - c c^T))."""
    c = np.asarray(com, dtype=float)
    about_origin = np.asarray(inertia, dtype=float) + mass * (c @ c * np.eye(3) - np.outer(c, c))
    return np.array([mass, *(mass * c), about_origin[0, 0], about_origin[0, 1],
                     about_origin[1, 1], about_origin[0, 2], about_origin[1, 2],
                     about_origin[2, 2]])


def standard_parameters(description: RobotDescription) -> np.ndarray:
    """pi of a description: 40 inertial parameters, then viscous and Coulomb friction."""
    links = [link_parameters(description.mass[k], description.com[k], description.inertia[k])
             for k in range(4)]
    return np.concatenate(links + [np.asarray(description.viscous, dtype=float),
                                   np.asarray(description.coulomb, dtype=float)])


def split_link(values) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, centre of mass, 3x3 inertia about the centre of mass) of 10 link parameters;
    the inverse of ``link_parameters`` (mass must be nonzero)."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = (float(v) for v in values)
    c = np.array([hx, hy, hz]) / m
    about_origin = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return m, c, about_origin - m * (c @ c * np.eye(3) - np.outer(c, c))


def lumping_matrix(description: RobotDescription) -> np.ndarray:
    """A (9 x 40): the closed form's lumped constants L = A pi_inertial."""
    a2, a3, a4 = (float(v) for v in description.dh_a[1:])
    a34 = a3 + a4
    rows = {name: np.zeros(INERTIAL) for name in LUMPED}

    def add(name: str, field: str, link: int, value: float) -> None:
        rows[name][_index(field, link)] += value

    for k in range(4):
        add('m_total', 'm', k, 1.0)
    add('mu2', 'm', 1, a2)
    add('mu2', 'mcx', 1, 1.0)
    add('mv2', 'mcy', 1, 1.0)
    add('m34', 'm', 2, 1.0)
    add('m34', 'm', 3, 1.0)
    add('pu', 'm', 2, a3)
    add('pu', 'mcx', 2, 1.0)
    add('pu', 'm', 3, a34)
    add('pu', 'mcx', 3, 1.0)
    add('pv', 'mcy', 2, 1.0)
    add('pv', 'mcy', 3, 1.0)
    for name in ('k33', 'k22'):  # k22 = (link 2 and a2^2 m34) + k33
        add(name, 'Izz', 2, 1.0)
        add(name, 'mcx', 2, 2.0 * a3)
        add(name, 'm', 2, a3 * a3)
        add(name, 'Izz', 3, 1.0)
        add(name, 'mcx', 3, 2.0 * a34)
        add(name, 'm', 3, a34 * a34)
    add('k22', 'Izz', 1, 1.0)
    add('k22', 'mcx', 1, 2.0 * a2)
    for k in (1, 2, 3):
        add('k22', 'm', k, a2 * a2)
    add('m4', 'm', 3, 1.0)
    return np.array([rows[name] for name in LUMPED])


class Regressor:
    """Y(q, qd, qdd) of one robot, for one sample or N at once (vectorised)."""

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        self.a2 = float(description.dh_a[1])
        self.theta2_offset = float(description.dh_theta[1])
        self.theta3_offset = float(description.dh_theta[2])
        g0 = description.gravity  # frame 0; in frame F it is (g0x, g0z, -g0y)
        self.gx, self.gy, self.gz = float(g0[0]), float(g0[2]), float(-g0[1])
        self.lumping = lumping_matrix(description)

    def lumped(self, q, qd, qdd) -> np.ndarray:
        """Y_L, (N, 4, 9) for N x 4 inputs (or (4, 9) for one sample): tau = Y_L L."""
        q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
        single = q.ndim == 1
        q, qd, qdd = (np.atleast_2d(x) for x in (q, qd, qdd))
        theta2 = q[:, 1] + self.theta2_offset
        theta3 = q[:, 2] + self.theta3_offset
        c2, s2, c3, s3 = np.cos(theta2), np.sin(theta2), np.cos(theta3), np.sin(theta3)
        cg, sg = np.cos(theta2 + theta3), np.sin(theta2 + theta3)
        v2, v3 = qd[:, 1], qd[:, 2]
        w1, w2, w3, w4 = qdd.T
        a2, gx, gy, gz = self.a2, self.gx, self.gy, self.gz
        vg2 = (v2 + v3) ** 2
        y = np.zeros((q.shape[0], 4, 9))
        # tau1 = m_total (w1 - gy) + M12 w2 + P w3 + Mdot12 v2 + Mdot13 v3
        y[:, 0, 0] = w1 - gy
        y[:, 0, 1] = c2 * w2 - s2 * v2 * v2
        y[:, 0, 2] = -s2 * w2 - c2 * v2 * v2
        y[:, 0, 3] = a2 * (c2 * w2 - s2 * v2 * v2)
        y[:, 0, 4] = cg * (w2 + w3) - sg * vg2
        y[:, 0, 5] = -sg * (w2 + w3) - cg * vg2
        # tau2 = M12 w1 + M22 w2 + M23 w3 + a2 Q' v3 (2 v2 + v3) + g2
        arm2 = c2 * w1 + gx * s2 - gy * c2
        y[:, 1, 1] = arm2
        y[:, 1, 2] = -s2 * w1 + gx * c2 + gy * s2
        y[:, 1, 3] = a2 * arm2
        cross = v3 * (2.0 * v2 + v3)
        y[:, 1, 4] = cg * w1 + a2 * c3 * (2.0 * w2 + w3) - a2 * s3 * cross + gx * sg - gy * cg
        y[:, 1, 5] = -sg * w1 - a2 * s3 * (2.0 * w2 + w3) - a2 * c3 * cross + gx * cg + gy * sg
        y[:, 1, 6] = w2
        y[:, 1, 7] = w3
        # tau3 = P w1 + M23 w2 + M33 w3 - a2 Q' v2^2 + g3
        y[:, 2, 4] = cg * w1 + a2 * c3 * w2 + a2 * s3 * v2 * v2 + gx * sg - gy * cg
        y[:, 2, 5] = -sg * w1 - a2 * s3 * w2 + a2 * c3 * v2 * v2 + gx * cg + gy * sg
        y[:, 2, 7] = w2 + w3
        # tau4 = m4 (w4 - gz)
        y[:, 3, 8] = w4 - gz
        return y[0] if single else y

    def __call__(self, q, qd, qdd) -> np.ndarray:
        """Y, (N, 4, 48) for N x 4 inputs (or (4, 48) for one sample): tau = Y pi."""
        single = np.ndim(q) == 1
        q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        y = np.zeros((q.shape[0], 4, NUM_STANDARD))
        y[:, :, :INERTIAL] = self.lumped(q, qd, qdd) @ self.lumping
        joints = np.arange(4)
        y[:, joints, INERTIAL + joints] = qd
        y[:, joints, INERTIAL + 4 + joints] = np.sign(qd)
        return y[0] if single else y


def frame_change(rotation, translation) -> np.ndarray:
    """T (10 x 10): the parameters of a body in frame B from those in frame A, where
    frame A sits in B at (rotation, translation): m' = m, h' = R h + m p,
    I'^O = R I^O R^T - [p]x [Rh]x - [Rh]x [p]x - m [p]x^2 (linear in the ten)."""
    r = np.asarray(rotation, dtype=float)
    p = np.asarray(translation, dtype=float)
    out = np.zeros((10, 10))
    for j in range(10):
        e = np.zeros(10)
        e[j] = 1.0
        m, h = e[0], e[1:4]
        inertia = np.array([[e[4], e[5], e[7]], [e[5], e[6], e[8]], [e[7], e[8], e[9]]])
        rh = r @ h
        px, rhx = _skew(p), _skew(rh)
        moved = r @ inertia @ r.T - px @ rhx - rhx @ px - m * px @ px
        out[:, j] = [m, *(rh + m * p), moved[0, 0], moved[0, 1], moved[1, 1], moved[0, 2],
                     moved[1, 2], moved[2, 2]]
    return out


def _skew(v) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _frame_changes(description: RobotDescription) -> list[np.ndarray]:
    """Per link, T (10 x 10) from the parameters in DH frame k to those in the frame of
    Pinocchio's joint k (where its regressor's columns are)."""
    from scara_kinematics.core.pinocchio_model import body_placement

    changes = []
    for k in range(4):
        placement = body_placement(description, k)
        changes.append(frame_change(placement[:3, :3], placement[:3, 3]))
    return changes


def pinocchio_regressor(description: RobotDescription, q, qd, qdd) -> np.ndarray:
    """The twin: Pinocchio's joint-torque regressor (parameters of body k in the frame of
    joint k) times the change to DH frame k, plus the same friction columns (4 x 48)."""
    return ChainRegressor(description)(q, qd, qdd)


class ChainRegressor:
    """Y(q, qd, qdd) of any arm of the class, from Pinocchio's joint-torque regressor
    (computeJointTorqueRegressor, one sample at a time) moved to the DH frames: the
    regressor of every arm but the seed's PRRP, whose closed form (Regressor) is written
    out."""

    def __init__(self, description: RobotDescription) -> None:
        import pinocchio as pin
        from scara_kinematics.core.pinocchio_model import build_pinocchio_model

        self._pin = pin
        self.description = description
        self.model = build_pinocchio_model(description)
        self.data = self.model.createData()
        changes = _frame_changes(description)
        self.change = np.zeros((INERTIAL, INERTIAL))
        for k in range(4):
            self.change[10 * k:10 * k + 10, 10 * k:10 * k + 10] = changes[k]

    def __call__(self, q, qd, qdd) -> np.ndarray:
        """Y, (N, 4, 48) for N x 4 inputs (or (4, 48) for one sample): tau = Y pi."""
        single = np.ndim(q) == 1
        q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        y = np.zeros((q.shape[0], 4, NUM_STANDARD))
        regressor = self._pin.computeJointTorqueRegressor
        for i in range(q.shape[0]):
            y[i, :, :INERTIAL] = regressor(self.model, self.data, q[i], qd[i], qdd[i])
        y[:, :, :INERTIAL] = y[:, :, :INERTIAL] @ self.change
        joints = np.arange(4)
        y[:, joints, INERTIAL + joints] = qd
        y[:, joints, INERTIAL + 4 + joints] = np.sign(qd)
        return y[0] if single else y


def make_regressor(description: RobotDescription):
    """The arm's regressor: the written-out closed form on the seed, the chain's on any
    other arm of the class."""
    return Regressor(description) if description.seed_shaped else ChainRegressor(description)
