"""The 1 kHz closed loop, measured from outside: simulator -> controller -> simulator.

Runs the loop for ``seconds`` in each deployment (three processes; one
scara_container with in-process delivery) with an observer process-side
capture (raw subscriptions on a StreamExecutor thread, decoded afterwards):
- lost messages: joint_states stamps missing from the 1 ms grid, joint states
  without the controller_state of their stamp, effort_command count short of
  the joint states (answers are awaited 0.3 s past the window, so the answer to
  its last joint state, still in flight, is not counted lost);
- latency: controller_state receive time minus the receive time of the joint
  state it answers (both seen by the observer: the controller's reaction,
  DDS hop included), and controller_state receive time minus its stamp (end to
  end, simulator wake-up included);
- simulator period jitter: p99 of |interval - 1 ms| between joint states as
  received by the observer (an upper bound: the observer's own wake-ups add);
- CPU of each process of the suite (utime + stime over the window);
and the offline real-time factor of the simulator core alone.
"""
from __future__ import annotations

import pathlib
import signal
import subprocess
import time

import numpy as np
from scara_bringup.suite import PACKAGE_OF

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'scara.yaml'
INSTALL = ROOT / 'ros2_ws' / 'install'
TICK_NS = 1_000_000


def _executable(name: str) -> str:
    package = PACKAGE_OF[name]
    return str(INSTALL / package / 'lib' / package / name)


def _start(name: str, *args: str, params=(), env=None) -> subprocess.Popen:
    """``params``: parameter files layered over config/scara.yaml (an arm preset)."""
    files = [a for path in (CONFIG, *params) for a in ('--params-file', str(path))]
    return subprocess.Popen([_executable(name), *args, '--ros-args', *files, '-r',
                             '__ns:=/scara'], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=env)


def _cpu_seconds(pid: int) -> float:
    fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / 100.0  # utime + stime, clock ticks


def realtime_factor(integrator: str, seconds: float = 2.0, repeat: int = 5) -> float:
    """Simulated seconds per wall second of the simulator core at 1 kHz (no ROS):
    the best of ``repeat`` runs of ``seconds`` simulated (as timeit does)."""
    from scara_dynamics.core.simulator import JointSimulator, SimulatorSettings
    from scara_description.core.description import load_description

    sim = JointSimulator(load_description(str(CONFIG)), SimulatorSettings(integrator))
    best = float('inf')
    for _ in range(repeat):
        sim.reset([0.2, 0.3, 0.2, 0.1], [0.1, 0.5, -0.3, 0.0])
        sim.set_effort([0.0, 0.0, 0.0, -4.903325])  # quill held: no stop is hit
        start = time.perf_counter()
        for _ in range(int(seconds * 1000)):
            sim.step(1e-3)
        best = min(best, time.perf_counter() - start)
    return seconds / best


class Observer:
    """Raw capture of the loop's topics, with receive times (ns, wall clock)."""

    def __init__(self):
        from scara_testing.ros import Capture
        from scara_interfaces.msg import ControllerState
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray

        self.capture = Capture({'/scara/joint_states': JointState,
                                '/scara/effort_command': Float64MultiArray,
                                '/scara/controller_state': ControllerState}, 'bench_observer')

    def marks(self) -> dict:
        return {topic: self.capture.count(topic) for topic in self.capture.types}

    def close(self) -> None:
        self.capture.close()


def _stamp(msg) -> int:
    from scara_runtime.messages.stamps import stamp_ns

    return stamp_ns(msg.header.stamp)


