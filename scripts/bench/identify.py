"""Benchmark group ``identify``: identification from the suite's own bags, and workspace maps.

Two 60 s records of the excitation at 1 kHz through scripts/launch.sh --record, with
the simulator on a "true" arm unlike the config (heavier, centres of mass moved,
friction) and the controller on the config: one noise-free, one with noise on what
the simulator publishes (0.01 mm | 0.1 mrad on positions, 0.1 mm/s | 1 mrad/s on
velocities, 1 % of each effort limit on efforts). For each: the time to identify
(reading the bag included), the condition number, the torque prediction on 5000
held-out random states against the truth (RMS error / RMS truth, worst joint), and
each base parameter's distance from the truth in its standard deviations. Then the
workspace maps over 10^6 configurations, timed.
``bench.sh identify --sim-time | --lockstep [--real-time-factor R|max]`` records on the
simulator's clock. Targets: noise-free <= 1e-4; noisy <= 2 % and every |z| <= 3;
identification of a 60 s bag < 5 s; maps < 10 s.
"""
from __future__ import annotations

import importlib.util
import pathlib
import subprocess
import tempfile
import time

import numpy as np
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'scara.yaml'
SECONDS = 60.0
TRUE_ARM = {'links': {'mass': [6.0, 3.6, 1.7, 0.6],
                      'com': [0.0, 0.0, 0.0, -0.17, 0.01, 0.0, -0.1, -0.005, 0.0,
                              0.0, 0.0, -0.08]},
            'friction': {'viscous': [2.0, 0.3, 0.2, 1.0], 'coulomb': [1.0, 0.2, 0.1, 0.5]}}
NOISE = {'position': [1e-5, 1e-4, 1e-4, 1e-5], 'velocity': [1e-4, 1e-3, 1e-3, 1e-4],
         'effort': [2.0, 0.5, 0.3, 1.0], 'seed': 7}


def _record(directory: pathlib.Path, noisy: bool, launch_options=()) -> pathlib.Path:
    simulator = {'robot': TRUE_ARM}
    if noisy:
        simulator['noise'] = NOISE
    params = directory / ('truth-noisy.yaml' if noisy else 'truth.yaml')
    params.write_text(yaml.safe_dump({'/**/joint_state_simulator':
                                      {'ros__parameters': simulator}}))
    bag = directory / ('noisy' if noisy else 'clean')
    subprocess.run([str(ROOT / 'scripts' / 'launch.sh'), '--params-file', str(params),
                    '--profile', 'excitation', '--record', str(bag), '--duration',
                    str(SECONDS + 2.0), '--log-dir', str(directory / 'logs'),
                    *launch_options],
                   check=True, stdout=subprocess.DEVNULL)
    return bag


def _evaluate(bag: pathlib.Path, prior, truth) -> dict:
    spec = importlib.util.spec_from_file_location('identify_script',
                                                  ROOT / 'scripts' / 'identify.py')
    script = importlib.util.module_from_spec(spec)  # scripts/identify.py, not this module
    spec.loader.exec_module(script)
    from scara_dynamics.core.identification import identify
    from scara_dynamics.core.physical_parameters import complete
    from scara_dynamics.core.regressor import make_regressor, standard_parameters

    started = time.perf_counter()
    samples = script.samples_of(bag, '/scara/joint_states', prior)
    result = identify(prior, samples)
    completion = complete(prior, result.base, result.beta, result.std)
    seconds = time.perf_counter() - started
    rng = np.random.default_rng(11)
    n = 5000
    q = prior.lower + (prior.upper - prior.lower) * rng.random((n, 4))
    qd = prior.velocity_limit * rng.uniform(-1.0, 1.0, (n, 4))
    qdd = rng.uniform(-5.0, 5.0, (n, 4))
    regressor = make_regressor(prior)
    true_tau = regressor(q, qd, qdd) @ standard_parameters(truth)
    error = result.predict(regressor, q, qd, qdd) - true_tau
    relative = np.sqrt((error ** 2).mean(0)) / np.sqrt((true_tau ** 2).mean(0))
    # the completed full set predicts the same (it reproduces beta)
    full = regressor(q, qd, qdd) @ completion.standard - true_tau
    z = (result.beta - result.base.of(standard_parameters(truth))) / result.std
    return {'identify_s': seconds, 'samples': len(samples), 'condition': result.condition,
            'held_out_relative': relative.tolist(), 'worst_relative': float(relative.max()),
            'full_set_worst_relative': float((np.sqrt((full ** 2).mean(0))
                                              / np.sqrt((true_tau ** 2).mean(0))).max()),
            'z': dict(zip(result.base.names, z.round(2).tolist())),
            'max_abs_z': float(np.abs(z).max())}


def bench_identify(launch_options=()) -> dict:
    """``launch_options``: launch.sh's time options for the records (bench.sh identify
    --lockstep: 60 simulated seconds each, in whatever wall time they take)."""
    from scara_description.core.description import load_description
    from scara_kinematics.core.model import kinematic_model
    from scara_kinematics.core.workspace import workspace_maps

    prior = load_description(str(CONFIG))
    truth = prior.replace(**{'links.mass': TRUE_ARM['links']['mass'],
                             'links.com': TRUE_ARM['links']['com'],
                             'friction.viscous': TRUE_ARM['friction']['viscous'],
                             'friction.coulomb': TRUE_ARM['friction']['coulomb']})
    out = {}
    with tempfile.TemporaryDirectory(prefix='scara-identify-') as tmp:
        for name, noisy in (('noise_free', False), ('noisy', True)):
            out[name] = _evaluate(_record(pathlib.Path(tmp), noisy, launch_options), prior,
                                  truth)
    model = kinematic_model(prior)
    started = time.perf_counter()
    maps = workspace_maps(model, 1_000_000)
    out['workspace'] = {'configurations': maps['configurations'],
                        'seconds': time.perf_counter() - started}
    return out


def show(result: dict) -> None:
    for name, target in (('noise_free', '<= 1e-4'), ('noisy', '<= 0.02, |z| <= 3')):
        row = result[name]
        print(f"{name:<10} identified in {row['identify_s']:.2f} s (target < 5), "
              f"{row['samples']} samples, condition {row['condition']:.3g}; held-out "
              f"torque error {row['worst_relative']:.2e} worst joint (target {target}), "
              f"max |z| {row['max_abs_z']:.2f}")
    print(f"workspace maps: {result['workspace']['configurations']} configurations in "
          f"{result['workspace']['seconds']:.2f} s (target < 10)")
