"""The 1 kHz loop on a loaded machine: how it degrades, and what /diagnostics says.

Each deployment (one scara_container; four processes), and the four processes again
at real-time priority (``realtime_priority`` 50: SCHED_FIFO, runtime.realtime), runs
the loop with the state publisher, on the wall clock, beside 0, 1 and 2 busy
processes (``while True``, one per core at 2), ``seconds`` (60) each after a
warm-up, with an observer process-side capture of joint_states, controller_state
and /diagnostics. Over the window:
- answers lost: joint states with no controller_state of their stamp, less the
  ones the controller skipped as stale (it answers the newest of a backlog: counted
  apart, from its 'loop' status);
- safe-output time (the controller's 'loop' status, summed over the periods);
- the tracking RMS (controller_state.error of the tracking answers);
- an effort's age: its answer's publish time (the DDS source timestamp of its
  controller_state, written just after the effort) less the stamp of the joint state
  it answers, in periods: the worst, p99, and the share beyond 2 periods; in the
  real-time runs, beside the stall probes' count (stall_probe.py: a SCHED_FIFO 60
  thread on a 1 ms grid pinned to each CPU, woken more than 0.3 ms late) and how many
  of the answers beyond 2 periods had a stall (on either CPU) between their state's
  stamp and their publication;
- every status of the suite on /diagnostics: the count of each level; and from the
  hogs' start, the first second in which more than 10 % of the answers were older
  than 2 periods, and how long after its start an ERROR was said;
and the cost of diagnostics: the container loop (reference, simulator, controller)
with ``diagnostics.period`` 1 s against 60 s (reports 60 times rarer), alternated
three times, CPU from /proc; beside it the per-answer bookkeeping every answer pays
whatever the period (the controller's ControllerHealth and the rate counters), timed
offline, at 1 kHz. Before all that the stall probes run ``seconds`` alone, with
nothing of the suite running: how often the machine itself wakes a real-time thread
that has nothing else to do more than 2 periods late. Each such wake is a deadline of
2 periods that no loop, in any deployment or scheduling, could have kept then.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
from loop import CONFIG, ROOT, TICK_NS, _cpu_seconds, _executable, _stamp, _start

HOGS = (0, 1, 2)
LEVELS = ('OK', 'WARN', 'ERROR', 'STALE')
PROCESSES = ('reference_generator', 'joint_state_simulator', 'computed_torque_controller',
             'state_publisher')
LOOP_STATUS = 'computed_torque_controller: loop'


#: The SCHED_FIFO priority of the real-time runs (ros2_control's thread_priority).
REALTIME_PRIORITY = 50


def _suite(deployment: str, realtime: int = 0) -> dict:
    extra = ('--ros-args', '-p', f'realtime_priority:={realtime}') if realtime else ()
    if deployment == 'container':
        return {'scara_container': _start('scara_container', '--nodes',
                                          'reference,simulator,controller,state', *extra)}
    return {name: _start(name, *extra) for name in PROCESSES}


def _scheduling(processes: dict) -> str:
    """What the kernel runs the suite's processes under (their main threads)."""
    from scara_runtime.realtime import scheduling
    return ', '.join(sorted({scheduling(p.pid) for p in processes.values()}))


def _stop(processes: dict) -> dict:
    for process in processes.values():
        process.send_signal(signal.SIGTERM)
    return {name: p.wait(30) for name, p in processes.items()}


def _hogs(count: int) -> list:
    return [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(count)]


def _probe(seconds: float) -> list[subprocess.Popen]:
    """A stall probe pinned to each CPU the suite may run on."""
    return [subprocess.Popen([sys.executable, str(ROOT / 'scripts/bench/stall_probe.py'),
                              str(seconds), '60', str(cpu)], stdout=subprocess.PIPE, text=True)
            for cpu in sorted(os.sched_getaffinity(0))]


def _stalls(probes, timeout: float = 60.0) -> list[tuple[int, int]] | None:
    """The stall probes' (due, late) pairs (ns), every CPU's, in time order; None without
    probes."""
    if probes is None:
        return None
    stalls = []
    for probe in probes:
        out, _ = probe.communicate(timeout=timeout)
        stalls += [(int(due), int(late))
                   for due, late in (line.split() for line in out.splitlines())]
    return sorted(stalls)


def _in_a_stall(answers: list, stalls: list) -> int:
    """How many of the late ``answers`` ((publish time, age) in ns) had a stall of the
    probe within the time from their state's stamp to their publication."""
    return sum(any(due < t and due + late > t - age for due, late in stalls)
               for t, age in answers)


