"""verify.sh and identify.sh on an arm that is not the seed, over DDS (issue 35). A module
of its own: /clock is one topic for every suite on the domain (a cell of arms is issue
37), so no other suite may run beside these scripts' launches."""
import os
import subprocess

import numpy as np
import pytest
import yaml
from conftest import CONFIG, ROOT
from scara_description.arms import arm_file
from scara_description.core.description import flatten, from_parameters, load_description
from scara_dynamics.core.regressor import make_regressor, standard_parameters

pytestmark = pytest.mark.ros


def test_identify_sh_recovers_a_hidden_cobra_from_a_bag_recorded_over_dds(tmp_path):
    """identify.sh on an arm that is not the seed, end to end: launch.sh --arm cobra600
    runs the excitation in lockstep with the simulator on a hidden inertial set (heavier
    links, centres of mass moved, friction) and records the bag; identify.sh --arm
    cobra600 gives back the hidden set's torques on held-out states (through the
    identified file, loaded as a description: its links physical)."""
    hidden = {'links': {'mass': [9.0, 4.2, 1.9, 0.7],
                        'com': [-0.15, 0.01, 0.0, -0.12, -0.01, 0.02, 0.0, 0.0, -0.08,
                                0.0, 0.005, 0.01]},
              'friction': {'viscous': [1.0, 0.5, 4.0, 0.05],
                           'coulomb': [0.5, 0.3, 2.0, 0.02]}}
    settings = tmp_path / 'excitation.yaml'
    settings.write_text(yaml.safe_dump({
        '/**/joint_state_simulator': {'ros__parameters': {'robot': hidden}},
        '/**/reference_generator': {'ros__parameters': {
            'excitation': {'harmonics': 3, 'base_frequency': 0.2}}}}))
    bag = tmp_path / 'bag'
    launch = subprocess.run(
        [str(ROOT / 'scripts' / 'launch.sh'), '--arm', 'cobra600', '--params-file',
         str(settings), '--profile', 'excitation', '--lockstep', '--duration', '12',
         '--record', str(bag), '--nodes', 'reference,simulator,controller',
         '--namespace', '/idcobra', '--log-dir',
         str(tmp_path / 'logs')], capture_output=True, text=True, timeout=300)
    assert launch.returncode == 0, launch.stdout + launch.stderr
    out = tmp_path / 'identified.yaml'
    run = subprocess.run([str(ROOT / 'scripts' / 'identify.sh'), str(bag), '--arm',
                          'cobra600', '--namespace', '/idcobra', '--out', str(out)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    prior = load_description(str(CONFIG), arm_file('cobra600', ROOT / 'config' / 'arms'))
    params = prior.to_parameters()
    params.update(flatten({'robot': hidden}))
    truth = from_parameters(params)
    learned_params = prior.to_parameters()
    learned_params.update(flatten(yaml.safe_load(out.read_text())['/**']['ros__parameters']))
    learned = from_parameters(learned_params)
    rng = np.random.default_rng(36)
    q = rng.uniform(prior.lower, prior.upper, size=(2000, 4))
    qd = rng.uniform(-1, 1, size=(2000, 4)) * prior.velocity_limit * 0.2
    qdd = rng.uniform(-5, 5, size=(2000, 4))
    regressor = make_regressor(prior)
    y = regressor(q, qd, qdd)
    expected, predicted = y @ standard_parameters(truth), y @ standard_parameters(learned)
    error = np.sqrt(((predicted - expected) ** 2).mean(0)) / np.sqrt((expected ** 2).mean(0))
    assert np.all(error < 0.02), f'held-out torque error {error}; identify.sh said:\n{run.stdout}'
    # and the prior was worse than that: what there was to learn
    before = y @ standard_parameters(prior)
    assert np.max(np.sqrt(((before - expected) ** 2).mean(0))
                  / np.sqrt((expected ** 2).mean(0))) > 0.05


def test_verify_sh_on_the_cobra_passes_with_the_arms_own_joints(tmp_path):
    """verify.sh --arm cobra600: the kinematic simulator's efforts (Pinocchio's RNEA) are
    the generated closed form's along the recorded reference, the closed loop tracks, and
    the report names the Cobra's efforts (tau1, tau2, F3, tau4) and joints."""
    outdir = tmp_path / 'report'
    result = subprocess.run([str(ROOT / 'scripts' / 'verify.sh'), str(outdir), '--arm',
                             'cobra600', '--lockstep'], capture_output=True, text=True,
                            timeout=300, env={**os.environ, 'SCARA_VERIFY_SECONDS': '4'})
    assert result.returncode == 0, result.stdout + result.stderr
    summary = (outdir / 'summary.md').read_text()
    assert 'Result: PASS' in summary
    assert '| tau1 (N·m) | tau2 (N·m) | F3 (N) | tau4 (N·m) |' in summary
    assert 'joint3' in summary and ' m, joint4 ' in summary
