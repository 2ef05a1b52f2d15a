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
  that did not cross back);
- the reaction over the link: a controller state's receive time on the robot host
  minus its stamp (the tick of the joint state it answers): the simulator's
  publish, both crossings and the controller's work, p50 and p99;
- the CPU of each host's container (utime + stime over the window);
- the tracking RMS.
"""
from __future__ import annotations

import pathlib
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'scara.yaml'
INSTALL = ROOT / 'ros2_ws' / 'install'
CONTAINER = INSTALL / 'scara_dynamics' / 'lib' / 'scara_dynamics' / 'scara_container'
NODES = {'robot': 'simulator,state', 'control': 'reference,controller'}
WARM_UP = 10.0
MS = 1_000_000


def _cpu_seconds(pid: int) -> float:
    fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / 100.0


def _command(name: str, bag: pathlib.Path) -> list[str]:
    return [str(CONTAINER), '--nodes', NODES[name], '--record', str(bag), '--ros-args',
            '--params-file', str(CONFIG), '-r', '__ns:=/scara', '--log-level', 'warn']


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def run_case(where: str, seconds: float, workdir: pathlib.Path) -> dict:
    sys.path.insert(0, str(ROOT / 'test'))
    from two_hosts import TwoHosts  # test/two_hosts.py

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
    from two_hosts import read_bag, tracking_rms

    robot, control = read_bag(bags['robot']), read_bag(bags['control'])
    sent = [m for t, m in robot['/scara/joint_states'] if start <= t <= end]
    stamps = {_stamp(m) for m in sent}
    crossed = {_stamp(m) for _, m in control['/scara/joint_states']} & stamps
    answers = {_stamp(m): t for t, m in robot['/scara/controller_state'] if _stamp(m) in stamps}
    reaction = np.array([answers[s] - s for s in sorted(answers)]) * 1e-6
    return {'where': where, 'seconds': elapsed, 'joint_states': len(stamps),
            'states_lost': len(stamps - crossed), 'answers_lost': len(stamps - set(answers)),
            'reaction_p50_ms': float(np.percentile(reaction, 50)),
            'reaction_p99_ms': float(np.percentile(reaction, 99)),
            'cpu': cpu, 'tracking_rms': tracking_rms(robot, start, end).tolist(),
            'alive': alive, 'exit_codes': codes}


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
              f"the way back (target 0)")
        print(f"    reaction (stamp -> answer on the robot host) p50 "
              f"{run['reaction_p50_ms']:.3f} ms, p99 {run['reaction_p99_ms']:.3f} ms; CPU "
              f"{cpu}; tracking RMS "
              f"{np.array2string(np.array(run['tracking_rms']), precision=2)}; exit codes "
              f"{run['exit_codes']}")
    print(f"  reaction p99 across the link / on one host: {result['reaction_p99_ratio']:.2f} "
          '(target <= 1.5)')
