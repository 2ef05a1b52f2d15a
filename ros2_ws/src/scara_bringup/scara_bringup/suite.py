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
    and its Node class as ``module:Class``."""

    key: str
    package: str
    executable: str
    target: str

    def node_class(self):
        module, name = self.target.split(':')
        return getattr(importlib.import_module(module), name)


SUITE: tuple[SuiteNode, ...] = (
    SuiteNode('reference', 'scara_control', 'reference_generator',
              'scara_control.nodes.reference_generator:ReferenceGenerator'),
    SuiteNode('simulator', 'scara_dynamics', 'joint_state_simulator',
              'scara_dynamics.nodes.joint_state_simulator:JointStateSimulator'),
    SuiteNode('controller', 'scara_control', 'computed_torque_controller',
              'scara_control.nodes.computed_torque_controller:ComputedTorqueController'),
    SuiteNode('jacobian', 'scara_kinematics', 'jacobian_publisher',
              'scara_kinematics.nodes.jacobian_publisher:JacobianPublisher'),
    SuiteNode('state', 'scara_description', 'state_publisher',
              'scara_description.nodes.state_publisher:StatePublisher'),
    SuiteNode('kinematics', 'scara_kinematics', 'kinematics_server',
              'scara_kinematics.nodes.kinematics_server:KinematicsServer'),
    SuiteNode('dynamics', 'scara_dynamics', 'dynamics_server',
              'scara_dynamics.nodes.dynamics_server:DynamicsServer'),
)
#: Started on request (scripts/launch.sh --view, scripts/view.sh), hostable in the container.
VIEWER = SuiteNode('viewer', 'scara_viz', 'viewer', 'scara_viz.nodes.viewer:Viewer')
#: Started on request (scripts/launch.sh --foxglove), hostable in the container.
BRIDGE = SuiteNode('foxglove', 'scara_viz', 'foxglove_bridge',
                   'scara_viz.nodes.foxglove_bridge:FoxgloveBridge')
HOSTABLE: tuple[SuiteNode, ...] = SUITE + (VIEWER, BRIDGE)
#: The package of each hostable executable (its ``ros2 run`` package).
PACKAGE_OF: dict[str, str] = {node.executable: node.package for node in HOSTABLE}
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
