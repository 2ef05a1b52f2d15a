"""Workspace maps: the measures against the hand formulas, and scripts/workspace.sh's files."""
import json
import math
import subprocess
import sys

import numpy as np
from conftest import CONFIG, ROOT
from scara_description.core.description import load_description
from scara_kinematics.core.model import kinematic_model
from scara_kinematics.core.workspace import task_measures, workspace_maps

MODEL = kinematic_model(load_description(str(CONFIG)))


def test_manipulability_is_a2_sin_theta2_and_the_condition_is_infinite_where_it_vanishes():
    rng = np.random.default_rng(4)
    q = rng.uniform(-2.9, 2.9, (1000, 4))
    q[:10, 1] = 0.0  # on the singular set
    _, w, positional, condition = task_measures(MODEL, q)
    # DESIGN §1: det of the (vx, vy, vz, wy) rows = a2 sin theta2, a2 = 0.4 m
    np.testing.assert_allclose(w, 0.4 * np.abs(np.sin(q[:, 1])), atol=1e-12)
    assert np.isinf(condition[:10]).all() and np.isfinite(condition[10:]).all()
    assert (condition[10:] >= 1.0).all() and (positional >= 0).all()
    # cond of the scaled Jr by SVD, one by one (a second route: numpy.linalg.cond)
    from scara_kinematics.core.jacobian import TASK_ROWS, jacobian
    for k in range(10, 20):
        jr = jacobian(MODEL, q[k])[list(TASK_ROWS)]
        jr[3] *= MODEL.forearm
        assert math.isclose(condition[k], np.linalg.cond(jr), rel_tol=1e-9)


def test_the_maps_cover_what_the_arm_reaches():
    result = workspace_maps(MODEL, count=200_000, bins=50, seed=1)
    maps, summary = result['maps'], result['summary']
    for grid in maps.values():
        assert grid.count.sum() == 200_000
    # the quill spans y0 in [-(0.2577 + 0.2), -0.2577]; the arm reaches |x0| <= a2 + a3
    low, high = summary['tool_box_min_m'], summary['tool_box_max_m']
    assert -0.4577 - 1e-9 <= low[1] and high[1] <= -0.2577 + 1e-9
    assert max(abs(low[0]), abs(high[0])) <= 0.65 + 1e-9
    # the arm plane: at most the disc of radius a2 + a3 = 0.65 m swept 0.5 m along the
    # rail, pi 0.65^2 + 1.3 * 0.5 = 1.98 m^2, plus the cells the boundary cuts (a
    # perimeter of ~5 m over cells of ~0.03 m: < 0.2 m^2); at least that minus the
    # holes the joint limits leave near the axis (< 0.5 m^2)
    area = summary['arm_plane_reached_area_m2']
    assert 1.98 - 0.5 < area < 1.98 + 0.2
    assert 0 < summary['share_near_singular'] < 0.01  # |sin theta2| < 0.01 of 5.8 rad


def test_the_script_writes_the_figures_and_a_strict_json(tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'workspace.py'), str(tmp_path),
                          '--configurations', '20000', '--bins', '40'],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    for name in ('workspace.png', 'manipulability.png', 'condition.png'):
        assert (tmp_path / name).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    document = json.loads((tmp_path / 'workspace.json').read_text(),
                          parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    assert document['configurations'] == 20000
    assert set(document['maps']) == {'arm_plane', 'quill_section', 'joint_plane'}
    bad = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'workspace.py'), str(tmp_path),
                          '--configurations', '5'], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and 'at least 1000' in bad.stderr