def measure(deployment: str, hogs: int, seconds: float, realtime: int = 0) -> dict:
    from diagnostic_msgs.msg import DiagnosticArray
    from scara_testing.ros import Capture
    from scara_interfaces.msg import ControllerState
    from sensor_msgs.msg import JointState

    # the writers' times (DDS source timestamps, the wall clock): when each was published
    capture = Capture({'/scara/joint_states': JointState,
                       '/scara/controller_state': ControllerState,
                       '/diagnostics': DiagnosticArray}, f'bench_load_{deployment}_{hogs}',
                      source_time=True)
    processes, busy, probe = _suite(deployment, realtime), [], None
    try:
        capture.wait_for_publishers(30.0)
        capture.wait_for('/scara/controller_state', 1, 30.0)
        time.sleep(3.0)  # the transient and discovery settle, then the hogs start
        loaded = time.time_ns()
        busy = _hogs(hogs)
        time.sleep(2.0)
        if realtime:  # what the machine itself does to a real-time thread meanwhile
            probe = _probe(seconds + 0.5)
        began = time.time_ns()
        time.sleep(seconds)
        ended = time.time_ns()
        scheduling = _scheduling(processes)  # (each sets its own once its nodes are built)
        time.sleep(1.5)  # the answers in flight, and the window's last report
        alive = {name: p.poll() is None for name, p in processes.items()}
    finally:
        for hog in busy:
            hog.kill()
            hog.wait()
        codes = _stop(processes)
        capture.close()
    stalls = _stalls(probe)
    states = [m for t, m in capture.messages('/scara/joint_states') if began <= t <= ended]
    answers = [(t, m) for t, m in capture.messages('/scara/controller_state')
               if t >= loaded]
    reports = [(t, s) for t, a in capture.messages('/diagnostics') if t >= loaded
               for s in a.status]
    window = [(t, s) for t, s in reports if began <= t <= ended + 1_000_000_000]
    stamps = np.array(sorted({_stamp(m) for m in states}))
    answered = {_stamp(m) for _, m in answers}
    loop = [{v.key: v.value for v in s.values} for _, s in window if s.name == LOOP_STATUS]
    skipped = sum(int(v['stale joint states skipped']) for v in loop)
    unanswered = int(sum(1 for s in stamps if s not in answered))
    inside = [(t, m) for t, m in answers if stamps[0] <= _stamp(m) <= stamps[-1]]
    tracking = np.array([m.error for _, m in inside if m.mode == 0])
    # an effort's age: its answer's publish time less the stamp of the state it answers
    age = np.array([(t - _stamp(m)) / TICK_NS for t, m in inside])
    late = [(t, t - _stamp(m)) for t, m in inside if t - _stamp(m) > 2 * TICK_NS]
    behind = _first_second_behind(answers)
    error_at = next((t for t, s in reports if s.level[0] == 2 and behind is not None
                     and t >= behind), None)
    levels: dict[str, list[int]] = {}
    for _, status in window:
        levels.setdefault(status.name, [0, 0, 0, 0])[status.level[0]] += 1
    grid = (stamps - stamps[0]) // TICK_NS
    return {
        'deployment': deployment, 'hogs': hogs, 'seconds': (ended - began) * 1e-9,
        'scheduling': scheduling,
        'joint_states': len(stamps),
        'joint_states_lost': int(grid[-1] + 1 - len(set(grid.tolist()))),
        'answers_missing': unanswered, 'skipped_stale': skipped,
        'answers_lost': max(0, unanswered - skipped),
        'safe_output_s': sum(float(v['safe output (s)']) for v in loop),
        'tracking_rms': (np.sqrt(np.mean(tracking ** 2, axis=0)).tolist()
                         if len(tracking) else None),
        'effort_age_max_periods': float(age.max()),
        'effort_age_p99_periods': float(np.percentile(age, 99)),
        'beyond_2_periods': float(np.mean(age > 2.0)),
        'beyond_2_count': len(late),
        'machine_stalls': None if stalls is None else len(stalls),
        'machine_stall_max_ms': None if not stalls else max(s[1] for s in stalls) * 1e-6,
        'beyond_2_in_a_machine_stall': None if stalls is None else _in_a_stall(late, stalls),
        'behind_from_s': None if behind is None else (behind - loaded) * 1e-9,
        'error_said_after_s': (None if behind is None or error_at is None
                               else (error_at - behind) * 1e-9),
        'levels': levels, 'alive': alive, 'exit_codes': codes,
    }


