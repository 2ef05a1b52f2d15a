"""Parameters declared once: the schemas are well formed, every node of the suite has one,
and the pages written from them (docs/parameters.md, config/scara.yaml's commented node
defaults) are not stale."""
import subprocess
import sys

import pytest
import yaml
from conftest import CONFIG, ROOT
from scara_bringup.parameter_reference import commented_defaults, parameter_file, schema_of
from scara_bringup.suite import HOSTABLE
from scara_description.core.description import load_description
from scara_runtime.parameter_schema import NodeSchema, Parameter


def test_the_parameter_page_and_the_commented_defaults_are_not_stale():
    result = subprocess.run([sys.executable, 'scripts/generate_parameters.py', '--check'],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_every_hostable_node_has_a_schema_of_its_name():
    for node in HOSTABLE:
        assert node.schema().node == node.executable
        assert schema_of(f'/scara/{node.executable}') is node.schema()


@pytest.mark.parametrize('kwargs, words', [
    (dict(type='float', default=1.0), "type 'float' is not one of"),
    (dict(type='double', default=1.0), 'needs its range'),
    (dict(type='int', default=1, low=0, high=2, live=True), 'only doubles, arrays and choices'),
    (dict(type='double[]', default=None), 'not said what it derives from'),
])
def test_a_malformed_parameter_is_refused_with_why(kwargs, words):
    with pytest.raises(ValueError, match=words):
        Parameter(**{'name': 'x', 'description': 'd', **kwargs})


def test_a_schema_that_names_a_parameter_twice_is_refused():
    one = Parameter('x', 'bool', False, 'd')
    with pytest.raises(ValueError, match=r"declared twice: \['x'\]"):
        NodeSchema('n', 's', (one,), (NodeSchema('m', 's', (one,)),))


def test_the_commented_defaults_are_a_parameter_file_once_uncommented():
    # every line of the block, '# ' removed, parses as YAML: each node's own parameters with
    # the schema's defaults (a hand check of three: sine profile, 1 kHz, rk4)
    lines = commented_defaults(load_description(CONFIG))
    document = yaml.safe_load('\n'.join(line[2:] for line in lines if line.startswith('# ')))
    reference = document['/**/reference_generator']['ros__parameters']
    assert reference['profile'] == 'sine' and reference['rate_hz'] == 1000.0
    assert document['/**/joint_state_simulator']['ros__parameters']['integrator'] == 'rk4'
    # derived defaults are the robot's: q0 = robot.initial_positions (DESIGN §1)
    assert reference['start_positions'] == [0.08, 0.0, 0.0, 0.0]
    # one parameter per joint for a {joint} name
    constraints = document['/**/computed_torque_controller']['ros__parameters']['constraints']
    assert sorted(k for k in constraints if k.startswith('joint')) == [
        'joint1', 'joint2', 'joint3', 'joint4']


def test_print_params_text_is_the_values_commented_from_the_schema():
    text = '\n'.join(parameter_file({'/scara/joint_state_simulator': {
        'rate_hz': 500.0, 'clock.publish': True, 'robot.joint_names': ['a', 'b', 'c', 'd']}}))
    document = yaml.safe_load(text)
    assert document == {'/scara/joint_state_simulator': {'ros__parameters': {
        'rate_hz': 500.0, 'clock': {'publish': True},
        'robot': {'joint_names': ['a', 'b', 'c', 'd']}}}}
    assert '# Hz; [1, 20000]' in text


def test_numpy_values_are_written_as_plain_yaml_numbers():
    """numpy's floats are floats, but their repr is np.float64(...): not YAML (the
    controller's gains were written so on the parameter page once)."""
    import numpy as np
    from scara_bringup.parameter_reference import yaml_value

    assert yaml_value([np.float64(400.0), np.float64(0.1)]) == '[400.0, 0.1]'
    for path in (ROOT / 'docs' / 'parameters.md', CONFIG):
        assert 'np.' not in path.read_text(), path