def measure(deployment: str, seconds: float, observer: Observer, params=(),
            container_args=()) -> dict:
    if deployment == 'container':
        processes = {'scara_container': _start('scara_container', '--nodes',
                                               'reference,simulator,controller,state',
                                               *container_args, params=params)}
    else:
        processes = {name: _start(name, params=params) for name in
                     ('reference_generator', 'joint_state_simulator',
                      'computed_torque_controller', 'state_publisher')}
    try:
        observer.capture.wait_for_publishers(30.0)
        observer.capture.wait_for('/scara/controller_state', 1, 30.0)
        time.sleep(3.0)  # transient and discovery settle
        marks = observer.marks()
        cpu = {name: _cpu_seconds(p.pid) for name, p in processes.items()}
        mine = time.process_time()
        start = time.monotonic()
        time.sleep(seconds)
        elapsed = time.monotonic() - start
        cpu = {name: (_cpu_seconds(p.pid) - cpu[name]) / elapsed for name, p in processes.items()}
        observer_cpu = (time.process_time() - mine) / elapsed
        end = observer.marks()
        time.sleep(0.3)  # the answers to the window's last joint states are still coming
        settled = observer.marks()
        alive = {name: p.poll() is None for name, p in processes.items()}
    finally:
        for process in processes.values():
            process.send_signal(signal.SIGTERM)
        codes = {name: p.wait(15) for name, p in processes.items()}
    capture = observer.capture
    states = capture.messages('/scara/joint_states', marks['/scara/joint_states'])
    states = states[:end['/scara/joint_states'] - marks['/scara/joint_states']]
    answers = capture.messages('/scara/controller_state', marks['/scara/controller_state'])
    answers = answers[:settled['/scara/controller_state'] - marks['/scara/controller_state']]
    t_state = {_stamp(m): t for t, m in states}
    stamps = np.array(sorted(t_state))
    grid = (stamps - stamps[0]) // TICK_NS
    lost_states = int(grid[-1] + 1 - len(set(grid.tolist())))
    tracking = {_stamp(m): (t, m) for t, m in answers if m.mode == 0}
    replied = {_stamp(m) for _, m in answers} | set(tracking)  # in either mode
    first, last = stamps[0], stamps[-1]
    answered = [s for s in stamps if s in tracking]
    inside = [s for s in tracking if first <= s <= last]
    reaction = np.array([tracking[s][0] - t_state[s] for s in answered]) * 1e-6
    end_to_end = np.array([tracking[s][0] - s for s in inside]) * 1e-6
    received = np.array([t for t, _ in states], dtype=np.int64)
    jitter = np.abs(np.diff(received) - TICK_NS) * 1e-6
    errors = np.array([tracking[s][1].error for s in inside])
    # efforts answering the window's joint states: from the first one's arrival to the
    # arrival of the last answer (an effort is published just before its controller_state)
    answered_at = [t for t, m in answers if first <= _stamp(m) <= last]
    efforts = sum(1 for t, _ in capture.raw['/scara/effort_command'][
        marks['/scara/effort_command']:settled['/scara/effort_command']]
        if t_state[first] <= t <= max(answered_at, default=0) + 500_000)
    return {
        'deployment': deployment, 'seconds': elapsed, 'exit_codes': codes, 'alive': alive,
        'joint_states': len(states), 'joint_states_lost': lost_states,
        'controller_state_lost': int(sum(1 for s in stamps if s not in replied)),
        'effort_command_short': int(max(0, len(states) - efforts)),
        'safe_steps': int(sum(1 for _, m in answers if m.mode != 0)),
        'reaction_p50_ms': float(np.percentile(reaction, 50)),
        'reaction_p99_ms': float(np.percentile(reaction, 99)),
        'end_to_end_p50_ms': float(np.percentile(end_to_end, 50)),
        'end_to_end_p99_ms': float(np.percentile(end_to_end, 99)),
        'jitter_p99_ms': float(np.percentile(jitter, 99)),
        'cpu': cpu, 'cpu_total': float(sum(cpu.values())), 'observer_cpu': observer_cpu,
        'tracking_rms': np.sqrt(np.mean(errors ** 2, axis=0)).tolist(),
    }


def bench_loop(seconds: float = 60.0) -> dict:
    observer = Observer()
    try:
        runs = [measure(deployment, seconds, observer)
                for deployment in ('container', 'processes')]
    finally:
        observer.close()
    return {'loop': runs,
            'realtime_factor': {'rk4': realtime_factor('rk4'),
                                'semi_implicit': realtime_factor('semi_implicit'),
                                'target': '>= 50 at 1 kHz'}}


def show(result: dict) -> None:
    for run in result.get('loop', []):
        cpu = ', '.join(f'{name} {share * 100:.0f} %' for name, share in run['cpu'].items())
        print(f"[{run['deployment']}] {run['seconds']:.0f} s, {run['joint_states']} joint "
              f"states: lost joint_states {run['joint_states_lost']}, controller_state "
              f"{run['controller_state_lost']}, effort_command {run['effort_command_short']} "
              f"(target 0); safe steps {run['safe_steps']}")
        print(f"    state->effort reaction p50 {run['reaction_p50_ms']:.3f} ms, p99 "
              f"{run['reaction_p99_ms']:.3f} ms (target 0.5 / 2); stamp->observer p50 "
              f"{run['end_to_end_p50_ms']:.3f} ms, p99 {run['end_to_end_p99_ms']:.3f} ms; "
              f"period jitter p99 {run['jitter_p99_ms']:.3f} ms")
        print(f"    CPU {cpu}: total {run['cpu_total'] * 100:.0f} % (target < 100 %); "
              f"observer {run['observer_cpu'] * 100:.0f} %; tracking RMS "
              f"{np.array2string(np.array(run['tracking_rms']), precision=2)}; "
              f"exit codes {run['exit_codes']}")
    rtf = result.get('realtime_factor')
    if rtf:
        print(f"simulator core real-time factor at 1 kHz: RK4 {rtf['rk4']:.0f}, semi-implicit "
              f"{rtf['semi_implicit']:.0f} (target {rtf['target']})")