def _first_second_behind(answers: list) -> int | None:
    """The start (ns) of the first second, from the hogs' start, in which more than 10 %
    of the answers were published more than 2 periods after their state's stamp."""
    if not answers:
        return None
    start = answers[0][0]
    buckets: dict[int, list[int]] = {}
    for t, m in answers:
        counts = buckets.setdefault((t - start) // 1_000_000_000, [0, 0])
        counts[0] += 1
        counts[1] += (t - _stamp(m)) > 2 * TICK_NS
    for second in sorted(buckets):
        total, late = buckets[second]
        if late > 0.1 * total:
            return start + second * 1_000_000_000
    return None


def bookkeeping_us() -> float:
    """Microseconds a 1 kHz answer pays for diagnostics whatever the period: the
    controller's received_state + record, and a stream's RateStats.tick."""
    from scara_control.nodes.controller_health import ControllerHealth
    from scara_description.core.description import load_description
    from scara_runtime.diagnostics import RateStats
    from scara_testing.offline_run import supervised_law

    robot = load_description(str(CONFIG))
    sup = supervised_law(robot)
    q = np.array([0.1, 0.2, -0.2, 0.05])
    sup.add_setpoint(0, q, np.zeros(4), np.zeros(4))
    step = sup.on_state(0, q, np.zeros(4), 0, 0)
    health = ControllerHealth(robot.joint_names, time.monotonic_ns)
    rate = RateStats(TICK_NS, time.monotonic_ns)
    count, best = 20000, float('inf')
    for _ in range(5):
        began = time.perf_counter()
        for _ in range(count):
            health.received_state()
            health.record(step, 20_000)
            rate.tick()  # the simulator's, the reference's (two streams, one each here)
            rate.tick()
        best = min(best, time.perf_counter() - began)
        health.check('reference')
        rate.check()
    return best / count * 1e6


def diagnostics_cost(seconds: float = 15.0, rounds: int = 3) -> dict:
    """The container loop's CPU (share of a core) with reports each 1 s and each 60 s."""
    shares = {'1 s': [], '60 s': []}
    for _ in range(rounds):
        for arm, period in (('1 s', '1.0'), ('60 s', '60.0')):
            processes = _suite_cost(period)
            try:
                time.sleep(5.0)
                pid = processes['scara_container'].pid
                cpu, began = _cpu_seconds(pid), time.monotonic()
                time.sleep(seconds)
                shares[arm].append((_cpu_seconds(pid) - cpu) / (time.monotonic() - began))
            finally:
                _stop(processes)
    with_, without = np.mean(shares['1 s']), np.mean(shares['60 s'])
    return {'with': shares['1 s'], 'without': shares['60 s'],
            'publishing_share': float(with_ - without),
            'bookkeeping_us_per_answer': bookkeeping_us()}


def _suite_cost(period: str) -> dict:
    return {'scara_container': subprocess.Popen(
        [_executable('scara_container'), '--nodes', 'reference,simulator,controller',
         '--ros-args', '--params-file', str(CONFIG), '-r', '__ns:=/scara', '-p',
         f'diagnostics.period:={period}'], stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)}


#: How long (ms) the container is stopped (SIGSTOP) in the stall runs, 3 s apart: within
#: and beyond the schedules' 100-period lag and the 100 ms timeouts.
STALLS_MS = (30, 60, 95, 150, 400)


def container_stalls() -> list[dict]:
    """The quiet container loop (wall clock) stopped whole for each of STALLS_MS, as a
    stall of the machine stops it: per stall, from 0.5 s before to 2.5 s after, the
    answers that were not tracking and the tracking error, worst and RMS; first the same
    of a quiet second, 0.5 to 1.5 s before the first stall."""
    from scara_testing.ros import Capture
    from scara_interfaces.msg import ControllerState

    capture = Capture({'/scara/controller_state': ControllerState}, 'bench_load_stalls')
    processes = _suite('container')
    marks = []
    try:
        capture.wait_for('/scara/controller_state', 1, 30.0)
        time.sleep(4.0)  # past the transient
        pid = processes['scara_container'].pid
        for ms in STALLS_MS:
            marks.append((ms, time.time_ns()))
            os.kill(pid, signal.SIGSTOP)
            time.sleep(ms * 1e-3)
            os.kill(pid, signal.SIGCONT)
            time.sleep(3.0)
    finally:
        codes = _stop(processes)
        answers = [m for _, m in capture.messages('/scara/controller_state')]
        capture.close()
    runs = []
    for ms, began in [(0, marks[0][1] - 1_000_000_000), *marks]:
        near = [m for m in answers if began - 500_000_000 <= _stamp(m) <= began + (
            500_000_000 if ms == 0 else 2_500_000_000)]
        error = np.array([m.error for m in near if m.mode == 0])
        runs.append({'stall_ms': ms, 'answers': len(near),
                     'not_tracking': sum(m.mode != 0 for m in near),
                     'error_max': float(np.abs(error).max()) if len(error) else None,
                     'error_rms': float(np.sqrt(np.mean(error ** 2))) if len(error) else None,
                     'exit_codes': codes})
    return runs


def machine_alone(seconds: float) -> dict:
    """The stall probes with nothing of the suite running: how late the machine itself
    wakes a real-time thread that has nothing else to do. A wake more than 2 periods
    late is a deadline that no loop on this machine could have kept then, in any
    deployment or scheduling."""
    late = [late for _, late in _stalls(_probe(seconds), timeout=seconds + 30.0)]
    return {'seconds': seconds, 'stalls': len(late),
            'beyond_2_periods': sum(ns > 2 * TICK_NS for ns in late),
            'worst_ms': max(late, default=0) * 1e-6}


def bench_load(seconds: float = 60.0) -> dict:
    alone = machine_alone(seconds)
    runs = [measure(deployment, hogs, seconds, realtime)
            for deployment, realtime in (('container', 0), ('processes', 0),
                                         ('processes', REALTIME_PRIORITY)) for hogs in HOGS]
    return {'machine_alone': alone, 'runs': runs, 'stalls': container_stalls(),
            'diagnostics_cost': diagnostics_cost()}


def show(result: dict) -> None:
    alone = result['machine_alone']
    missed = (': each a deadline of 2 periods that no loop here could have kept then'
              if alone['beyond_2_periods'] else '')
    print(f"  the machine alone (the stall probe on each CPU, nothing of the suite running, "
          f"{alone['seconds']:.0f} s): {alone['stalls']} wakes more than 0.3 ms late, "
          f"{alone['beyond_2_periods']} more than 2 periods late (the worst "
          f"{alone['worst_ms']:.2f} ms){missed}")
    for run in result['runs']:
        rms = ('[' + ' '.join(f'{x:.1e}' for x in run['tracking_rms']) + ']'
               if run['tracking_rms'] is not None else 'none')
        print(f"  [{run['deployment']}, {run['hogs']} hogs, {run['scheduling']}] "
              f"{run['seconds']:.0f} s, "
              f"{run['joint_states']} joint states ({run['joint_states_lost']} lost): "
              f"answers lost {run['answers_lost']}, skipped as stale {run['skipped_stale']}; "
              f"safe output {run['safe_output_s']:.2f} s; tracking RMS {rms}")
        age = run['effort_age_max_periods']
        said = ('; never more than 10 % of a second\'s answers beyond 2 periods'
                if run['behind_from_s'] is None else
                f"; beyond 2 periods for more than 10 % of a second from "
                f"{run['behind_from_s']:.1f} s after the hogs' start: "
                + ('no ERROR said' if run['error_said_after_s'] is None
                   else f"ERROR said {run['error_said_after_s']:.2f} s later (target <= 3)"))
        print(f"    effort age: max {age:.1f} periods, p99 {run['effort_age_p99_periods']:.1f}, "
              f"{run['beyond_2_periods'] * 100:.2f} % of answers beyond 2{said}")
        if run['machine_stalls'] is not None:
            print(f"    machine stalls (a SCHED_FIFO 60 thread on each CPU woken more than "
                  f"0.3 ms late): "
                  f"{run['machine_stalls']}, the worst {run['machine_stall_max_ms'] or 0:.2f} ms;"
                  f" {run['beyond_2_in_a_machine_stall']} of the {run['beyond_2_count']} "
                  "answers beyond 2 periods had one between their state's stamp and their "
                  "publication")
        worst = {name: counts for name, counts in run['levels'].items() if any(counts[1:])}
        print('    diagnostics: ' + (', '.join(
            f"{name.split(': ')[0]} {name.split(': ')[1]} "
            + '/'.join(f'{n} {level}' for n, level in zip(counts, LEVELS) if n)
            for name, counts in sorted(worst.items())) or
            f"all {sum(sum(c) for c in run['levels'].values())} reports OK")
            + f"; exit codes {run['exit_codes']}")
    for stall in result['stalls']:
        what = ('quiet, before the first stall' if stall['stall_ms'] == 0 else
                f"stopped {stall['stall_ms']} ms (SIGSTOP), from 0.5 s before to 2.5 s after")
        worst = ('none tracking' if stall['error_max'] is None else
                 f"tracking error max {stall['error_max']:.1e}, RMS {stall['error_rms']:.1e}")
        print(f"  container, {what}: {stall['answers']} answers, {stall['not_tracking']} not "
              f"tracking; {worst}")
    cost = result['diagnostics_cost']
    print(f"  diagnostics: container loop {np.mean(cost['with']) * 100:.1f} % of a core with "
          f"reports each 1 s, {np.mean(cost['without']) * 100:.1f} % each 60 s (3 rounds): "
          f"publishing costs {cost['publishing_share'] * 100:+.2f} % of a core; the per-answer "
          f"bookkeeping {cost['bookkeeping_us_per_answer']:.2f} us, "
          f"{cost['bookkeeping_us_per_answer'] * 1e-3 * 100:.2f} % of a core at 1 kHz "
          '(target, both: <= 2 %)')
