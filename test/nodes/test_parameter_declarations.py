"""Nodes declare from their schema: each node of the suite, built with config/scara.yaml,
declares exactly its schema's parameters (with the robot's, and rclpy's own), each with
the schema's type of access (read-only or live) and its description."""
import socket

import pytest
import rclpy
from conftest import CONFIG
from scara_bringup.suite import HOSTABLE
from scara_description.core.description import PARAMETERS as ROBOT
from scara_description.core.description import load_description

pytestmark = pytest.mark.ros
#: declared by rclpy itself on every node
RCLPY = {'use_sim_time', 'start_type_description_service'}


def free_port() -> int:
    with socket.socket() as probe:  # (the viewer and the bridge listen on it)
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


def expected_names(schema, joints, profile='sine'):
    names = set()
    for parameter in schema:
        if parameter.when and parameter.when != f'profile {profile}':
            continue
        names |= set(parameter.names(joints))
    return names


@pytest.mark.parametrize('node', HOSTABLE, ids=lambda n: n.executable)
def test_a_node_declares_its_schema_and_nothing_else(node):
    joints = load_description(CONFIG).joint_names
    context = rclpy.Context()
    rclpy.init(args=['--ros-args', '--params-file', str(CONFIG), '-p', f'port:={free_port()}',
                     '--log-level', 'warn'], context=context)
    try:
        built = node.node_class()(context=context)
        try:
            names = set(built.list_parameters([], 0).names)
            schema = node.schema()
            robot = {spec.name for spec in ROBOT}
            assert names - robot - RCLPY == expected_names(schema, joints)
            descriptors = dict(zip(sorted(names), built.describe_parameters(sorted(names))))
            for parameter in schema:
                for name in parameter.names(joints):
                    if name not in descriptors:
                        continue  # (a profile's parameter, declared with that profile)
                    descriptor = descriptors[name]
                    assert descriptor.read_only == (not parameter.live), name
                    assert descriptor.description.startswith(parameter.descriptor_text), name
        finally:
            built.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_a_profile_declares_its_own_parameters_with_it():
    from scara_bringup.suite import SUITE

    reference = next(n for n in SUITE if n.key == 'reference')
    joints = load_description(CONFIG).joint_names
    for profile in ('quintic', 'excitation'):
        context = rclpy.Context()
        rclpy.init(args=['--ros-args', '--params-file', str(CONFIG), '-p',
                         f'profile:={profile}', '--log-level', 'warn'], context=context)
        try:
            built = reference.node_class()(context=context)
            names = set(built.list_parameters([], 0).names)
            built.destroy_node()
        finally:
            rclpy.try_shutdown(context=context)
        robot = {spec.name for spec in ROBOT}
        assert names - robot - RCLPY == expected_names(reference.schema(), joints, profile)
