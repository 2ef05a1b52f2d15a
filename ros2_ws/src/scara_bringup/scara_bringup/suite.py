"""The suite's nodes, one module per executable, and SUITE: the one table of them.

The container (scara_bringup.container), scripts/launch.py and launch/scara.launch.py
all start the nodes from SUITE, in its order: setpoints are published before
the joint states of a tick, and the controller answers last.
"""
from __future__ import annotations

import dataclasses
import importlib
from typing import Sequence


@dataclasses.dataclass(frozen=True)
class SuiteNode:
    """One node of the suite: its short name in the container, where its executable is,
    its Node class as ``module:Class`` and its parameter schema as ``module:NAME``
    (scara_runtime.parameter_schema; imported without rclpy)."""

    key: str
    package: str
    executable: str
    target: str
    schema_target: str

    def node_class(self):
        return _load(self.target)

    def schema(self):
        return _load(self.schema_target)


def _load(target: str):
    module, name = target.split(':')
    return getattr(importlib.import_module(module), name)


SUITE: tuple[SuiteNode, ...] = (
    SuiteNode('reference', 'scara_control', 'reference_generator',
              'scara_control.nodes.reference_generator:ReferenceGenerator',
              'scara_control.core.parameters:REFERENCE'),
    SuiteNode('simulator', 'scara_dynamics', 'joint_state_simulator',
              'scara_dynamics.nodes.joint_state_simulator:JointStateSimulator',
              'scara_dynamics.core.parameters:SIMULATOR'),
    SuiteNode('controller', 'scara_control', 'computed_torque_controller',
              'scara_control.nodes.computed_torque_controller:ComputedTorqueController',
              'scara_control.core.parameters:CONTROLLER'),
    SuiteNode('jacobian', 'scara_kinematics', 'jacobian_publisher',
              'scara_kinematics.nodes.jacobian_publisher:JacobianPublisher',
              'scara_kinematics.core.parameters:JACOBIAN_PUBLISHER'),
    SuiteNode('state', 'scara_description', 'state_publisher',
              'scara_description.nodes.state_publisher:StatePublisher',
              'scara_description.core.parameters:STATE_PUBLISHER'),
    SuiteNode('kinematics', 'scara_kinematics', 'kinematics_server',
              'scara_kinematics.nodes.kinematics_server:KinematicsServer',
              'scara_kinematics.core.parameters:KINEMATICS_SERVER'),
    SuiteNode('dynamics', 'scara_dynamics', 'dynamics_server',
              'scara_dynamics.nodes.dynamics_server:DynamicsServer',
              'scara_dynamics.core.parameters:DYNAMICS_SERVER'),
)
#: Started on request (scripts/launch.sh --view, scripts/view.sh), hostable in the container.
VIEWER = SuiteNode('viewer', 'scara_viz', 'viewer', 'scara_viz.nodes.viewer:Viewer',
                   'scara_viz.core.parameters:VIEWER')
#: Started on request (scripts/launch.sh --foxglove), hostable in the container.
BRIDGE = SuiteNode('foxglove', 'scara_viz', 'foxglove_bridge',
                   'scara_viz.nodes.foxglove_bridge:FoxgloveBridge',
                   'scara_viz.core.parameters:BRIDGE')
HOSTABLE: tuple[SuiteNode, ...] = SUITE + (VIEWER, BRIDGE)
#: The package of each executable of the suite (its ``ros2 run`` package).
PACKAGE_OF: dict[str, str] = {**{node.executable: node.package for node in HOSTABLE},
                              'scara_container': 'scara_bringup'}
#: The nodes of the control loop, the container's default.
LOOP = ('reference', 'simulator', 'controller')


def layered_parameter_files(default: str, given: Sequence[str] | str = (),
                            use_default: bool = True) -> list[str]:
    """The parameter files every node gets, in order (ROS applies several
    ``--params-file`` in order, later values winning): ``default`` (config/scara.yaml)
    unless ``use_default`` is false, then ``given`` (a list, or a comma-separated string
    as a launch argument holds it)."""
    if isinstance(given, str):
        given = [path.strip() for path in given.split(',') if path.strip()]
    return ([default] if use_default else []) + list(given)
