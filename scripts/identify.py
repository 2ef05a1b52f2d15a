"""Identify the arm's inertial and friction parameters from a bag the suite recorded.

    scripts/identify.sh BAG [--out FILE] [--validate BAG2] [--plot PNG] [--prior YAML]
                        [--node NAME]

Reads ``joint_states`` (position, velocity and the applied effort) from BAG,
filters it (scara_dynamics.core.identification: Savitzky-Golay, accelerations from
the velocities), and prints the base parameters with their standard deviations,
the regressor's condition number and the torque-prediction RMS per joint on BAG
(and on BAG2, a record the estimate has not seen). With --out it writes FILE, a
parameter file in the format of config/scara.yaml whose ``robot.links`` and
``robot.friction`` are the physically consistent set closest to the prior (the
config the bag was recorded with, --prior), for every node's --params-file. It
plots measured against predicted efforts to PNG (default: FILE with .png, or
BAG_identify.png beside the bag: a run's output never lands in the working directory).
Exit 2, with one line saying what is missing, for a bag it cannot identify from.
"""
from __future__ import annotations

import pathlib
import sys
import time

import numpy as np
from scara_runtime.cli import ArgumentParser

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'scara.yaml'


class BagError(ValueError):
    """The bag cannot give joint states with efforts; the message says why."""


def read_joint_states(bag: pathlib.Path, topic: str, names) -> tuple[np.ndarray, ...]:
    """(stamps ns, position, velocity, effort) of ``topic`` in joint order."""
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader
    from scara_runtime.messages.stamps import stamp_ns
    from sensor_msgs.msg import JointState

    if not bag.exists():
        raise BagError(f'{bag}: no such bag')
    try:
        reader = Reader(bag)
        reader.open()
    except Exception as error:  # rosbags raises its own types for every kind of bad bag
        raise BagError(f'{bag}: not a readable rosbag2 bag ({error})') from None
    try:
        connections = [c for c in reader.connections if c.topic == topic]
        if not connections:
            listed = ', '.join(sorted({c.topic for c in reader.connections})) or 'none'
            raise BagError(f'{bag}: no {topic} topic (topics: {listed})')
        rows = []
        order = None
        for _, _, raw in reader.messages(connections):
            msg = deserialize_message(raw, JointState)
            if order is None:
                missing = [n for n in names if n not in msg.name]
                if missing:
                    raise BagError(f'{bag}: {topic} has no joint {missing[0]} '
                                   f'(names {list(msg.name)})')
                order = [list(msg.name).index(n) for n in names]
            if len(msg.effort) != len(msg.name):
                raise BagError(f'{bag}: {topic} has no efforts (effort has {len(msg.effort)} '
                               f'values for {len(msg.name)} joints): identification needs '
                               'the applied effort')
            if len(msg.velocity) != len(msg.name):
                raise BagError(f'{bag}: {topic} has no velocities: identification needs them')
            rows.append((stamp_ns(msg.header.stamp), [msg.position[i] for i in order],
                         [msg.velocity[i] for i in order], [msg.effort[i] for i in order]))
    finally:
        reader.close()
    if not rows:
        raise BagError(f'{bag}: {topic} has no messages')
    stamps = np.array([r[0] for r in rows], dtype=np.int64)
    return (stamps, *(np.array([r[i] for r in rows], dtype=float) for i in (1, 2, 3)))


def samples_of(bag: pathlib.Path, topic: str, prior):
    from scara_dynamics.core.identification import prepare

    return prepare(*read_joint_states(bag, topic, prior.joint_names), prior)


def rms(error: np.ndarray) -> np.ndarray:
    return np.sqrt((error ** 2).mean(axis=0))


def effort_names(robot) -> list[str]:
    """'F1 (N)', 'tau2 (N·m)', ...: each joint's effort as the plots and lines name it."""
    return [('tau' if kind == 'revolute' else 'F') + f'{k + 1} '
            + ('(N·m)' if kind == 'revolute' else '(N)')
            for k, kind in enumerate(robot.joint_types)]


def plot(path: pathlib.Path, runs, names: list[str]) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(4, len(runs), figsize=(7 * len(runs), 9), squeeze=False,
                                sharex='col')
    for column, (title, samples, predicted) in enumerate(runs):
        for joint in range(4):
            ax = axes[joint, column]
            ax.plot(samples.t, samples.tau[:, joint], '.', ms=2, label='measured')
            ax.plot(samples.t, predicted[:, joint], '.', ms=2, label='predicted')
            ax.set_ylabel(names[joint])
            ax.grid(True, alpha=0.3)
        axes[0, column].set_title(title)
        axes[0, column].legend(loc='upper right', markerscale=4)
        axes[-1, column].set_xlabel('t (s)')
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)


