"""Across hosts: the 1 kHz loop split over two machines, against the same split on one.

The robot host runs scara_container with the simulator and the state publisher and
records its namespace; the control host runs scara_container with the reference and
the controller and records too (test/two_hosts.py's two network namespaces joined by a
veth pair, UDP only; needs root). The baseline, in the same run: the same two
containers, each recording, side by side on this host (loopback, shared memory).
Each case runs ``seconds`` (60) on the wall clock after a 10 s warm-up. Read from the
bags afterwards, over the window:
- lost: joint-state stamps missing on the control host (states that did not
  cross), and answers missing on the robot host (controller states of those stamps
  the control host recorded that did not cross back); apart, the states that crossed
  and were not answered (the controller skips the stale ones of a backlog);
- the reaction over the link: a controller state's receive time on the robot host
  minus its stamp (the tick of the joint state it answers): the simulator's
  publish, both crossings and the controller's work, p50 and p99;
- the CPU of each host's container (utime + stime over the window);
- the tracking RMS.
Across the link, after the window, the link is cut for 0.5 s, 3 s and 25 s (longer
than Fast DDS's 20 s participant lease), each followed by 10 s (15 s after the long
one), and for each: how far the arm moved while cut (from 0.4 s on: the command
timeout and the brake before), and the time from the heal until tracking is back (the
start of the first 1 s of joint states, on a 0.1 s grid, with RMS <= 1e-3 on every
joint).
"""
from __future__ import annotations

import pathlib
import signal
import subprocess
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'scara.yaml'
INSTALL = ROOT / 'ros2_ws' / 'install'
CONTAINER = INSTALL / 'scara_bringup' / 'lib' / 'scara_bringup' / 'scara_container'
NODES = {'robot': 'simulator,state', 'control': 'reference,controller'}
WARM_UP = 10.0
MS = 1_000_000
CUTS = ((0.5, 10.0), (3.0, 10.0), (25.0, 15.0))  # (cut s, observed after the heal s)
BACK_RMS = 1e-3


def _cpu_seconds(pid: int) -> float:
    fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / 100.0


def _command(name: str, bag: pathlib.Path) -> list[str]:
    return [str(CONTAINER), '--nodes', NODES[name], '--record', str(bag), '--ros-args',
            '--params-file', str(CONFIG), '-r', '__ns:=/scara', '--log-level', 'warn']


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def run_case(where: str, seconds: float, workdir: pathlib.Path) -> dict:
    from scara_testing.two_hosts import TwoHosts

    hosts = TwoHosts() if where == 'two hosts' else None
    bags = {name: workdir / f'{where.replace(" ", "-")}-{name}' for name in NODES}
    processes = {}
    try:
        for name in NODES:
            command = _command(name, bags[name])
            if hosts is not None:  # ip netns exec execs the container: the pid is its own
                processes[name] = hosts.start(name, command, subprocess.DEVNULL)
            else:
                processes[name] = subprocess.Popen(command, stdout=subprocess.DEVNULL,
                                                   stderr=subprocess.STDOUT)
        time.sleep(WARM_UP)
        start, cpu = time.time_ns(), {n: _cpu_seconds(p.pid) for n, p in processes.items()}
        began = time.monotonic()
        time.sleep(seconds)
        elapsed = time.monotonic() - began
        cpu = {n: (_cpu_seconds(p.pid) - cpu[n]) / elapsed for n, p in processes.items()}
        end = time.time_ns()
        time.sleep(1.0)  # the window's last answers are on their way
        cuts = []
        for length, after in (CUTS if hosts is not None else ()):
            cut = time.time_ns()
            hosts.cut()
            time.sleep(length)
            hosts.heal()
            heal = time.time_ns()
            time.sleep(after)
            cuts.append((length, cut, heal, time.time_ns()))
        alive = {n: p.poll() is None for n, p in processes.items()}
        for process in processes.values():
            process.send_signal(signal.SIGINT)
        codes = {n: p.wait(30) for n, p in processes.items()}
    finally:
        if hosts is not None:
            hosts.close()
        else:
            for process in processes.values():
                if process.poll() is None:
                    process.kill()
    from scara_testing.two_hosts import read_bag, tracking_rms

    robot, control = read_bag(bags['robot']), read_bag(bags['control'])
    sent = [m for t, m in robot['/scara/joint_states'] if start <= t <= end]
    stamps = {_stamp(m) for m in sent}
    crossed = {_stamp(m) for _, m in control['/scara/joint_states']} & stamps
    answers = {_stamp(m): t for t, m in robot['/scara/controller_state'] if _stamp(m) in stamps}
    sent = {_stamp(m) for _, m in control['/scara/controller_state']} & crossed
    reaction = np.array([answers[s] - s for s in sorted(answers)]) * 1e-6
    return {'where': where, 'seconds': elapsed, 'joint_states': len(stamps),
            'states_lost': len(stamps - crossed), 'answers_lost': len(sent - set(answers)),
            'skipped_stale': len(crossed - sent),
            'reaction_p50_ms': float(np.percentile(reaction, 50)),
            'reaction_p99_ms': float(np.percentile(reaction, 99)),
            'cpu': cpu, 'tracking_rms': tracking_rms(robot, start, end).tolist(),
            'cuts': [_cut_figures(robot, *times) for times in cuts],
            'alive': alive, 'exit_codes': codes}


