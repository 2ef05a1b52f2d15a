"""A cell of arms (issue 37): what each arm costs in one container.

For N = 1, 2, 4 and 8 seed arms (a cell file of N seeds, arm1 ... armN), one
scara_container ``--cell`` hosts each arm's reference, simulator, controller and state
publisher:
- on the wall clock at 1 kHz, ``seconds`` with an observer taking every arm's
  controller_state (with its DDS source time): the container's CPU observed; the answers lost
  (ticks of the 1 ms grid, between the window's first and last, without a
  controller_state of that arm); the reaction, from a tick's stamp (its place on the
  wall clock's grid) to its answer written (the controller_state's source time), p99
  over every arm (the arms of a tick run one after the other: the last one's waits for
  the others); then, the observer gone, ``seconds`` more: the container's CPU, the cell's
  own (its controller_state, heard by nobody, is neither built nor written to DDS; the
  observer's DDS reader made each arm write it at 1 kHz);
- in lockstep as fast as it goes (the cell's one clock), ``seconds / 2`` with an
  observer on /clock only: simulated seconds per wall second.
The marginal cost of an arm is (CPU(N) - CPU(1)) / (N - 1), as a share of CPU(1), of
both CPUs.
The counts run in ``rounds`` (2; SCARA_BENCH_CELL_ROUNDS), the second in the reverse
order, so that this machine's drift (its speed changes by up to 2x within minutes) falls
on both ends alike: each figure is the median of the rounds (a marginal: of each round's
own, against that round's one arm), the answers lost and the reaction p99 the worst, and
each round's marginal and lockstep factor are printed beside it.
Then one arm's loop with the in-process rule (runtime.intra_process: a topic only hosted
nodes hear is handed over in-process, not written to DDS) and without it
(``--no-intra-process``), side by side (loop.measure, its observer on three topics).
"""
from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import tempfile
import time

import numpy as np
import yaml
from loop import (CONFIG, Observer, _cpu_seconds, _executable, _stamp,  # beside this script
                  measure)

COUNTS = (1, 2, 4, 8)
MS = 1_000_000
LOCKSTEP = ('-p', 'use_sim_time:=true', '-p', 'clock.publish:=true', '-p', 'lockstep:=true',
            '-p', 'clock.real_time_factor:=0.0')


def cell_file(directory: pathlib.Path, count: int) -> pathlib.Path:
    """N seed arms, 1.5 m apart along x (the seed's base turned z up, as in two_arms)."""
    path = directory / f'seeds_{count}.yaml'
    path.write_text(yaml.safe_dump({'cell': {'arms': [
        {'name': f'arm{k + 1}', 'arm': 'seed',
         'base': {'xyz': [1.5 * k, 0.0, 0.0], 'rpy': [1.5707963267948966, 0.0, 0.0]}}
        for k in range(count)]}}))
    return path


