"""Where one 1 kHz tick's CPU goes in the container: each hot callback's thread CPU time.

    python scripts/bench/tick_profile.py [SECONDS] [--observer]   (from scripts/bench.sh env)

Runs scara_container (reference, simulator, controller, state publisher) in this
process with the callbacks below wrapped to sum their thread CPU time; after a 5 s
settle it reports each one's share of a core over SECONDS (10), with the process's
whole CPU. ``--observer`` adds the loop benchmark's DDS observer (another process),
so the three observed topics are written to DDS as in ``bench.sh loop``. The
wrapping adds ~1 us a call (a thread-CPU clock read each side): figures are upper
bounds, the process total is what matters. No profiler needed (py-spy, cProfile
stay out of the dependencies).
"""
from __future__ import annotations

import collections
import importlib
import pathlib
import subprocess
import sys
import threading
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
#: (module, class, method, what it is): wrapped in this order; nested ones include inner
HOT = (
    ('scara_runtime.fixed_rate', 'FixedRate', 'run_due',
     'every tick of both schedules (all below)'),
    ('scara_control.nodes.reference_generator', 'ReferenceGenerator', 'on_tick',
     'reference: sample, JointSetpoint, deliver to the controller'),
    ('scara_dynamics.nodes.joint_state_simulator', 'JointStateSimulator', 'on_tick',
     'simulator tick, incl. the deliveries of its JointState'),
    ('scara_dynamics.core.simulator', 'JointSimulator', 'step', '  RK4 step'),
    ('scara_control.nodes.computed_torque_controller', 'ComputedTorqueController',
     'on_state', '  controller, incl. its publishes'),
    ('scara_control.core.supervisor', 'ControllerSupervisor', 'on_state',
     '    supervisor + law'),
    ('scara_control.core.control_law', 'ComputedTorqueLaw', 'compute', '      law'),
    ('scara_control.nodes.computed_torque_controller', 'ComputedTorqueController',
     'publish', '    effort_command + controller_state'),
    ('scara_description.nodes.state_publisher', 'StatePublisher', 'on_state',
     '  state publisher (reads; /tf at 20 Hz)'),
    ('rclpy.publisher', 'Publisher', 'publish', 'rclpy publish (DDS write), any node'),
    ('scara_runtime.intra_process', 'Fanout', 'dds',
     'DDS write of a hosted publisher (bytes or rclpy)'),
)
#: the DDS writes of runtime.intra_process's fan-outs: per-instance attributes, wrapped as
#: each fan-out is made (the key ('Fanout', 'dds') of HOT)
FANOUT_WRITES = ('_dds_publish', '_dds_publish_bytes')


def _wrap(totals, calls, key, function):
    clock = time.thread_time_ns

    def wrapped(*args, **kwargs):
        start = clock()
        try:
            return function(*args, **kwargs)
        finally:
            totals[key] += clock() - start
            calls[key] += 1
    return wrapped


def main(argv: list[str]) -> int:
    seconds = float(argv[0]) if argv and not argv[0].startswith('-') else 10.0
    totals, calls = collections.Counter(), collections.Counter()
    for module, cls, method, _ in HOT:
        owner = getattr(importlib.import_module(module), cls)
        if cls == 'Fanout':
            make = owner.__init__

            def init(self, *args, _make=make, **kwargs):
                _make(self, *args, **kwargs)
                for name in FANOUT_WRITES:
                    setattr(self, name, _wrap(totals, calls, ('Fanout', 'dds'),
                                              getattr(self, name)))
            owner.__init__ = init
            continue
        setattr(owner, method, _wrap(totals, calls, (cls, method), getattr(owner, method)))
    observer = None
    if '--observer' in argv:
        observer = subprocess.Popen(  # run where loop.py is: '-c' imports from the cwd
            [sys.executable, '-c', 'import time; from loop import Observer; '
             'o = Observer(); time.sleep(1e9)'], cwd=ROOT / 'scripts' / 'bench',
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def report() -> None:
        time.sleep(5.0)
        totals.clear()
        calls.clear()
        cpu, wall = time.process_time(), time.monotonic()
        time.sleep(seconds)
        elapsed, cpu = time.monotonic() - wall, time.process_time() - cpu
        print(f'container, {seconds:g} s{" with the DDS observer" if observer else ""}: '
              f'process CPU {100 * cpu / elapsed:.1f} % of a core')
        for module, cls, method, what in HOT:
            key = (cls, method)
            rate = calls[key] / elapsed
            each = totals[key] / max(1, calls[key]) * 1e-3
            print(f'  {100 * totals[key] * 1e-9 / elapsed:5.1f} %  {rate:6.0f}/s '
                  f'{each:7.1f} us  {what} ({cls}.{method})')
        sys.stdout.flush()
        import signal
        import os
        os.kill(os.getpid(), signal.SIGINT)
    threading.Thread(target=report, daemon=True).start()
    from scara_bringup.container import main as container
    try:
        return container(['scara_container', '--nodes', 'reference,simulator,controller,state',
                          '--ros-args', '--params-file', str(ROOT / 'config' / 'scara.yaml'),
                          '-r', '__ns:=/scara', '--log-level', 'warn'])
    finally:
        if observer is not None:
            observer.terminate()
            observer.wait(10)


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
