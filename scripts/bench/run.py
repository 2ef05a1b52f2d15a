"""Benchmark driver: core calls against Pinocchio, batch throughput, service round trips.

Every figure is a ratio to a baseline timed in the same run on the same machine.
"""
from __future__ import annotations

import functools
import importlib
import json
import os
import pathlib
import platform
import sys
import time
import timeit

import numpy as np
from scara_runtime.cli import ArgumentParser

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'scara.yaml'
RESULTS = ROOT / 'bench' / 'results.json'


def per_call_us(function, number: int = 20000, repeat: int = 7) -> float:
    """Best-of-``repeat`` mean time of one call, microseconds."""
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number * 1e6


def _cpu_model() -> str:
    try:
        for line in pathlib.Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict:
    return {'cpu': _cpu_model(), 'cores': os.cpu_count(),
            'python': platform.python_version(), 'platform': platform.platform()}


def bench_kinematics() -> dict:
    import pinocchio as pin
    from scara_kinematics.core import inverse as ik
    from scara_kinematics.core.batch import forward_batch, inverse_batch, jacobian_batch
    from scara_description.core.description import load_description
    from scara_kinematics.core.forward import forward
    from scara_kinematics.core.jacobian import jacobian
    from scara_kinematics.core.model import kinematic_model
    from scara_kinematics.core.pinocchio_model import build_pinocchio_model

    robot = load_description(str(CONFIG))
    model = kinematic_model(robot)
    pmodel = build_pinocchio_model(robot)
    data = pmodel.createData()
    tool = pmodel.getFrameId(robot.tool_frame)
    q = np.array([0.08, 0.3, 0.2, 0.05])
    pose = forward(model, q)
    world = pin.LOCAL_WORLD_ALIGNED

    def pin_fk():
        pin.forwardKinematics(pmodel, data, q)
        pin.updateFramePlacement(pmodel, data, tool)

    def pin_ik_step():
        # Pinocchio has no analytic IK: its counterpart is one damped Newton step
        # of a numerical IK (FK, frame Jacobian, log6 error, 4x4 solve).
        pin.forwardKinematics(pmodel, data, q)
        placement = pin.updateFramePlacement(pmodel, data, tool)
        j = pin.computeFrameJacobian(pmodel, data, q, tool, pin.LOCAL)
        error = pin.log6(placement.actInv(placement)).vector
        np.linalg.solve(j.T @ j + 1e-9 * np.eye(4), j.T @ error)

    rows = []
    for name, ours, theirs, baseline in (
            ('FK (tool pose)', lambda: forward(model, q), pin_fk,
             'forwardKinematics + updateFramePlacement'),
            ('IK (all solutions)', lambda: ik.inverse(model, pose.position, pose.rotation),
             pin_ik_step, 'one numerical-IK Newton step'),
            ('Jacobian 6x4', lambda: jacobian(model, q),
             lambda: pin.computeFrameJacobian(pmodel, data, q, tool, world),
             'computeFrameJacobian LOCAL_WORLD_ALIGNED')):
        t_ours, t_pin = per_call_us(ours), per_call_us(theirs)
        rows.append({'call': name, 'ours_us': t_ours, 'pinocchio_us': t_pin,
                     'ratio': t_ours / t_pin, 'baseline': baseline, 'target': '<= 1.5'})

    n = 1_000_000
    qs = np.random.default_rng(1).uniform(robot.lower, robot.upper, size=(n, 4))
    loop_n = 100_000  # looping Pinocchio over 1e6 takes long; time 1e5 and scale

    def looped(function):
        start = time.perf_counter()
        for row in qs[:loop_n]:
            function(row)
        return (time.perf_counter() - start) * n / loop_n

    def pin_fk_row(row):
        pin.forwardKinematics(pmodel, data, row)
        pin.updateFramePlacement(pmodel, data, tool)

    def best(function) -> float:  # best of 3, seconds
        return min(timeit.repeat(function, number=1, repeat=3))

    positions, gamma = forward_batch(model, qs)
    t_fk = best(lambda: forward_batch(model, qs))
    t_ik = best(lambda: inverse_batch(model, positions, gamma))
    t_jac = best(lambda: jacobian_batch(model, qs))
    t_pin_fk = looped(pin_fk_row)
    t_pin_jac = looped(lambda row: pin.computeFrameJacobian(pmodel, data, row, tool, world))
    batch = [
        {'call': 'batch FK 1e6', 'ours_s': t_fk, 'pinocchio_loop_s': t_pin_fk,
         'speedup': t_pin_fk / t_fk},
        {'call': 'batch IK 1e6 (both branches)', 'ours_s': t_ik,
         'pinocchio_loop_s': t_pin_fk, 'speedup': t_pin_fk / t_ik,
         'baseline': 'looped Pinocchio FK'},
        {'call': 'batch Jacobian 1e6', 'ours_s': t_jac, 'pinocchio_loop_s': t_pin_jac,
         'speedup': t_pin_jac / t_jac},
    ]
    return {'per_call': rows, 'batch': batch}


