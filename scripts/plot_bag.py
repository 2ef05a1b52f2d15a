"""Plots of a bag recorded from the suite, and the figures verify.sh summarises.

    python scripts/plot_bag.py BAG OUTDIR [--name PREFIX] [--transient SECONDS]

From ``joint_states`` and ``reference`` (matched by stamp): the efforts F1, tau2,
tau3, F4 over time as the simulator reports them, and as the closed-form model and
Pinocchio compute them along the reference (the seed's Figures 9 and 11; in
kinematic mode the three must coincide), and the joint positions against the
reference. From ``controller_state``: the tracking error. Writes PNG files and
returns (prints, with --json) the figures: largest differences between the
efforts, tracking RMS after the transient.
"""
from __future__ import annotations

import json
import pathlib
import sys

import matplotlib
import numpy as np

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402 (after choosing the backend)
from scara_runtime.cli import ArgumentParser  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'scara.yaml'


def effort_labels(robot) -> tuple[list[str], list[str]]:
    """(names, units) of the joints' efforts: F1, tau2, tau3, F4 on the seed."""
    kinds = robot.joint_types
    names = [('tau' if kind == 'revolute' else 'F') + f'{k + 1}' for k, kind in enumerate(kinds)]
    return names, ['N·m' if kind == 'revolute' else 'N' for kind in kinds]


def joint_labels(robot) -> tuple[list[str], list[str]]:
    """(names, units) of the joints' positions: the description's names."""
    kinds = robot.joint_types
    return list(robot.joint_names), ['rad' if kind == 'revolute' else 'm' for kind in kinds]


def _labels(pair, suffix: str = '') -> list[str]:
    return [f'{name}{suffix} ({unit})' for name, unit in zip(*pair)]


def read_bag(bag: pathlib.Path, namespace: str = '/scara') -> dict:
    """{topic: [(stamp ns, message)]} of the suite's topics in the bag (rclpy decodes)."""
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader
    from scara_interfaces.msg import ControllerState, JointSetpoint
    from scara_runtime.messages.stamps import stamp_ns
    from sensor_msgs.msg import JointState

    types = {f'{namespace}/joint_states': JointState, f'{namespace}/reference': JointSetpoint,
             f'{namespace}/controller_state': ControllerState}
    out = {topic: [] for topic in types}
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic in types]
        for connection, _, raw in reader.messages(connections):
            msg = deserialize_message(raw, types[connection.topic])
            out[connection.topic].append((stamp_ns(msg.header.stamp), msg))
    return {topic.rsplit('/', 1)[1]: sorted(v, key=lambda x: x[0]) for topic, v in out.items()}


def effort_figures(data: dict, robot) -> dict | None:
    """Matched (t, simulator effort, closed form, Pinocchio, q, q_ref) or None."""
    from scara_dynamics.core.backends import make_dynamics

    refs = {stamp: msg for stamp, msg in data['reference']}
    pairs = [(stamp, state, refs[stamp]) for stamp, state in data['joint_states']
             if stamp in refs]
    if not pairs:
        return None
    closed, pinocchio = make_dynamics(robot, 'closed_form'), make_dynamics(robot, 'pinocchio')
    t0 = pairs[0][0]
    rows = {'t': [], 'sim': [], 'closed': [], 'pin': [], 'q': [], 'q_ref': []}
    for stamp, state, ref in pairs:
        q, qd, qdd = (np.array(ref.position), np.array(ref.velocity),
                      np.array(ref.acceleration))
        rows['t'].append((stamp - t0) * 1e-9)
        rows['sim'].append(state.effort)
        rows['closed'].append(closed.inverse_dynamics(q, qd, qdd))
        rows['pin'].append(pinocchio.inverse_dynamics(q, qd, qdd))
        rows['q'].append(state.position)
        rows['q_ref'].append(ref.position)
    return {key: np.array(value) for key, value in rows.items()}


_FIRST = {'linewidth': 2.5, 'alpha': 0.6}  # the measured curve, under the others
_STYLES = [('-', _FIRST), ('--', {}), (':', {})]


def plot_joints(t, curves, axes_labels, path: pathlib.Path, title: str) -> None:
    """Four stacked panels (one per joint) over time ``t``; ``curves`` is a list of
    (label, n x 4 values) drawn in every panel; ``axes_labels`` the y labels."""
    figure, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for k, (axis, ylabel) in enumerate(zip(axes, axes_labels)):
        for (label, values), (style, extra) in zip(curves, _STYLES):
            axis.plot(t, values[:, k], style, label=label, **extra)
        axis.set_ylabel(ylabel)
        axis.grid(True, alpha=0.3)
    axes[0].legend(loc='upper right', fontsize=8)
    axes[-1].set_xlabel('time (s)')
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def plot_efforts(rows: dict, path: pathlib.Path, title: str, robot) -> None:
    plot_joints(rows['t'], [('simulator (joint_states.effort)', rows['sim']),
                            ('closed-form model', rows['closed']),
                            ('Pinocchio (rnea)', rows['pin'])],
                _labels(effort_labels(robot)), path, title)


