"""launch.sh --cell FILE: a cell of arms (issue 37, its first step), each arm the suite in
its own namespace with its tf prefix, its base placed in the cell's world on /tf_static.

Each arm is one launch.py of its own (a child process: its container, its log directory
LOG_DIR/NAME), with the arm's parameter files (scara_bringup.cell_file) and one more that
gives its state_publisher the prefix and the base pose. Output is relayed line by line,
prefixed with the arm's name; SIGINT/SIGTERM stop every arm; the exit code is the worst.
Every arm runs on the wall clock: one simulator stepping every arm on one /clock (and so
--sim-time, --lockstep, --record of the cell, --view of the cell, --black-box) is what
issue 37 builds next, and those options are refused here, saying so.
"""
from __future__ import annotations

import pathlib
import signal
import subprocess
import sys
import threading
import time

import yaml
from scara_bringup.cell_file import CellError, load_cell

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: What a cell cannot take yet (one clock for the cell, its bag and view: issue 37).
NOT_YET = ('--sim-time', '--lockstep', '--real-time-factor', '--record', '--view',
           '--foxglove', '--black-box', '--black-box-dir', '--replay', '--namespace',
           '--arm', '--params-file', '--no-default-params', '--nodes', '--print-params',
           '--realtime-priority')


def refused(argv: list[str]) -> list[str]:
    return [option for option in NOT_YET
            if any(a == option or a.startswith(option + '=') for a in argv)]


def placement_file(log_dir: pathlib.Path, arm, world: str) -> pathlib.Path:
    """The arm's own last parameter file: its state_publisher's prefix and base pose."""
    path = log_dir / f'{arm.name}.cell.yaml'
    path.write_text(yaml.safe_dump({'/**/state_publisher': {'ros__parameters': {
        'frame_prefix': arm.frame_prefix,
        'base': {'parent_frame': world, 'xyz': list(arm.xyz), 'rpy': list(arm.rpy)}}}}))
    return path


def relay(name: str, stream) -> None:
    for line in iter(stream.readline, ''):
        text = line.rstrip('\n')
        if text.startswith('[launch] '):
            text = text[len('[launch] '):]
        print(f'[launch] {name}: {text}', flush=True)


def run_cell(cell_path: str, rest: list[str], log_dir: str | None) -> int:
    """Start every arm of the cell; 0 when all stopped cleanly, 2 for a bad cell file."""
    try:
        cell = load_cell(cell_path, ROOT / 'config' / 'scara.yaml', ROOT / 'config' / 'arms')
    except CellError as error:
        print(f'launch.sh: error: --cell {error}', file=sys.stderr)
        return 2
    stamp = time.strftime('%Y%m%d-%H%M%S')
    logs = pathlib.Path(log_dir or ROOT / 'log' / f'cell-{stamp}').resolve()
    logs.mkdir(parents=True, exist_ok=True)
    names = ', '.join(f'{arm.name} ({arm.namespace})' for arm in cell.arms)
    print(f'[launch] cell {cell_path}: {len(cell.arms)} arms, {names}, in the frame '
          f'{cell.world_frame}; logs in {logs}', flush=True)
    children: dict[str, subprocess.Popen] = {}
    stopping = threading.Event()

    def on_signal(signum, frame) -> None:
        if not stopping.is_set():
            print(f'[launch] {signal.Signals(signum).name}: stopping the cell', flush=True)
        stopping.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    threads = []
    for arm in cell.arms:
        files = [a for path in (*arm.files[1:], placement_file(logs, arm, cell.world_frame))
                 for a in ('--params-file', str(path))]
        command = [sys.executable, str(ROOT / 'scripts' / 'launch.py'), '--namespace',
                   arm.namespace, *files, '--log-dir', str(logs / arm.name), *rest]
        children[arm.name] = subprocess.Popen(command, stdout=subprocess.PIPE,
                                              stderr=subprocess.STDOUT, text=True,
                                              stdin=subprocess.DEVNULL)
        thread = threading.Thread(target=relay, args=(arm.name, children[arm.name].stdout),
                                  daemon=True)
        thread.start()
        threads.append(thread)
    ended: set[str] = set()
    # an arm that stops (a node of it died, or its --duration came) leaves the others on
    while not stopping.is_set() and len(ended) < len(children):
        for name, child in children.items():
            if name not in ended and child.poll() is not None:
                ended.add(name)
                if child.returncode and len(ended) < len(children):
                    print(f'[launch] {name} stopped (exit {child.returncode}); the other arms '
                          'go on', flush=True)
        time.sleep(0.1)
    for child in children.values():
        if child.poll() is None:
            child.send_signal(signal.SIGTERM)
    codes = {}
    for name, child in children.items():
        try:
            codes[name] = child.wait(60)
        except subprocess.TimeoutExpired:
            child.kill()
            codes[name] = child.wait()
    for thread in threads:
        thread.join(5)
    worst = max(codes.values())
    bad = {name: code for name, code in codes.items() if code}
    print('[launch] the cell stopped' + (f' (exit codes {bad})' if bad else ''), flush=True)
    return 2 if 2 in codes.values() else worst
