"""The Pinocchio twin behind the same interface as ClosedFormDynamics."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
from scara_description.core.description import RobotDescription
from scara_kinematics.core.pinocchio_model import build_pinocchio_model

_ZERO = np.zeros(4)


class PinocchioDynamics:
    """rnea, crba, Coriolis matrix, gravity and aba on the model built from the description."""

    name = 'pinocchio'

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        self.model = build_pinocchio_model(description)
        self.data = self.model.createData()

    def mass_matrix(self, q) -> np.ndarray:
        m = pin.crba(self.model, self.data, np.asarray(q, dtype=float))
        return np.triu(m) + np.triu(m, 1).T  # crba fills the upper triangle

    def coriolis_matrix(self, q, qd) -> np.ndarray:
        return pin.computeCoriolisMatrix(self.model, self.data, np.asarray(q, dtype=float),
                                         np.asarray(qd, dtype=float)).copy()

    def coriolis(self, q, qd) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        return pin.rnea(self.model, self.data, q, np.asarray(qd, dtype=float), _ZERO) \
            - pin.computeGeneralizedGravity(self.model, self.data, q)

    def gravity(self, q) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self.data,
                                             np.asarray(q, dtype=float)).copy()

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        return pin.rnea(self.model, self.data, np.asarray(q, dtype=float),
                        np.asarray(qd, dtype=float), np.asarray(qdd, dtype=float)).copy()

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        return pin.aba(self.model, self.data, np.asarray(q, dtype=float),
                       np.asarray(qd, dtype=float), np.asarray(tau, dtype=float)).copy()

    def kinetic_energy(self, q, qd) -> float:
        return float(pin.computeKineticEnergy(self.model, self.data, np.asarray(q, dtype=float),
                                              np.asarray(qd, dtype=float)))

    def potential_energy(self, q) -> float:
        return float(pin.computePotentialEnergy(self.model, self.data,
                                                np.asarray(q, dtype=float)))