def plot_positions(rows: dict, path: pathlib.Path, title: str, robot) -> None:
    plot_joints(rows['t'], [('reference', rows['q_ref']), ('simulator', rows['q'])],
                _labels(joint_labels(robot)), path, title)


def tracking(data: dict, transient: float):
    states = [(stamp, msg) for stamp, msg in data['controller_state'] if msg.mode == 0]
    if not states:
        return None
    t0 = data['controller_state'][0][0]
    t = np.array([(stamp - t0) * 1e-9 for stamp, _ in states])
    error = np.array([msg.error for _, msg in states])
    judged = error[t >= transient]
    if not len(judged):  # an RMS over no sample is undefined: None, said in words
        return t, error, None
    return t, error, np.sqrt(np.mean(judged ** 2, axis=0))


def plot_tracking(t, error, path: pathlib.Path, title: str, robot) -> None:
    plot_joints(t, [('e = q_ref - q', error)], _labels(joint_labels(robot), ' error'), path,
                title)


def plot_bag(bag, outdir, name: str = '', transient: float = 3.0, robot=None) -> dict:
    """Write the plots of ``bag`` into ``outdir``; return the figures. ``robot``: the arm
    the bag was recorded with (default config/scara.yaml's)."""
    if robot is None:
        from scara_description.core.description import load_description

        robot = load_description(str(CONFIG))
    bag, outdir = pathlib.Path(bag), pathlib.Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    prefix = f'{name}_' if name else ''
    data = read_bag(bag)
    result = {'bag': str(bag), 'counts': {k: len(v) for k, v in data.items()}, 'plots': []}
    rows = effort_figures(data, robot)
    if rows is not None:
        path = outdir / f'{prefix}efforts.png'
        plot_efforts(rows, path, f'Joint efforts along the reference ({bag.name})', robot)
        result['plots'].append(path.name)
        path = outdir / f'{prefix}positions.png'
        plot_positions(rows, path, f'Joint positions: reference and simulator ({bag.name})',
                       robot)
        result['plots'].append(path.name)
        result['max_sim_vs_closed_form'] = np.abs(rows['sim'] - rows['closed']).max(0).tolist()
        result['max_sim_vs_pinocchio'] = np.abs(rows['sim'] - rows['pin']).max(0).tolist()
        result['max_closed_form_vs_pinocchio'] = np.abs(
            rows['closed'] - rows['pin']).max(0).tolist()
        result['matched_states'] = int(len(rows['t']))
    found = tracking(data, transient)
    if found is not None:
        t, error, rms = found
        path = outdir / f'{prefix}tracking.png'
        plot_tracking(t, error, path, f'Computed-torque tracking error ({bag.name})', robot)
        result['plots'].append(path.name)
        result['transient_s'] = transient
        if rms is None:
            result['tracking_rms'] = None
            result['tracking_rms_undefined'] = (
                f'no tracking sample after the {transient:g} s transient (the bag tracks for '
                f'{t[-1]:.3g} s)')
        else:
            result['tracking_rms'] = rms.tolist()
    return result


def main(argv: list[str]) -> int:
    parser = ArgumentParser(prog='scripts/plot_bag.py', description=__doc__.split('\n\n')[0])
    parser.add_argument('bag')
    parser.add_argument('outdir')
    parser.add_argument('--name', default='', help='prefix of the PNG file names')
    parser.add_argument('--transient', type=float, default=3.0,
                        help='seconds left out of the tracking RMS (default 3)')
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    args = parser.parse_args(argv)
    if not (pathlib.Path(args.bag) / 'metadata.yaml').exists():
        parser.error(f'{args.bag}: not a bag directory (no metadata.yaml)')
    if not args.transient >= 0:
        parser.error(f'--transient {args.transient:g}: expected seconds >= 0')
    result = plot_bag(args.bag, args.outdir, args.name, args.transient)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"wrote {', '.join(result['plots']) or 'nothing (no suite topics)'} "
              f"to {args.outdir}")
        if result.get('tracking_rms_undefined'):
            print(f"tracking RMS: undefined: {result['tracking_rms_undefined']}")
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
