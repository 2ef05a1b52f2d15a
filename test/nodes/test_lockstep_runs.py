"""Lockstep runs of the whole suite are identical bit for bit: two in the container, one
of them beside two busy processes, and one in the processes deployment; each bag holds
its run from tick 0 (the recorder is waited for); and they track the sine (a module of
its own: /clock is global, so no other simulator of the tests may publish it meanwhile)."""
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from scara_testing.ros import stamp_of

pytestmark = pytest.mark.ros


def _lockstep_run(tmp_path: pathlib.Path, name: str, hogs: int = 0,
                  deployment: str = 'container') -> dict:
    """Joint states {stamp: position + velocity + effort} of 6 simulated seconds of the
    suite in lockstep, as fast as it goes, recorded to a bag."""
    busy = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(hogs)]
    try:
        result = subprocess.run(
            [str(ROOT / 'scripts' / 'launch.sh'), '--lockstep', '--real-time-factor', 'max',
             '--duration', '6', '--deployment', deployment, '--record', str(tmp_path / name),
             '--log-dir',
             str(tmp_path / f'{name}-log')], capture_output=True, text=True, timeout=240)
    finally:
        for hog in busy:
            hog.kill()
            hog.wait()
    assert result.returncode == 0, result.stdout + result.stderr
    from rosbags.highlevel import AnyReader

    states = {}
    with AnyReader([tmp_path / name]) as reader:
        wanted = [c for c in reader.connections if c.topic == '/scara/joint_states']
        for connection, _, raw in reader.messages(connections=wanted):
            m = reader.deserialize(raw, connection.msgtype)
            states[stamp_of(m)] = np.concatenate([m.position, m.velocity, m.effort])
    return states


def test_lockstep_runs_are_identical_bit_for_bit_loaded_or_not_in_either_deployment(tmp_path):
    quiet = _lockstep_run(tmp_path, 'quiet')
    for other in (_lockstep_run(tmp_path, 'busy', hogs=2),
                  _lockstep_run(tmp_path, 'processes', deployment='processes')):
        common = sorted(set(quiet) & set(other))
        # with --record, tick 0 waits until the recorder records the loop's topics
        # (lockstep_recorder): every bag holds the run from its first tick, at rest where
        # the arm starts (robot.initial_positions)
        for run in (quiet, other):
            assert min(run) == 0, f'the bag begins at {min(run) * 1e-9:.3f} s, not at tick 0'
            np.testing.assert_array_equal(run[0][:8], [0.08, 0.0, 0.0, 0.0, 0, 0, 0, 0])
        assert len(common) > 4000, (len(quiet), len(other))
        assert max(common) >= 5_500_000_000
        for stamp in common:
            assert np.array_equal(quiet[stamp], other[stamp]), stamp  # exactly, not nearly
    # and the run is a real one: the sine is tracked (error of the state against the
    # reference q0 + A (1 - cos 2 pi f t), f = 0.5 Hz, from robot.initial_positions)
    q0 = np.array([0.08, 0.0, 0.0, 0.0])
    amplitude = np.array([0.05, 0.5, 0.5, 0.02])
    errors = [quiet[s][:4] - (q0 + amplitude * (1 - np.cos(np.pi * s * 1e-9)))
              for s in common if s > 1_000_000_000]
    assert np.sqrt(np.mean(np.square(errors), axis=0)).max() < 1e-3
