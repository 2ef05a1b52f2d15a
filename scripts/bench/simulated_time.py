"""Simulated time: how fast the control loop runs when the simulator owns the clock.

The loop (reference, simulator, controller) runs in lockstep with the recorder on, in
one scara_container (the recorder hosted) or as four processes (the loop and
bag_recorder):
- as fast as it goes (``--real-time-factor max``), for ``seconds`` simulated seconds:
  the real-time factor reached, simulated seconds per wall second;
- at ``--real-time-factor 1``, for ``real_seconds``: the factor it holds;
each alone and beside two CPU hogs (``while True`` processes, one per core).
Every figure is read from the bag: each /clock message's value (simulated time) against
its publish time (the wall clock where it was published), from the first /clock recorded
to the last, so start-up and discovery do not count; the tracking RMS is the joint
states against the reference of the same stamp (both on the simulator's grid) after
TRANSIENT simulated seconds. The offline real-time factor of the simulator core, timed
in the same run, is the baseline: the ratio of the two is what ROS costs. Two floors,
timed in the same run too (lockstep_floors.py), say what bounds each figure: the work a
tick cannot do without (the core's step, the reference's sample, the law, the tick's
five messages encoded and written to the bag), and the processes deployment's DDS
traffic of a tick alone, in four processes doing nothing else (both on the quiet
machine, before the runs).
"""
from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
from scara_bringup.suite import PACKAGE_OF

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'scara.yaml'
INSTALL = ROOT / 'ros2_ws' / 'install'
LOOP = ('reference_generator', 'joint_state_simulator', 'computed_torque_controller')
TRANSIENT = 3.0  # s of simulated time before tracking is judged


def _executable(package: str, name: str) -> str:
    return str(INSTALL / package / 'lib' / package / name)


def _ros(*overrides: str) -> list[str]:
    ros = ['--ros-args', '--params-file', str(CONFIG), '-r', '__ns:=/scara']
    for value in overrides:
        ros += ['-p', value]
    return ros


def _start(command: list[str]) -> subprocess.Popen:
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def read_bag(bag: pathlib.Path) -> dict:
    """The real-time factor and the tracking RMS of a recorded lockstep run."""
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    from scara_interfaces.msg import JointSetpoint
    from sensor_msgs.msg import JointState

    types = {'/clock': Clock, '/scara/joint_states': JointState,
             '/scara/reference': JointSetpoint}
    clock, states, references = [], {}, {}
    for path in sorted(bag.glob('*.mcap')):
        with open(path, 'rb') as stream:
            for _, channel, message in make_reader(stream).iter_messages(topics=list(types)):
                msg = deserialize_message(message.data, types[channel.topic])
                if channel.topic == '/clock':
                    simulated = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
                    clock.append((simulated, message.publish_time))
                elif channel.topic == '/scara/joint_states':
                    states[_stamp(msg)] = np.array(msg.position)
                else:
                    references[_stamp(msg)] = np.array(msg.position)
    clock.sort()
    simulated = (clock[-1][0] - clock[0][0]) * 1e-9
    wall = (clock[-1][1] - clock[0][1]) * 1e-9
    judged = [s for s in states if s in references and s > TRANSIENT * 1e9]
    error = np.array([references[s] - states[s] for s in judged])
    return {'simulated_s': simulated, 'wall_s': wall, 'real_time_factor': simulated / wall,
            'tracking_rms': np.sqrt(np.mean(error ** 2, axis=0)).tolist(),
            'states_judged': len(judged)}


