"""Other arms (issue 35), each figure against the seed timed in the same run:
- per call: the generated closed form against the hand-derived one, on the seed (the
  controller's fused law_terms, and M, tau), target ratio <= 1.1;
- the loop's CPU: the container loop (reference, simulator, controller, state
  publisher) on the Cobra 600 against the seed's, ``seconds`` each, target <= 1.1;
- the start: from the container's launch to its controller's first answer, for the seed,
  for a new arm with an empty model cache (its derivation included, target <= 20 s) and
  for the same arm again (cached, target <= 1 s more than the seed's).
"""
from __future__ import annotations

import os
import pathlib
import signal
import statistics
import tempfile
import time

from loop import CONFIG, ROOT, Observer, _start, measure  # beside this script
from run import per_call_us

ARMS = ROOT / 'config' / 'arms'
REPEAT = 3


def _per_call() -> list[dict]:
    from scara_description.core.description import load_description
    from scara_dynamics.core.closed_form import ClosedFormDynamics
    from scara_dynamics.core.generated import GeneratedDynamics

    robot = load_description(str(CONFIG))
    hand, generated = ClosedFormDynamics(robot), GeneratedDynamics(robot)
    q, qd = [0.08, 0.3, 0.2, 0.05], [0.1, 0.5, -0.3, 0.05]
    qdd, v = [0.2, 1.0, -1.0, 0.1], [1.0, -2.0, 3.0, 0.5]
    rows = []
    for name, call in (('law_terms (the controller)', lambda m: m.law_terms(q, qd, qdd, v)),
                       ('M(q)', lambda m: m.mass_matrix(q)),
                       ('tau (inverse dynamics)', lambda m: m.inverse_dynamics(q, qd, qdd))):
        ours, baseline = (per_call_us(lambda m=m: call(m)) for m in (generated, hand))
        rows.append({'call': name, 'generated_us': ours, 'hand_us': baseline,
                     'ratio': ours / baseline, 'target': '<= 1.1'})
    return rows


def _start_seconds(observer: Observer, params=(), cache: str | None = None) -> float:
    """Wall seconds from starting the loop's container to its controller's first answer."""
    env = {**os.environ, **({'SCARA_GENERATED_CACHE': cache} if cache else {})}
    before = observer.capture.count('/scara/controller_state')
    started = time.monotonic()
    process = _start('scara_container', '--nodes', 'reference,simulator,controller',
                     params=params, env=env)
    try:
        observer.capture.wait_for('/scara/controller_state', before + 1, 120.0)
        return time.monotonic() - started
    finally:
        process.send_signal(signal.SIGTERM)
        process.wait(15)
        time.sleep(1.0)  # its endpoints leave the graph before the next start


def bench_arms(seconds: float = 20.0) -> dict:
    cobra = [ARMS / 'cobra600.yaml']
    new_arm = [ARMS / 'lift_first_prrr.yaml']
    observer = Observer()
    try:
        seed_loop = measure('container', seconds, observer)
        cobra_loop = measure('container', seconds, observer, params=cobra)
        starts = {name: [] for name in ('seed', 'lift_first_prrr, cold',
                                        'lift_first_prrr, cached', 'cobra600, cold',
                                        'cobra600, cached')}
        for _ in range(REPEAT):  # the median of three: discovery varies a start by ~1 s
            with tempfile.TemporaryDirectory() as cache:
                starts['seed'].append(_start_seconds(observer, cache=cache))
                for name, params in (('lift_first_prrr', new_arm), ('cobra600', cobra)):
                    own = str(pathlib.Path(cache) / name)  # empty: derived, then cached
                    starts[f'{name}, cold'].append(_start_seconds(observer, params, own))
                    starts[f'{name}, cached'].append(_start_seconds(observer, params, own))
    finally:
        observer.close()
    return {'model_calls': _per_call(),
            'loop_cpu': {'seed': seed_loop['cpu_total'], 'cobra600': cobra_loop['cpu_total'],
                         'ratio': cobra_loop['cpu_total'] / seed_loop['cpu_total'],
                         'lost': {arm: run['joint_states_lost'] + run['controller_state_lost']
                                  for arm, run in (('seed', seed_loop),
                                                   ('cobra600', cobra_loop))},
                         'tracking_rms': {'seed': seed_loop['tracking_rms'],
                                          'cobra600': cobra_loop['tracking_rms']},
                         'seconds': seconds, 'target': '<= 1.1'},
            'start_s': {name: float(statistics.median(v)) for name, v in starts.items()},
            'start_runs_s': starts}


def show(result: dict) -> None:
    for row in result['model_calls']:
        print(f"{row['call']:<28} generated {row['generated_us']:6.2f} us   hand-derived "
              f"{row['hand_us']:6.2f} us   ratio {row['ratio']:5.2f} (target {row['target']})")
    cpu = result['loop_cpu']
    print(f"container loop CPU over {cpu['seconds']:g} s: seed {cpu['seed'] * 100:.1f} %, "
          f"cobra600 {cpu['cobra600'] * 100:.1f} %: ratio {cpu['ratio']:.2f} (target "
          f"{cpu['target']}); lost {cpu['lost']}")
    starts = result['start_s']
    seed = starts['seed']
    for name, value in starts.items():
        extra = '' if name == 'seed' else f'  ({value - seed:+.2f} s against the seed)'
        print(f'start to the first answer (median of {REPEAT}), {name:<24} {value:6.2f} s'
              f'{extra}')
    print('targets: a cold start <= 20 s; a cached one <= 1 s more than the seed\'s')