def main(argv: list[str]) -> int:
    parser = ArgumentParser(prog='scripts/identify.sh', description=__doc__.split('\n\n')[0])
    parser.add_argument('bag', type=pathlib.Path, help='a bag with joint_states (MCAP)')
    parser.add_argument('--out', type=pathlib.Path, help='write the identified parameter file')
    parser.add_argument('--validate', type=pathlib.Path, metavar='BAG2',
                        help='a second bag to report the prediction RMS on')
    parser.add_argument('--plot', type=pathlib.Path, help='PNG of measured vs predicted')
    parser.add_argument('--prior', type=pathlib.Path, default=CONFIG,
                        help='the config the bag was recorded with (default config/scara.yaml)')
    parser.add_argument('--arm', metavar='NAME', help='the arm preset the bag was recorded '
                        'with (config/arms/NAME.yaml, layered over --prior)')
    parser.add_argument('--namespace', default='/scara', help='the suite namespace (/scara)')
    parser.add_argument('--node', help='write the block for this node only (e.g. '
                        'computed_torque_controller), not for every node (/**)')
    args = parser.parse_args(argv)

    from scara_dynamics.core.identification import IdentificationError, identify
    from scara_dynamics.core.physical_parameters import ConsistencyError, complete
    from scara_dynamics.core.regressor import make_regressor
    from scara_description.core.description import ConfigError, load_description
    from scara_runtime.parameter_files import robot_parameter_file
    from scara_description.arms import UnknownArm, arm_file

    try:
        presets = [] if args.arm is None else [arm_file(args.arm, ROOT / 'config' / 'arms')]
    except UnknownArm as error:
        parser.error(f'--arm {error}')

    topic = args.namespace.rstrip('/') + '/joint_states'
    started = time.perf_counter()
    try:
        prior = load_description(str(args.prior), *presets)
        samples = samples_of(args.bag, topic, prior)
        result = identify(prior, samples)
        completion = complete(prior, result.base, result.beta, result.std)
        validation = samples_of(args.validate, topic, prior) if args.validate else None
    except (BagError, IdentificationError, ConsistencyError, ConfigError) as error:
        print(f'identify.sh: error: {error}', file=sys.stderr)
        return 2
    elapsed = time.perf_counter() - started
    regressor = make_regressor(prior)
    predicted = result.predict(regressor, samples.q, samples.qd, samples.qdd)
    span = samples.t[-1] - samples.t[0]
    print(f'{args.bag}: {len(samples)} samples over {span:.1f} s after filtering '
          f'(identified in {elapsed:.2f} s)')
    print(f'condition number (weighted base regressor, unit-norm columns): '
          f'{result.condition:.3g}')
    print(f'{"value":>14} {"std":>10}  base parameter (kg, m, kg m^2, N s/m, N m s, N, N m)')
    for value, std, name in zip(result.beta, result.std, result.base.names):
        print(f'{value:14.6g} {std:10.2g}  {name}')
    runs = [(f'{args.bag.name}: identification', samples, predicted)]
    names = effort_names(prior)
    reference = rms(samples.tau)
    error = rms(samples.tau - predicted)
    print('effort prediction RMS per joint: ' + ', '.join(
        f'{names[j]} {error[j]:.4g} ({100 * error[j] / reference[j]:.2f} %)' for j in range(4)))
    if validation is not None:
        predicted_v = result.predict(regressor, validation.q, validation.qd, validation.qdd)
        error_v, reference_v = rms(validation.tau - predicted_v), rms(validation.tau)
        print(f'on {args.validate}: ' + ', '.join(
            f'{names[j]} {error_v[j]:.4g} ({100 * error_v[j] / reference_v[j]:.2f} %)'
            for j in range(4)))
        runs.append((f'{args.validate.name}: validation', validation, predicted_v))
    for note in completion.notes:
        print(f'note: {note}')
    if args.out:
        d = completion.description
        header = [f'Identified by scripts/identify.sh from {args.bag}',
                  f'(prior {args.prior}; condition number {result.condition:.3g}).',
                  'robot.links and robot.friction are the physically consistent set closest',
                  'to the prior with the identified base parameters; the rest is the prior.', '']
        args.out.parent.mkdir(parents=True, exist_ok=True)
        text = robot_parameter_file(d, header)
        if args.node:
            text = text.replace('\n/**:\n', f'\n/**/{args.node}:\n', 1)
        args.out.write_text(text, encoding='utf-8')
        print(f'wrote {args.out}: masses {np.round(d.mass, 4).tolist()} kg, viscous '
              f'{np.round(d.viscous, 4).tolist()}, Coulomb {np.round(d.coulomb, 4).tolist()}')
    image = args.plot or (args.out.with_suffix('.png') if args.out else
                          args.bag.with_name(args.bag.name + '_identify.png'))
    plot(image, runs, names)
    print(f'wrote {image}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main(sys.argv[1:]))