def run_case(deployment: str, factor: str, seconds: float, hogs: int,
             workdir: pathlib.Path) -> dict:
    from scara_runtime.clock_reader import LatestClock

    bag = workdir / f'{deployment}-{factor}-{hogs}'
    pace = 0.0 if factor == 'max' else float(factor)
    overrides = ['use_sim_time:=true', 'clock.publish:=true', 'lockstep:=true',
                 f'clock.real_time_factor:={pace!r}']
    busy = [_start([sys.executable, '-c', 'while True: pass']) for _ in range(hogs)]
    clock = LatestClock('bench_clock')
    if deployment == 'container':
        processes = [_start([_executable('scara_bringup', 'scara_container'), '--nodes',
                             'reference,simulator,controller', '--record', str(bag),
                             *_ros(*overrides)])]
    else:
        processes = [_start([_executable('scara_runtime', 'bag_recorder'), str(bag),
                             *_ros('use_sim_time:=true')])]
        processes += [_start([_executable(PACKAGE_OF[name], name), *_ros(*overrides)])
                      for name in LOOP]
    try:
        deadline = time.monotonic() + 60.0 + seconds * 10.0
        while clock.seconds() < seconds and time.monotonic() < deadline:
            time.sleep(0.2)
    finally:
        clock.close()
        for process in processes:
            process.send_signal(signal.SIGINT)
        codes = [process.wait(30) for process in processes]
        for hog in busy:
            hog.kill()
            hog.wait()
    return {'deployment': deployment, 'pace': factor, 'hogs': hogs, **read_bag(bag),
            'exit_codes': codes}


def bench_time(seconds: float | None = None) -> dict:
    from lockstep_floors import middleware_floor, work_floor
    from loop import realtime_factor

    seconds = seconds or float(os.environ.get('SCARA_BENCH_TIME_SECONDS', 30.0))
    real_seconds = 2.0 * seconds  # 60 s at the default
    offline = realtime_factor('rk4')
    floors = {'work': work_floor(), 'middleware': middleware_floor(int(seconds * 1000))}
    runs = []
    with tempfile.TemporaryDirectory(prefix='bench-time-') as workdir:
        for hogs in (0, 2):
            for deployment, factor, length in (('container', 'max', seconds),
                                               ('processes', 'max', seconds),
                                               ('container', '1', real_seconds)):
                runs.append(run_case(deployment, factor, length, hogs, pathlib.Path(workdir)))
    return {'offline_real_time_factor': offline, 'floors': floors, 'runs': runs}


def show(result: dict) -> None:
    offline = result['offline_real_time_factor']
    print(f"  simulator core alone (RK4, no ROS): {offline:.1f}x real time")
    work, middleware = result['floors']['work'], result['floors']['middleware']
    print(f"  work floor, a tick's unavoidable work timed offline: {work['tick_us']:.1f} us "
          f"(RK4 step {work['rk4_step_us']:.1f}, reference sample "
          f"{work['reference_sample_us']:.1f}, law {work['control_law_us']:.1f}, CDR of the "
          f"5 recorded messages {work['cdr_encode_5_us']:.1f}, their MCAP writes "
          f"{work['mcap_write_5_us']:.1f}): at most {work['real_time_factor']:.1f}x real time")
    cpu = middleware['cpu_us_per_tick']
    print(f"  middleware floor, the processes' 10 DDS deliveries a tick and no work: "
          f"{middleware['real_time_factor']:.2f}x real time, "
          f"{middleware['cpu_us_per_tick_total']:.0f} us of CPU a tick ("
          + ', '.join(f'{role} {us:.0f}' for role, us in cpu.items()) + ')')
    for run in result['runs']:
        target = ('(target 1.00 +- 0.01)' if run['pace'] == '1' else
                  '(target >= 10 here, >= 3 on a machine 2.5x slower)'
                  if run['deployment'] == 'container' else '(target >= 2)')
        rms = max(run['tracking_rms'])
        which = 'middleware' if run['deployment'] == 'processes' else 'work'
        floor = (middleware if which == 'middleware' else work)['real_time_factor']
        under_floor = ('' if run['pace'] == '1' else
                       f", {floor / run['real_time_factor']:4.1f}x under the {which} floor")
        print(f"  {run['deployment']:<10} lockstep, pace {run['pace']:<3}, {run['hogs']} hogs: "
              f"{run['real_time_factor']:6.3f}x real time {target}, "
              f"{offline / run['real_time_factor']:5.1f}x under the core{under_floor}; "
              f"{run['simulated_s']:.1f} simulated s in {run['wall_s']:.1f} s; tracking RMS "
              f"{rms:.2e} (target <= 1e-3); exits {run['exit_codes']}")
