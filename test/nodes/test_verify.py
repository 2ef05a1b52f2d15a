"""scripts/verify.sh end to end (on simulated time, the closed loop in lockstep): both
experiments recorded, the plots written, the summary's verdict; and plot_bag.py's
figures from the kinematic bag."""
import json
import os
import subprocess
import sys

import pytest
from conftest import ROOT

pytestmark = pytest.mark.ros


@pytest.fixture(scope='module')
def report(tmp_path_factory):
    outdir = tmp_path_factory.mktemp('verify') / 'report'
    # on the simulator's clock (the closed loop in lockstep): the 5 s are simulated, so a
    # slow machine records as many states as a fast one
    result = subprocess.run([str(ROOT / 'scripts' / 'verify.sh'), str(outdir), '--lockstep'],
                            capture_output=True, text=True, timeout=300,
                            env={**os.environ, 'SCARA_VERIFY_SECONDS': '5'})
    assert result.returncode == 0, result.stdout + result.stderr
    return outdir


def test_the_report_has_its_plots_and_verdict(report):
    for name in ('kinematic_efforts.png', 'closed_loop_tracking.png',
                 'closed_loop_efforts.png', 'kinematic_positions.png'):
        data = (report / name).read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 20_000, name
    summary = (report / 'summary.md').read_text()
    assert 'Result: PASS' in summary and 'max abs(simulator - closed form)' in summary
    assert (report / 'kinematic_bag' / 'metadata.yaml').exists()
    assert (report / 'closed_loop_bag' / 'metadata.yaml').exists()


def test_plot_bag_figures_from_the_kinematic_bag(report, tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'plot_bag.py'),
                             str(report / 'kinematic_bag'), str(tmp_path), '--json'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout)
    # the simulator's reported effort is the inverse dynamics along the reference
    assert max(figures['max_sim_vs_closed_form']) <= 1e-9
    assert max(figures['max_closed_form_vs_pinocchio']) <= 1e-9
    assert figures['matched_states'] > 3000
    assert (tmp_path / 'efforts.png').exists()


def test_plot_bag_refuses_what_is_not_a_bag(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'plot_bag.py'),
                             str(tmp_path), str(tmp_path / 'out')],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and 'not a bag directory' in result.stderr
