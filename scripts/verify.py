"""The seed's Part 6 as a report: see verify.sh."""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys

from plot_bag import effort_labels, joint_labels, plot_bag  # scripts/plot_bag.py, beside it
from scara_runtime.cli import ArgumentParser
from scara_runtime.parameter_files import ParameterFileError, check_readable

ROOT = pathlib.Path(__file__).resolve().parents[1]

TARGET_RMS = 1e-3


def run(outdir: pathlib.Path, name: str, mode: str, seconds: float,
        params: list[str]) -> pathlib.Path:
    bag = outdir / f'{name}_bag'
    command = [str(ROOT / 'scripts' / 'launch.py'), '--mode', mode, '--duration',
               str(seconds), '--record', str(bag), '--log-dir', str(outdir / f'{name}_logs'),
               *params]
    print(f'[verify] {name}: {mode} simulator on the sine for {seconds:g} s', flush=True)
    result = subprocess.run([sys.executable, *command], stdout=subprocess.DEVNULL)
    if result.returncode == 2:  # a bad parameter: launch.sh said why, in one line
        raise SystemExit(2)
    if result.returncode != 0:
        raise SystemExit(f'[verify] {name}: the launch failed (exit {result.returncode}); logs '
                         f'in {outdir / (name + "_logs")}')
    return bag


def fmt(values) -> str:
    return ', '.join(f'{v:.3g}' for v in values)


def parse(argv: list[str]):
    parser = ArgumentParser(prog='scripts/verify.sh', description='The seed\'s Part 6 as a '
                            'report: plots and summary.md in OUTDIR.')
    parser.add_argument('outdir', metavar='OUTDIR', help='an empty or new directory')
    parser.add_argument('--params-file', action='append', default=[], metavar='FILE',
                        help='parameter file on top of config/scara.yaml (repeatable)')
    parser.add_argument('--no-default-params', action='store_true',
                        help='start from nothing instead of config/scara.yaml')
    parser.add_argument('--arm', metavar='NAME', help='an arm preset (config/arms/NAME.yaml), '
                        'as launch.sh --arm')
    parser.add_argument('--sim-time', action='store_true',
                        help='both experiments on the simulator\'s clock (SCARA_VERIFY_SECONDS '
                        'then counts simulated seconds), as launch.sh --sim-time')
    parser.add_argument('--real-time-factor', metavar='R|max',
                        help='as launch.sh --real-time-factor; implies --sim-time')
    parser.add_argument('--lockstep', action='store_true',
                        help='the closed loop in lockstep (the kinematic experiment has no '
                        'controller to wait for: it runs on simulated time); implies '
                        '--sim-time')
    args = parser.parse_args(argv)
    for path in args.params_file:
        try:
            check_readable(path)
        except ParameterFileError as error:
            parser.error(f'--params-file {error}')
    outdir = pathlib.Path(args.outdir).resolve()
    if outdir.exists() and (not outdir.is_dir() or any(outdir.iterdir())):
        parser.error(f'{outdir}: exists and is not an empty directory')
    try:
        args.seconds = float(os.environ.get('SCARA_VERIFY_SECONDS', '8'))
    except ValueError:
        parser.error(f"SCARA_VERIFY_SECONDS = {os.environ['SCARA_VERIFY_SECONDS']!r}: "
                     'expected seconds')
    if not args.seconds > 0:
        parser.error(f'SCARA_VERIFY_SECONDS = {args.seconds:g}: expected a positive number')
    args.launch = [a for path in args.params_file for a in ('--params-file', path)] + (
        ['--no-default-params'] if args.no_default_params else []) + (
        ['--arm', args.arm] if args.arm is not None else [])  # launch.sh checks the name
    if args.sim_time or args.lockstep or args.real_time_factor is not None:
        args.launch.append('--sim-time')
    if args.real_time_factor is not None:
        args.launch += ['--real-time-factor', args.real_time_factor]  # launch.sh checks it
    return outdir, args


