"""The loop closed on what was learned, over DDS: the simulator runs a hidden "true" arm
(heavier, its centres of mass moved, with friction) and the controller the default
config; the excitation is recorded by the bag recorder, scripts/identify.sh
identifies it, and the controller restarted on the identified file tracks the sine
within twice what a controller given the truth achieves (and better than on the
default config). In lockstep, as test_closed_loop's loop runs."""
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from conftest import ROOT
from scara_testing.ros import NodeProcess
from scara_description.core.description import flatten, from_parameters
from test_closed_loop import TRANSIENT, Loop

pytestmark = pytest.mark.ros
TRUE_ARM = {'links': {'mass': [6.0, 3.6, 1.7, 0.6],
                      'com': [0.0, 0.0, 0.0, -0.17, 0.01, 0.0, -0.1, -0.005, 0.0,
                              0.0, 0.0, -0.08]},
            'friction': {'viscous': [2.0, 0.3, 0.2, 1.0], 'coulomb': [1.0, 0.2, 0.1, 0.5]}}
BASE_FREQUENCY = 0.2  # Hz: a 5 s period, two of them recorded


def block(path, node, parameters):
    path.write_text(yaml.safe_dump({f'/**/{node}': {'ros__parameters': parameters}}))
    return path


def tracking(loop, params):
    """The tracking RMS per joint with the controller on ``params`` (the loop runs in
    lockstep: a stall of the machine cannot add error to a window)."""
    loop.restart_controller(params=params)
    loop.wait_for_tracking()
    loop.settle(TRANSIENT)
    return loop.steady_rms()[0]


@pytest.fixture(scope='module')
def loop(capture, tmp_path_factory):
    loop = Loop('container', capture, tmp_path_factory.mktemp('identify-logs'))
    yield loop
    loop.close()


def test_identified_model_tracks_within_twice_the_perfect_model(loop, tmp_path):
    truth_for_simulator = block(tmp_path / 'truth.yaml', 'joint_state_simulator',
                                {'robot': TRUE_ARM})
    truth_for_controller = block(tmp_path / 'truth-ctl.yaml', 'computed_torque_controller',
                                 {'robot': TRUE_ARM})
    default_rms = tracking(loop, [truth_for_simulator])

    # record the excitation (the controller still on the default config)
    loop.stop(loop.reference)
    excitation = block(tmp_path / 'excitation.yaml', 'reference_generator',
                       {'profile': 'excitation',
                        'excitation': {'base_frequency': BASE_FREQUENCY}})
    bag = tmp_path / 'excitation-bag'
    loop.reference = loop.start('reference_generator', params=[excitation])
    # the arm held where the sine was stopped (a wall-clock moment: anywhere on the sine)
    # and the excitation starts from start_positions: that jump's saturated transient is
    # no sample of the model, so the record starts once it is over (the approach: 1 s)
    loop.wait_for_tracking()
    loop.settle(1.0)
    recorder = NodeProcess('scara_runtime', 'bag_recorder', log_dir=tmp_path,
                           arguments=[str(bag), 'joint_states'])
    # the recorder's discovery: its subscription made, then a moment to match (a fixed
    # 1 s was too short on one core, and the record came out 8 % short of what identify
    # needs)
    deadline = time.monotonic() + 30.0
    while 'recording /scara/joint_states' not in recorder.output():
        assert time.monotonic() < deadline, recorder.output()
        time.sleep(0.05)
    time.sleep(0.5)
    loop.settle(2.0 / BASE_FREQUENCY + 1.0)  # two periods and more (simulated)
    assert recorder.stop() == 0, recorder.output()

    identified = tmp_path / 'identified.yaml'
    run = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'identify.py'), str(bag),
                          '--out', str(identified), '--node', 'computed_torque_controller'],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert 'condition number' in run.stdout and identified.with_suffix('.png').stat().st_size
    # the controller's block holds a whole robot with the learned masses and friction
    document = yaml.safe_load(identified.read_text())
    robot = flatten(document['/**/computed_torque_controller']['ros__parameters'])
    learned = from_parameters(robot)  # a valid description: physical links
    assert learned.mass[3] == pytest.approx(0.6, rel=0.02)  # m4: the quill's weight alone
    assert learned.mass.sum() == pytest.approx(11.9, rel=0.02)  # the rail's load
    np.testing.assert_allclose(learned.viscous[:3], [2.0, 0.3, 0.2], rtol=0.05)

    loop.stop(loop.reference)
    loop.reference = loop.start('reference_generator')  # the default sine again
    identified_rms = tracking(loop, [truth_for_simulator, identified])
    perfect_rms = tracking(loop, [truth_for_simulator, truth_for_controller])
    print(f'tracking RMS: default {default_rms}, identified {identified_rms}, '
          f'perfect {perfect_rms}')
    assert np.all(identified_rms <= 2.0 * perfect_rms + 2e-6), \
        f'identified {identified_rms}, perfect {perfect_rms}; identify.sh said:\n{run.stdout}'
    # the default model was worse: the quill's weight is 20 % off, the friction unknown
    assert default_rms[3] > 3.0 * identified_rms[3]
