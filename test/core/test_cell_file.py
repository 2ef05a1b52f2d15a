"""Cell files (issue 37's first part, in the core; no ROS): the shipped two-arm cell loads
into the seed and the Cobra 600 over the same default, each base placed in the world with
its up along the world's z; a bad file is refused in one line naming the entry and why."""
import math

import numpy as np
import pytest
import yaml
from conftest import CONFIG, ROOT
from scara_bringup.cell_file import CellError, load_cell
from scara_description.core.description import load_description

ARMS = ROOT / 'config' / 'arms'


def cell_of(tmp_path, arms, **more):
    path = tmp_path / 'cell.yaml'
    path.write_text(yaml.safe_dump({'cell': {'arms': arms, **more}}))
    return load_cell(path, CONFIG, ARMS)


def test_the_two_arm_cell_is_the_seed_and_a_cobra_facing_it_with_z_up():
    cell = load_cell(ROOT / 'config' / 'cells' / 'two_arms.yaml', CONFIG, ARMS)
    assert cell.world_frame == 'world'
    seed, cobra = cell.arms
    assert (seed.namespace, seed.frame_prefix, cobra.namespace) == ('/seed', 'seed/', '/cobra')
    robots = [load_description(*arm.files) for arm in cell.arms]
    assert robots[0].joint_types == ('prismatic', 'revolute', 'revolute', 'prismatic')
    assert robots[1].joint_types == ('revolute', 'revolute', 'prismatic', 'revolute')
    for arm, robot in zip(cell.arms, robots):
        up = -robot.gravity / np.linalg.norm(robot.gravity)  # in the arm's base frame
        np.testing.assert_allclose(arm.base_in_world()[:3, :3] @ up, [0, 0, 1], atol=1e-12)
    # facing each other: the Cobra's x0 (its arm at q = 0) points back at the seed's base
    np.testing.assert_allclose(cobra.base_in_world()[:3, 0], [-1, 0, 0], atol=1e-12)
    assert cobra.xyz == (1.1, 0.0, 0.0)
    # the quaternion is the rotation's: Rx(pi/2) is (sin(pi/4), 0, 0, cos(pi/4))
    np.testing.assert_allclose(seed.base_quaternion(),
                               [math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)],
                               atol=1e-12)


def test_an_arms_own_files_come_after_its_preset(tmp_path):
    mine = tmp_path / 'mine.yaml'
    mine.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'robot': {'initial_positions': [0.1, 0.6, 0.05, 0.0]}}}}))
    cell = cell_of(tmp_path, [{'name': 'a', 'arm': 'cobra600', 'params_files': ['mine.yaml']}])
    files = cell.arms[0].files
    assert files[0] == str(CONFIG) and files[1].endswith('cobra600.yaml')
    assert files[2] == str(mine)
    assert load_description(*files).initial_positions.tolist() == [0.1, 0.6, 0.05, 0.0]


def test_an_arm_may_host_only_some_of_its_nodes(tmp_path):
    cell = cell_of(tmp_path, [{'name': 'a', 'nodes': ['reference', 'simulator']},
                              {'name': 'b'}])
    assert cell.arms[0].nodes == ('reference', 'simulator') and cell.arms[1].nodes is None


@pytest.mark.parametrize('arms, more, words', [
    ([], {}, 'cell.arms: expected a list of one arm or more'),
    ([{'name': 'a'}, {'name': 'a'}], {}, "arm 'a' named twice"),
    ([{'name': '1arm'}], {}, "cell.arms[0].name = '1arm': expected a name like arm1"),
    ([{'name': 'a', 'arm': 'epson'}], {}, "arm 'a': arm 'epson': no such arm preset"),
    ([{'name': 'a', 'params_files': ['absent.yaml']}], {}, 'absent.yaml: no such file'),
    ([{'name': 'a', 'base': {'xyz': [0, 0]}}], {}, "arm 'a': base.xyz = [0, 0]: expected 3"),
    ([{'name': 'a', 'base': {'rpy': [0, 'x', 0]}}], {}, 'base.rpy'),
    ([{'name': 'a', 'colour': 'red'}], {}, 'cell.arms[0].colour: unknown key'),
    ([{'name': 'world'}], {}, "arm 'world' has the world frame's name"),
    ([{'name': 'a'}], {'world_frame': ''}, 'cell.world_frame'),
    ([{'name': 'a', 'nodes': 'simulator'}], {}, "nodes = 'simulator': expected a list"),
    ([{'name': 'a', 'nodes': ['simulator', 'simulator']}], {}, 'each at most once'),
    ([{'name': 'a', 'nodes': []}], {}, 'nodes = []'),
])
def test_a_bad_cell_is_refused_in_one_line(tmp_path, arms, more, words):
    with pytest.raises(CellError) as error:
        cell_of(tmp_path, arms, **more)
    assert words in str(error.value) and '\n' not in str(error.value), str(error.value)