def _cut_figures(robot: dict, length: float, cut: int, heal: int, until: int) -> dict:
    """While cut: the arm's spread from 0.4 s on; after the heal: the first 1 s window
    (0.1 s steps) of joint states whose tracking RMS is within BACK_RMS on every joint."""
    from scara_testing.two_hosts import in_window, tracking_rms

    held = np.array([m.position for m in in_window(robot['/scara/joint_states'],
                                                   cut + 400 * MS, heal)])
    back = None
    for step in range(int((until - heal) / (100 * MS)) - 10):
        start = heal + step * 100 * MS
        try:
            rms = tracking_rms(robot, start, start + 1000 * MS)
        except AssertionError:  # too few states with a reference yet: not tracking
            continue
        if np.all(rms <= BACK_RMS):
            back = step * 0.1
            break
    return {'cut_s': length, 'held_spread_max': float((held.max(0) - held.min(0)).max()),
            'tracking_back_after_s': back}


def bench_hosts(seconds: float = 60.0) -> dict:
    with tempfile.TemporaryDirectory(prefix='bench-hosts-') as workdir:
        runs = [run_case(where, seconds, pathlib.Path(workdir))
                for where in ('one host', 'two hosts')]
    one, two = runs
    return {'runs': runs, 'reaction_p99_ratio': two['reaction_p99_ms'] / one['reaction_p99_ms']}


def show(result: dict) -> None:
    for run in result['runs']:
        cpu = ', '.join(f'{name} {share * 100:.0f} %' for name, share in run['cpu'].items())
        print(f"  [{run['where']}] {run['seconds']:.0f} s, {run['joint_states']} joint states: "
              f"lost {run['states_lost']} on the way out, {run['answers_lost']} answers on "
              f"the way back (target 0); {run['skipped_stale']} skipped by the controller "
              "as stale (it answers the newest of a backlog)")
        print(f"    reaction (stamp -> answer on the robot host) p50 "
              f"{run['reaction_p50_ms']:.3f} ms, p99 {run['reaction_p99_ms']:.3f} ms; CPU "
              f"{cpu}; tracking RMS "
              f"{np.array2string(np.array(run['tracking_rms']), precision=2)}; exit codes "
              f"{run['exit_codes']}")
    print(f"  reaction p99 across the link / on one host: {result['reaction_p99_ratio']:.2f} "
          '(target <= 1.5)')
    for cut in result['runs'][1]['cuts']:
        back = cut['tracking_back_after_s']
        print(f"  cut {cut['cut_s']:g} s: the arm held within {cut['held_spread_max']:.1e} "
              f"(target 5e-3); tracking (1 s RMS <= {BACK_RMS:g}) back "
              + (f"{back:.1f} s after the heal" if back is not None else 'never in the window')
              + f" (target {10 if cut['cut_s'] > 20 else 5} s)")
