"""Parameter files as rcl reads them: which blocks apply to a node, layering, where a value
was set, and rcl's error text as one line (the strings below are rcl's, as printed by the
Jazzy wheels)."""
import pytest
from scara_bringup.suite import layered_parameter_files
from scara_runtime.parameter_files import (ParameterFileError, applies, check_readable,
                                           located_parameters, params_file_arguments,
                                           rcl_error_line, where_set)

NODE = '/scara/computed_torque_controller'


@pytest.mark.parametrize('key, matches', [
    ('/**', True), (NODE, True), ('/*/computed_torque_controller', True),
    ('/**/computed_torque_controller', True), ('/scara/*', True),
    ('computed_torque_controller', False),  # rcl reads it as /computed_torque_controller
    ('/other/computed_torque_controller', False), ('/scara', False)])
def test_which_blocks_apply_to_a_node(key, matches):
    assert applies(key, NODE) is matches


def test_later_files_win_and_each_value_knows_its_line(tmp_path):
    first, second = tmp_path / 'a.yaml', tmp_path / 'b.yaml'
    first.write_text('/**:\n  ros__parameters:\n    robot:\n      dh:\n        a: [0, 1, 2, 3]\n'
                     '    gains.kp: [1, 1, 1, 1]\n')
    second.write_text('# only what changes\n/scara/computed_torque_controller:\n'
                      '  ros__parameters:\n    robot.dh.a: [0, 5, 2, 3]\n'
                      '/other/node:\n  ros__parameters:\n    gains.kp: [9, 9, 9, 9]\n')
    found = located_parameters([str(first), str(second)], NODE)
    assert found['robot.dh.a'] == ([0, 5, 2, 3], str(second), 4)
    assert found['gains.kp'] == ([1, 1, 1, 1], str(first), 6)  # /other/node is not ours
    assert where_set([str(first), str(second)], NODE, 'gains.kp') == f'{first}:6'
    assert where_set([str(first)], NODE, 'watchdog.timeout') is None


def test_missing_unreadable_and_malformed_files_are_one_line(tmp_path):
    with pytest.raises(ParameterFileError, match='no such file'):
        check_readable(str(tmp_path / 'nothing.yaml'))
    with pytest.raises(ParameterFileError, match=r'cannot read \(is a directory\)'):
        check_readable(str(tmp_path))
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    dh: [1, 2\n')
    with pytest.raises(ParameterFileError, match=r'bad\.yaml: line 4: not valid YAML'):
        located_parameters([str(bad)], NODE)


def test_rcl_errors_become_one_line_with_file_and_line():
    semantic = ("failed to initialize rcl: Couldn't parse params file: '--params-file bad1.yaml'"
                ". Error: Sequences can only be values and not keys in params. Error at line 2"
                "\n, at /project/src/parse.c:841, at /project/src/rcl/arguments.c:415")
    assert rcl_error_line(semantic) == ('bad1.yaml:2: Sequences can only be values and not '
                                        'keys in params')
    opening = ("failed to initialize rcl: Couldn't parse params file: '--params-file x.yaml'. "
               "Error: Error opening YAML file, at /project/src/parser.c:271, at "
               "/project/src/rcl/arguments.c:415")
    assert rcl_error_line(opening) == 'x.yaml: cannot read'
    other = ("failed to initialize rcl: Couldn't parse parameter override rule: '-p foo'. Error:"
             " Expected at least one node name or wildcard, at /project/src/rcl/arguments.c:9")
    line = rcl_error_line(other)
    assert line.startswith("bad ROS arguments: Couldn't parse parameter override rule: '-p foo'")
    assert '\n' not in line and '/project/' not in line


def test_params_file_arguments_are_the_ros_ones_only():
    argv = ['node', '--params-file', 'not-ros.yaml', '--ros-args', '--params-file', 'a.yaml',
            '-p', 'x:=1', '--params-file', 'b.yaml', '--', 'tail']
    assert params_file_arguments(argv) == ['a.yaml', 'b.yaml']


def test_the_layering_of_launch_sh_and_the_launch_file():
    layered = ['d.yaml', 'a.yaml', 'b.yaml']
    assert layered_parameter_files('d.yaml', ['a.yaml', 'b.yaml']) == layered
    assert layered_parameter_files('d.yaml', ' a.yaml, b.yaml ,') == layered
    assert layered_parameter_files('d.yaml', 'a.yaml', use_default=False) == ['a.yaml']
    assert layered_parameter_files('d.yaml', '') == ['d.yaml']
