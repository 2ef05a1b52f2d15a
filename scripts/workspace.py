"""Workspace maps of the arm: reachable sections, manipulability, condition number.

    scripts/workspace.sh OUTDIR [--configurations N] [--bins B] [--seed S] [--params-file YAML]

Draws N (default 10^6) configurations inside the joint limits and maps them with the
batch FK and Jacobian (scara_kinematics.core.workspace): the reachable workspace in
the arm plane (x0, z0) and along the quill (x0, y0); the manipulability |det Jr| with
the singular set sin theta2 = 0 marked; the condition number of Jr. Writes
workspace.png, manipulability.png, condition.png and workspace.json (the summary
figures and every map's cells) to OUTDIR, and prints the summary and the time taken.
"""
from __future__ import annotations

import json
import math
import pathlib
import sys
import time

import numpy as np
from scara_runtime.cli import ArgumentParser

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _image(ax, figure, grid, title, label, log=False, cmap='viridis'):
    import matplotlib.colors

    values = np.ma.masked_invalid(np.where(grid.count > 0, label[1], np.nan))
    norm = matplotlib.colors.LogNorm() if log else None
    extent = [grid.edges[0][0], grid.edges[0][-1], grid.edges[1][0], grid.edges[1][-1]]
    shown = ax.imshow(values.T, origin='lower', extent=extent, aspect='equal'
                      if 'rad' not in grid.axes[0] else 'auto', cmap=cmap, norm=norm)
    figure.colorbar(shown, ax=ax, label=label[0])
    ax.set_xlabel(grid.axes[0])
    ax.set_ylabel(grid.axes[1])
    ax.set_title(title)


def draw(result: dict, outdir: pathlib.Path, theta2_offset: float | None) -> list[pathlib.Path]:
    """The three figures; ``theta2_offset`` None for an arm other than the seed (its
    singular set is then said as |det Jr| below 1 % of its largest)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    maps = result['maps']
    written = []
    figure, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    for ax, name, title in ((axes[0], 'arm_plane', 'reachable: the arm plane'),
                            (axes[1], 'quill_section', 'reachable: along the quill')):
        grid = maps[name]
        _image(ax, figure, grid, title, ('configurations per cell', grid.count.astype(float)),
               log=True, cmap='Blues')
    written.append(outdir / 'workspace.png')
    figure.tight_layout()
    figure.savefig(written[-1], dpi=90)
    plt.close(figure)

    figure, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    plane, joints = maps['arm_plane'], maps['joint_plane']
    seed = theta2_offset is not None
    measure = '|det Jr| (m^3/rad)' if seed else '|det Jr| (m^2 of a 3R arm, m with a rail)'
    _image(axes[0], figure, plane, 'largest |det Jr| per cell (arm plane)',
           (measure, plane.manipulability), cmap='magma')
    points = result['singular_points_arm_plane']
    axes[0].plot(points[:, 0], points[:, 1], ',', color='cyan', alpha=0.5)
    axes[0].plot([], [], 's', color='cyan', label='|sin theta2| < 0.01 (singular set)' if seed
                 else '|det Jr| < 1 % of its largest (singular set)')
    axes[0].legend(loc='lower left', fontsize=8)
    _image(axes[1], figure, joints, '|det Jr| = a2 |sin theta2| (joint plane)' if seed else
           'largest |det Jr| per cell (joint plane)',
           (measure, joints.manipulability), cmap='magma')
    for k in range(-1, 2) if seed else ():  # theta2 + offset = k pi
        line = k * math.pi - theta2_offset
        if joints.edges[0][0] <= line <= joints.edges[0][-1]:
            axes[1].axvline(line, color='cyan', lw=2, label='sin theta2 = 0')
    if seed:
        axes[1].legend(loc='lower left', fontsize=8)
    written.append(outdir / 'manipulability.png')
    figure.tight_layout()
    figure.savefig(written[-1], dpi=90)
    plt.close(figure)

    figure, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    for ax, grid, title in ((axes[0], plane, 'smallest cond(Jr) per cell (arm plane)'),
                            (axes[1], joints, 'smallest cond(Jr) per cell (joint plane)')):
        condition = np.where(np.isfinite(grid.condition), grid.condition, np.nan)
        _image(ax, figure, grid, title, ('cond(Jr), angular row x L', condition), log=True,
               cmap='viridis_r')
    written.append(outdir / 'condition.png')
    figure.tight_layout()
    figure.savefig(written[-1], dpi=90)
    plt.close(figure)
    return written


def main(argv: list[str]) -> int:
    parser = ArgumentParser(prog='scripts/workspace.sh', description=__doc__.split('\n\n')[0])
    parser.add_argument('outdir', type=pathlib.Path, help='where the maps go')
    parser.add_argument('--configurations', type=int, default=1_000_000, metavar='N',
                        help='random configurations (default 1000000)')
    parser.add_argument('--bins', type=int, default=200, help='cells per map axis (200)')
    parser.add_argument('--seed', type=int, default=0, help='random seed (0)')
    parser.add_argument('--params-file', type=pathlib.Path,
                        default=ROOT / 'config' / 'scara.yaml', help='the robot (config)')
    parser.add_argument('--arm', metavar='NAME', help='an arm preset (config/arms/NAME.yaml) '
                        'layered over the robot of --params-file')
    args = parser.parse_args(argv)
    if args.configurations < 1000:
        parser.error(f'--configurations {args.configurations}: expected at least 1000')
    if not 10 <= args.bins <= 2000:
        parser.error(f'--bins {args.bins}: expected 10 to 2000')

    from scara_description.core.description import ConfigError, load_description
    from scara_kinematics.core.model import kinematic_model
    from scara_kinematics.core.workspace import workspace_maps

    from scara_description.arms import UnknownArm, arm_file

    try:
        presets = [] if args.arm is None else [arm_file(args.arm, ROOT / 'config' / 'arms')]
    except UnknownArm as error:
        parser.error(f'--arm {error}')
    try:
        model = kinematic_model(load_description(str(args.params_file), *presets))
    except ConfigError as error:
        print(f'workspace.sh: error: {error}', file=sys.stderr)
        return 2
    try:
        args.outdir.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        print(f'workspace.sh: error: {args.outdir}: {error.strerror}', file=sys.stderr)
        return 2
    started = time.perf_counter()
    result = workspace_maps(model, args.configurations, args.bins, args.seed)
    computed = time.perf_counter() - started
    figures = draw(result, args.outdir, model.theta2_offset if model.chain is None else None)
    document = {'configurations': result['configurations'], 'seed': result['seed'],
                'summary': result['summary'], 'seconds_to_compute': computed,
                'maps': {name: grid.to_json() for name, grid in result['maps'].items()}}
    path = args.outdir / 'workspace.json'
    path.write_text(json.dumps(document, allow_nan=False), encoding='utf-8')
    print(f'{args.configurations} configurations mapped in {computed:.2f} s')
    for key, value in result['summary'].items():
        print(f'  {key}: {value}')
    print('wrote ' + ', '.join(str(p) for p in figures + [path]))
    return 0


if __name__ == '__main__':
    raise SystemExit(main(sys.argv[1:]))
