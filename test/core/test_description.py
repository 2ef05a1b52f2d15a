"""The robot description: the default file is DESIGN §1's table; bad configs are refused."""
import copy
import math

import numpy as np
import pytest
from conftest import CONFIG
from scara_description.core.description import (ConfigError, from_parameters, load_description,
                                                parameters_from_yaml)


@pytest.fixture(scope='module')
def default_params():
    return parameters_from_yaml(str(CONFIG))


def test_default_file_is_the_design_table():
    robot = load_description(str(CONFIG))
    assert robot.joint_names == ('joint1', 'joint2', 'joint3', 'joint4')
    assert robot.joint_types == ('prismatic', 'revolute', 'revolute', 'prismatic')
    # DESIGN §1 DH table in SI units (the seed's mm divided by 1000).
    np.testing.assert_array_equal(robot.dh_a, [0.0, 0.400, 0.250, 0.0])
    np.testing.assert_array_equal(robot.dh_d, [0.0, 0.2577, 0.0, 0.0])
    np.testing.assert_array_equal(robot.dh_alpha, [math.pi / 2, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(robot.dh_theta, [0.0] * 4)
    np.testing.assert_array_equal(robot.initial_positions, [0.08, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(robot.lower, [0.0, -2.9, -2.9, 0.0])
    np.testing.assert_array_equal(robot.upper, [0.5, 2.9, 2.9, 0.2])
    np.testing.assert_array_equal(robot.velocity_limit, [1.0, 3.0, 4.0, 0.5])
    np.testing.assert_array_equal(robot.effort_limit, [200.0, 50.0, 30.0, 100.0])
    np.testing.assert_array_equal(robot.gravity, [0.0, -9.80665, 0.0])
    np.testing.assert_array_equal(robot.mass, [5.0, 3.0, 2.0, 0.5])
    np.testing.assert_array_equal(robot.com, [[0, 0, 0], [-0.2, 0, 0], [-0.125, 0, 0],
                                              [0, 0, -0.1]])
    diagonals = [(0.05, 0.05, 0.05), (0.0018, 0.0409, 0.0409),
                 (0.000833, 0.010833, 0.010833), (0.001679, 0.001679, 0.000025)]
    for k, diagonal in enumerate(diagonals):
        np.testing.assert_array_equal(robot.inertia[k], np.diag(diagonal))
    assert robot.base_frame and robot.tool_frame


def test_description_is_immutable():
    robot = load_description(str(CONFIG))
    with pytest.raises(Exception):
        robot.mass[0] = 1.0
    with pytest.raises(Exception):
        robot.base_frame = 'x'


def test_link_frame_is_moved_into_the_dh_frame(default_params):
    # The seed's Part 5 method: a link given in its own frame, rotated by yaw = pi/2
    # about z and offset by T. Rz(pi/2) maps x to y, so the diagonal (a, b, c) becomes
    # (b, a, c) and the centre (cx, 0, 0) becomes (0, cx, 0) + T.
    params = dict(default_params)
    rpy = [0.0] * 12
    rpy[3 + 2] = math.pi / 2
    offset = [0.0] * 12
    offset[3:6] = [0.01, 0.02, 0.03]
    params['robot.links.frame_rpy'] = rpy
    params['robot.links.frame_offset'] = offset
    robot = from_parameters(params)
    np.testing.assert_allclose(robot.inertia[1], np.diag([0.0409, 0.0018, 0.0409]),
                               atol=1e-15)
    np.testing.assert_allclose(robot.com[1], [0.01, -0.2 + 0.02, 0.03], atol=1e-15)


def _with(params, name, value):
    changed = copy.deepcopy(params)
    changed[name] = value
    return changed


BAD = [
    ('robot.dh.a', [0.0, 0.4, 0.25], 'expected 4 values'),
    ('robot.links.com', [0.0] * 11, 'expected 12 values'),
    ('robot.joint_types', ['prismatic', 'revolute', 'helical', 'prismatic'],
     'unknown joint type'),
    ('robot.links.mass', [5.0, -3.0, 2.0, 0.5], 'mass must be positive'),
    ('robot.links.inertia', [0.05, 0.05, 0.05, 0, 0, 0,
                             0.0018, 0.0409, -0.0409, 0, 0, 0,
                             0.000833, 0.010833, 0.010833, 0, 0, 0,
                             0.001679, 0.001679, 0.000025, 0, 0, 0], 'not positive definite'),
    # positive definite but 0.001 + 0.001 < 0.05: no rigid body has these moments
    ('robot.links.inertia', [0.05, 0.05, 0.05, 0, 0, 0,
                             0.001, 0.001, 0.05, 0, 0, 0,
                             0.000833, 0.010833, 0.010833, 0, 0, 0,
                             0.001679, 0.001679, 0.000025, 0, 0, 0], 'triangle inequality'),
    ('robot.limits.lower', [0.0, 3.0, -2.9, 0.0], 'is above'),
    ('robot.gravity', [0.0, float('nan'), 0.0], 'not a finite number'),
    ('robot.joint_names', ['j', 'j', 'k', 'l'], 'unique'),
    ('robot.initial_positions', [0.9, 0.0, 0.0, 0.0], 'outside the limits'),
]


@pytest.mark.parametrize('name,value,why', BAD, ids=[f'{b[0]}:{b[2]}' for b in BAD])
def test_bad_config_is_refused_naming_the_parameter(default_params, name, value, why):
    with pytest.raises(ConfigError) as error:
        from_parameters(_with(default_params, name, value))
    message = str(error.value)
    assert name in message and why in message
    assert '\n' not in message


def test_missing_parameter_is_named(default_params):
    params = dict(default_params)
    del params['robot.limits.effort']
    with pytest.raises(ConfigError, match=r'robot\.limits\.effort: missing'):
        from_parameters(params)


def test_bad_file_names_the_file_and_parameter(tmp_path, default_params):
    text = CONFIG.read_text().replace('mass: [5.0, 3.0, 2.0, 0.5]', 'mass: [5.0, 3.0, 2.0]')
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ConfigError, match=r'bad\.yaml: robot\.links\.mass = .*expected 4'):
        load_description(str(path))
    with pytest.raises(ConfigError, match='cannot read'):
        load_description(str(tmp_path / 'missing.yaml'))
