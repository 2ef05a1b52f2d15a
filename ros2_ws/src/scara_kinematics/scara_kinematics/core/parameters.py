"""The parameters of kinematics_server and jacobian_publisher, declared once.
No rclpy import here (scara_runtime.parameter_schema)."""
from __future__ import annotations

from scara_runtime.parameter_schema import DIAGNOSTICS, NodeSchema, Parameter

_SINGULARITY = ('|sin theta2| below which a configuration is near singular (det Jr = a2 sin '
                'theta2; dimensionless)')

_SERVICES = 'the compute_fk, compute_ik and compute_jacobian services'
KINEMATICS_SERVER = NodeSchema('kinematics_server', _SERVICES, (
    Parameter('ik.orientation_tolerance', 'double', 1e-6, 'accepted Frobenius distance of '
              'the pose rotation from Rx(pi/2) Rz(gamma) (dimensionless)', low=0.0, high=1.0,
              live=True),
    Parameter('ik.reach_tolerance', 'double', 1e-9, 'distance beyond the reach boundary '
              'still accepted', unit='m', low=0.0, high=0.01, live=True),
    Parameter('ik.quaternion_tolerance', 'double', 1e-6, 'accepted | |q| - 1 | of a requested '
              'orientation (dimensionless)', low=0.0, high=0.1, live=True),
    Parameter('singularity_threshold', 'double', 0.05, _SINGULARITY, low=0.0, high=1.0,
              live=True),
), (DIAGNOSTICS,))

JACOBIAN_PUBLISHER = NodeSchema('jacobian_publisher', 'the Jacobian of every joint state', (
    Parameter('singularity_threshold', 'double', 0.05, _SINGULARITY + ': near_singular is '
              'set', low=0.0, high=1.0, live=True),
), (DIAGNOSTICS,))