def robot_of(args):
    """The arm the launches run: the files layered as launch.sh layers them."""
    from scara_description.arms import UnknownArm, arm_file
    from scara_description.core.description import ConfigError, load_description

    try:
        files = ([] if args.no_default_params else [str(ROOT / 'config' / 'scara.yaml')]) + (
            [] if args.arm is None else [arm_file(args.arm, ROOT / 'config' / 'arms')]) + \
            list(args.params_file)
        return load_description(*files)
    except (UnknownArm, ConfigError) as error:
        print(f'verify.sh: error: {error}', file=sys.stderr)
        raise SystemExit(2) from None


def main(argv: list[str]) -> int:
    outdir, args = parse(argv)
    robot = robot_of(args)
    outdir.mkdir(parents=True, exist_ok=True)
    seconds = args.seconds
    kinematic = plot_bag(run(outdir, 'kinematic', 'kinematic', seconds, args.launch), outdir,
                         'kinematic', robot=robot)
    closed_loop = args.launch + (['--lockstep'] if args.lockstep else [])
    closed = plot_bag(run(outdir, 'closed_loop', 'dynamic', seconds, closed_loop), outdir,
                      'closed_loop', transient=min(3.0, seconds / 2), robot=robot)
    names, units = effort_labels(robot)
    joints = list(zip(*joint_labels(robot)))
    rms = closed.get('tracking_rms') or [float('nan')] * 4  # nan: undefined, FAIL
    ok = (max(kinematic['max_sim_vs_closed_form']) <= 1e-6
          and max(kinematic['max_closed_form_vs_pinocchio']) <= 1e-9
          and max(rms) <= TARGET_RMS)
    lines = [
        '# Verification of the dynamic model (the seed\'s Part 6)', '',
        f'Sine reference q0 + A(1 - cos 2 pi f t), {seconds:g} s per experiment, '
        'recorded to MCAP bags beside this file.', '',
        '## 1. Effort the motion needs (kinematic simulator)', '',
        'The simulator follows the reference exactly and reports the effort it needs '
        '(Pinocchio rnea); the closed-form model and Pinocchio compute it again from the '
        f"recorded reference ({kinematic.get('matched_states', 0)} stamps).", '',
        '| | ' + ' | '.join(f'{n} ({u})' for n, u in zip(names, units)) + ' |',
        '|---|' + '---|' * 4,
        f"| max abs(simulator - closed form) | {' | '.join(f'{v:.2e}' for v in kinematic['max_sim_vs_closed_form'])} |",  # noqa: E501
        f"| max abs(simulator - Pinocchio) | {' | '.join(f'{v:.2e}' for v in kinematic['max_sim_vs_pinocchio'])} |",  # noqa: E501
        f"| max abs(closed form - Pinocchio) | {' | '.join(f'{v:.2e}' for v in kinematic['max_closed_form_vs_pinocchio'])} |",  # noqa: E501
        '', '![efforts](kinematic_efforts.png)', '',
        '## 2. Closed loop (dynamic simulator, computed-torque controller)', '',
        f"Tracking RMS after {closed.get('transient_s', 0):g} s: "
        + ', '.join(f'{j} {v:.2e} {u}' for (j, u), v in zip(joints, rms))
        + f' (target <= {TARGET_RMS:g}).', '',
        '![tracking](closed_loop_tracking.png) ![efforts](closed_loop_efforts.png)', '',
        f"Result: {'PASS' if ok else 'FAIL'}", '']
    (outdir / 'summary.md').write_text('\n'.join(lines))
    print(f'[verify] kinematic: max |simulator - closed form| {fmt(kinematic["max_sim_vs_closed_form"])}; '  # noqa: E501
          f'closed loop: tracking RMS {fmt(rms)}; {"PASS" if ok else "FAIL"}')
    print(f'[verify] wrote {outdir}/summary.md and '
          f'{", ".join(kinematic["plots"] + closed["plots"])}')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