def start(cell: pathlib.Path, *ros: str) -> subprocess.Popen:
    return subprocess.Popen([_executable('scara_container'), '--cell', str(cell), '--nodes',
                             'reference,simulator,controller,state', '--ros-args',
                             '--params-file', str(CONFIG), *ros],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def stop(process: subprocess.Popen) -> int:
    process.send_signal(signal.SIGTERM)
    try:
        return process.wait(30)
    except subprocess.TimeoutExpired:
        process.kill()
        return process.wait()


def wall_clock(cell: pathlib.Path, count: int, seconds: float) -> dict:
    """Two windows of ``seconds`` of one container: with the observer (lost, reaction,
    CPU observed), then without it (CPU: the cell as deployed, whose 1 kHz streams nobody
    outside the process hears, so the controller's controller_state is neither built nor
    written to DDS)."""
    from scara_interfaces.msg import ControllerState
    from scara_testing.ros import Capture

    topics = {f'/arm{k + 1}/controller_state': ControllerState for k in range(count)}
    observer = Capture(topics, f'bench_cell_{count}', source_time=True)
    observing = True
    process = start(cell)
    try:
        observer.wait_for_publishers(60.0)
        for topic in topics:
            observer.wait_for(topic, 1, 60.0)
        time.sleep(3.0)  # the start's transient and discovery settle
        marks = {topic: observer.count(topic) for topic in topics}
        observed = cpu_share(process.pid, seconds)
        ends = {topic: observer.count(topic) for topic in topics}
        time.sleep(0.3)  # the window's last answers still coming
        observer.close()
        observing = False
        time.sleep(2.0)  # the observer's readers unmatched (its participant said goodbye)
        cpu = cpu_share(process.pid, seconds)
        alive = process.poll() is None
    finally:
        code = stop(process)
        if observing:
            observer.close()
    lost, reactions = 0, []
    for topic in topics:
        window = observer.messages(topic, marks[topic])[:ends[topic] - marks[topic]]
        written = {_stamp(m): t for t, m in window}
        first, last = min(written), max(written)
        lost += sum(1 for s in range(first, last + 1, MS) if s not in written)
        reactions += [t - s for s, t in written.items()]
    return {'cpu': cpu, 'cpu_observed': observed, 'lost': lost,
            'reaction_p99_ms': float(np.percentile(reactions, 99)) * 1e-6,
            'answers': len(reactions), 'alive': alive, 'exit_code': code}


def cpu_share(pid: int, seconds: float) -> float:
    """Cores the process ``pid`` used over the next ``seconds`` (all its threads)."""
    cpu, begun = _cpu_seconds(pid), time.monotonic()
    time.sleep(seconds)
    return (_cpu_seconds(pid) - cpu) / (time.monotonic() - begun)


def lockstep(cell: pathlib.Path, seconds: float) -> float:
    """Simulated seconds per wall second of the cell in lockstep, as fast as it goes."""
    from rosgraph_msgs.msg import Clock
    from scara_testing.ros import Capture

    observer = Capture({'/clock': Clock}, 'bench_cell_clock')
    process = start(cell, *LOCKSTEP)
    try:
        observer.wait_for('/clock', 2000, 120.0)  # started, and 2 s of simulated time
        mark, begun = observer.messages('/clock', observer.count('/clock') - 1)[0], \
            time.monotonic()
        time.sleep(seconds)
        elapsed = time.monotonic() - begun
        last = observer.messages('/clock', observer.count('/clock') - 1)[0]
    finally:
        stop(process)
        observer.close()

    def simulated(msg) -> float:
        return msg[1].clock.sec + msg[1].clock.nanosec * 1e-9
    return (simulated(last) - simulated(mark)) / elapsed


def bench_cell(seconds: float = 20.0, rounds: int | None = None) -> dict:
    if rounds is None:
        given = os.environ.get('SCARA_BENCH_CELL_ROUNDS', '2')
        if not given.isdigit() or int(given) < 1:
            raise SystemExit(f'SCARA_BENCH_CELL_ROUNDS={given}: expected a whole number of '
                             'rounds, 1 or more')
        rounds = int(given)
    runs: dict[int, list[dict]] = {count: [] for count in COUNTS}
    with tempfile.TemporaryDirectory() as scratch:
        for r in range(rounds):
            for count in (COUNTS if r % 2 == 0 else COUNTS[::-1]):
                cell = cell_file(pathlib.Path(scratch), count)
                row = wall_clock(cell, count, seconds)
                row['lockstep_rtf'] = lockstep(cell, seconds / 2)
                runs[count].append(row)
    rows = []
    for count in COUNTS:
        these = runs[count]
        row = {'arms': count, 'cpu': float(np.median([x['cpu'] for x in these])),
               'cpu_observed': float(np.median([x['cpu_observed'] for x in these])),
               'lost': max(x['lost'] for x in these),
               'reaction_p99_ms': max(x['reaction_p99_ms'] for x in these),
               'lockstep_rtf': float(np.median([x['lockstep_rtf'] for x in these])),
               'lockstep_rtf_rounds': [x['lockstep_rtf'] for x in these],
               'alive': all(x['alive'] for x in these), 'rounds': these}
        if count > 1:
            for key, cpu in (('marginal', 'cpu'), ('marginal_observed', 'cpu_observed')):
                marginals = [(x[cpu] - one[cpu]) / (count - 1) / one[cpu]
                             for x, one in zip(these, runs[1])]
                row[key], row[f'{key}_rounds'] = float(np.median(marginals)), marginals
        rows.append(row)
    observer = Observer()
    try:
        rule = measure('container', seconds, observer)
        without = measure('container', seconds, observer,
                          container_args=('--no-intra-process',))
    finally:
        observer.close()

    def one(run):
        return {'cpu': run['cpu_total'], 'lost': run['joint_states_lost']
                + run['controller_state_lost'], 'reaction_p99_ms': run['reaction_p99_ms']}
    return {'arms': rows, 'seconds': seconds, 'rounds': rounds,
            'targets': {'lost': '0 up to 4 arms', 'marginal': '<= 0.7 of the first arm',
                        'lockstep_rtf': '>= 2 with 4 arms'},
            'one_arm': {'in_process': one(rule), 'over_dds': one(without),
                        'ratio': rule['cpu_total'] / without['cpu_total']}}


def show(result: dict) -> None:
    if 'arms' in result:
        rounds = result.get('rounds', 1)
        print(f"seed arms in one container, {result['seconds']:g} s on the wall clock at 1 kHz "
              f"each, then lockstep over {result['seconds'] / 2:g} s; the median of {rounds} "
              "round(s), each round's in brackets (lost and p99: the worst):")
        print("CPU: the cell alone (as deployed: nobody outside the container hears its "
              "streams); observed: while the observer takes every arm's controller_state "
              "over DDS (lost and p99 are its)")
        print(f"{'arms':>5} {'CPU %':>7} {'marginal':>18} {'observed CPU %':>15} "
              f"{'marginal observed':>18} {'lost':>6} {'p99 ms':>7} {'lockstep x':>18}")

        def each(values) -> str:
            return ' (' + ' '.join(f'{v:.2f}' for v in values) + ')' if rounds > 1 else ''

        def marginal(row, key) -> str:
            return f"{row[key]:.2f}{each(row[f'{key}_rounds'])}" if key in row else '-'
        for row in result['arms']:
            lockstep = f"{row['lockstep_rtf']:.2f}{each(row['lockstep_rtf_rounds'])}"
            print(f"{row['arms']:>5} {row['cpu'] * 100:>7.1f} {marginal(row, 'marginal'):>18} "
                  f"{row['cpu_observed'] * 100:>15.1f} "
                  f"{marginal(row, 'marginal_observed'):>18} {row['lost']:>6} "
                  f"{row['reaction_p99_ms']:>7.3f} {lockstep:>18}")
        targets = result['targets']
        print(f"targets: lost {targets['lost']}; marginal {targets['marginal']}; lockstep "
              f"{targets['lockstep_rtf']}")
    one = result['one_arm']
    for name, label in (('in_process', 'with the in-process rule'),
                        ('over_dds', 'every topic over DDS (--no-intra-process)')):
        run = one[name]
        print(f"one arm, {label:<42} CPU {run['cpu'] * 100:5.1f} %   lost {run['lost']}   "
              f"reaction p99 {run['reaction_p99_ms']:.3f} ms")
    print(f"the rule's cost against DDS: {one['ratio']:.2f}x")
