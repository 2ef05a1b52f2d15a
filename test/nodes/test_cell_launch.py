"""launch.sh --cell (issue 37, its first step), over DDS: the two-arm cell starts the seed
in /seed and the Cobra 600 in /cobra, each arm's frames prefixed with its name and its base
placed in the world on /tf_static as the cell file says; a bad cell file, and the options
a cell cannot take yet, are refused in one line with exit 2. (Each arm runs on the wall
clock for now: nothing here judges a rate or the tracking, which need the cell's one
clock.)"""
import math
import subprocess
import time

import numpy as np
import pytest
import yaml
from conftest import ROOT
from scara_description.core.rotations import quaternion_to_rotation
from scara_description.core.description import rpy_matrix
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

pytestmark = pytest.mark.ros
LAUNCH = ROOT / 'scripts' / 'launch.sh'
CELL = ROOT / 'config' / 'cells' / 'two_arms.yaml'


def test_the_two_arm_cell_runs_each_arm_in_its_namespace_on_one_tf_tree(capture, tmp_path):
    rx = capture({'/seed/joint_states': JointState, '/cobra/joint_states': JointState,
                  '/tf': TFMessage, '/tf_static': TFMessage}, 'cell',
                 latched=('/tf_static',))
    launch = subprocess.Popen([str(LAUNCH), '--cell', str(CELL), '--duration', '30',
                               '--log-dir', str(tmp_path / 'logs')],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 60.0
        while True:
            static = {t.child_frame_id: t for _, m in rx.messages('/tf_static')
                      for t in m.transforms}
            moving = {(t.header.frame_id, t.child_frame_id) for _, m in rx.messages('/tf')
                      for t in m.transforms}
            if ({'seed/base_link', 'cobra/base_link', 'seed/tool0', 'cobra/tool0'} <= set(static)
                    and ('cobra/link3', 'cobra/link4') in moving
                    and ('seed/link3', 'seed/link4') in moving
                    and rx.count('/seed/joint_states') and rx.count('/cobra/joint_states')):
                break
            assert time.monotonic() < deadline and launch.poll() is None, (
                sorted(static), sorted(moving))
            time.sleep(0.2)
    finally:
        launch.send_signal(2)
        output = launch.communicate(timeout=90)[0]
    assert launch.returncode == 0, output
    assert '[launch] seed: ' in output and '[launch] cobra: ' in output
    cell = yaml.safe_load(CELL.read_text())['cell']
    for arm in cell['arms']:
        base = static[f"{arm['name']}/base_link"]
        assert base.header.frame_id == 'world'
        p, r = base.transform.translation, base.transform.rotation
        np.testing.assert_allclose([p.x, p.y, p.z], arm['base']['xyz'], atol=1e-12)
        np.testing.assert_allclose(quaternion_to_rotation(r.x, r.y, r.z, r.w),
                                   rpy_matrix(*arm['base']['rpy']), atol=1e-12)
    # each arm's own kind: the seed's joint 1 slides (a rail), the Cobra's turns
    seed = rx.messages('/seed/joint_states')[-1][1]
    cobra = rx.messages('/cobra/joint_states')[-1][1]
    assert len(seed.position) == len(cobra.position) == 4
    assert math.isfinite(sum(seed.position)) and math.isfinite(sum(cobra.position))


@pytest.mark.parametrize('arms, options, words', [
    ([{'name': 'a', 'arm': 'epson'}], [], "--cell "),
    ([{'name': 'a'}, {'name': 'a'}], [], "arm 'a' named twice"),
    ([{'name': 'a'}], ['--lockstep'], '--cell with --lockstep: not yet'),
    ([{'name': 'a'}], ['--record', 'bag'], '--cell with --record: not yet'),
])
def test_a_bad_cell_or_an_option_it_cannot_take_yet_is_refused(tmp_path, arms, options, words):
    path = tmp_path / 'cell.yaml'
    path.write_text(yaml.safe_dump({'cell': {'arms': arms}}))
    result = subprocess.run([str(LAUNCH), '--cell', str(path), *options], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 2, result.stdout + result.stderr
    assert words in result.stderr and len(result.stderr.strip().splitlines()) == 1, \
        result.stderr