def show(group: str, result: dict) -> None:
    print(f'\n== {group} ==')
    if group in MODULES:  # a group in its own module shows its own table
        importlib.import_module(MODULE_OF.get(group, group)).show(result)
    for row in result.get('per_call', []):
        print(f"{row['call']:<22} ours {row['ours_us']:7.2f} us   Pinocchio "
              f"{row['pinocchio_us']:6.2f} us   ratio {row['ratio']:5.2f} (target "
              f"{row['target']})   [{row['baseline']}]")
    for row in result.get('batch', []):
        print(f"{row['call']:<30} ours {row['ours_s']:7.3f} s   looping Pinocchio "
              f"{row['pinocchio_loop_s']:7.3f} s   speed-up {row['speedup']:6.1f}x "
              '(target >= 5)')


def bench_dynamics() -> dict:
    import pinocchio as pin
    from scara_dynamics.core.closed_form import ClosedFormDynamics
    from scara_description.core.description import load_description
    from scara_kinematics.core.pinocchio_model import build_pinocchio_model

    robot = load_description(str(CONFIG))
    ours = ClosedFormDynamics(robot)
    model = build_pinocchio_model(robot)
    data = model.createData()
    q = np.array([0.08, 0.3, 0.2, 0.05])
    qd = np.array([0.1, 0.5, -0.3, 0.05])
    qdd = np.array([0.2, 1.0, -1.0, 0.1])
    zero = np.zeros(4)
    tau = ours.inverse_dynamics(q, qd, qdd)
    rows = []
    for name, mine, theirs, baseline in (
            ('M(q)', lambda: ours.mass_matrix(q), lambda: pin.crba(model, data, q), 'crba'),
            ('C(q, qd) qd', lambda: ours.coriolis(q, qd),
             lambda: pin.rnea(model, data, q, qd, zero), 'rnea(q, qd, 0)'),
            ('g(q)', lambda: ours.gravity(q),
             lambda: pin.computeGeneralizedGravity(model, data, q), 'computeGeneralizedGravity'),
            ('tau (inverse dynamics)', lambda: ours.inverse_dynamics(q, qd, qdd),
             lambda: pin.rnea(model, data, q, qd, qdd), 'rnea'),
            ('qdd (forward dynamics)', lambda: ours.forward_dynamics(q, qd, tau),
             lambda: pin.aba(model, data, q, qd, tau), 'aba')):
        t_ours, t_pin = per_call_us(mine), per_call_us(theirs)
        rows.append({'call': name, 'ours_us': t_ours, 'pinocchio_us': t_pin,
                     'ratio': t_ours / t_pin, 'baseline': baseline, 'target': '<= 1.5'})
    return {'per_call': rows}


#: Groups in a module of their own (scripts/bench/<group>.py: bench_<group>() and show()),
#: with the environment variable of the seconds they run, if any.
MODULES = {'services': None, 'loop': 'SCARA_BENCH_LOOP_SECONDS', 'record': None,
           'action': None, 'see': None, 'identify': None,
           'stack': 'SCARA_BENCH_STACK_SECONDS', 'time': 'SCARA_BENCH_TIME_SECONDS',
           'hosts': 'SCARA_BENCH_HOSTS_SECONDS', 'play': 'SCARA_BENCH_PLAY_SECONDS',
           'load': 'SCARA_BENCH_LOAD_SECONDS', 'arms': 'SCARA_BENCH_ARMS_SECONDS',
           'cell': 'SCARA_BENCH_CELL_SECONDS'}
#: A group whose module has another name (``time`` would shadow the standard library's).
MODULE_OF = {'time': 'simulated_time'}


#: Groups that run scripts/launch.sh, and so take its time options.
LAUNCHED = ('identify',)


def bench_module(group: str, launch_options=()) -> dict:
    run = getattr(importlib.import_module(MODULE_OF.get(group, group)), f'bench_{group}')
    seconds = MODULES[group]
    kwargs = {'launch_options': list(launch_options)} if group in LAUNCHED else {}
    if seconds and seconds in os.environ:
        return run(float(os.environ[seconds]), **kwargs)
    return run(**kwargs)


GROUPS = {'kinematics': bench_kinematics, 'dynamics': bench_dynamics,
          **{group: functools.partial(bench_module, group) for group in MODULES}}


def main(argv: list[str]) -> int:
    parser = ArgumentParser(prog='scripts/bench.sh')
    parser.add_argument('groups', nargs='*', choices=[[], *GROUPS], default=[],
                        help='benchmark groups (default: all)')
    parser.add_argument('--sim-time', action='store_true', help=f'launch.sh --sim-time for '
                        f'the groups that launch the suite ({", ".join(LAUNCHED)})')
    parser.add_argument('--real-time-factor', metavar='R|max',
                        help='launch.sh --real-time-factor, for the same groups')
    parser.add_argument('--lockstep', action='store_true',
                        help='launch.sh --lockstep, for the same groups')
    args = parser.parse_args(argv)
    launch_options = ((['--sim-time'] if args.sim_time else [])
                      + (['--real-time-factor', args.real_time_factor]
                         if args.real_time_factor is not None else [])
                      + (['--lockstep'] if args.lockstep else []))
    groups = args.groups or list(GROUPS)
    results = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    results['machine'] = machine()
    print(f"machine: {results['machine']}")
    for group in groups:
        results[group] = (GROUPS[group](launch_options=launch_options)
                          if group in LAUNCHED else GROUPS[group]())
        results[group]['when'] = time.strftime('%Y-%m-%dT%H:%M:%S%z')
        show(group, results[group])
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2, default=float))
    print(f'\nwritten: {RESULTS.relative_to(ROOT)}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
