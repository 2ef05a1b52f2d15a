"""Recorder throughput, loss and CPU: JointState published by another process on one topic
at 1 kHz and 5 kHz, and on five topics at 1 kHz each, for ``seconds``, recorded by
bag_recorder, counted back with rosbags. The recorder's CPU is taken over the publishing
window (start-up and discovery excluded) and compared in the same run with its executor
waking once a message (SCARA_EXECUTOR=stream, the baseline) and batched (its default:
one wake per 10 ms)."""
from __future__ import annotations

import json
import pathlib
import signal
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
RECORDER = ROOT / 'ros2_ws/install/scara_runtime/lib/scara_runtime/bag_recorder'
#: (topics, rate of each in Hz)
CASES = ((1, 1000.0), (1, 5000.0), (5, 1000.0))


def _cpu_seconds(pid: int) -> float:
    fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / 100.0


def measure(topics: int, rate: float, seconds: float, executor: str = 'batched') -> dict:
    import collections
    import os

    from rosbags.rosbag2 import Reader

    names = [f'/benchrec/joint_states_{k}' for k in range(topics)]
    with tempfile.TemporaryDirectory() as tmp:
        bag = pathlib.Path(tmp) / 'bag'
        recorder = subprocess.Popen([str(RECORDER), str(bag), *names, '--ros-args', '-r',
                                     '__ns:=/benchrec'], stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL,
                                    env={**os.environ, 'SCARA_EXECUTOR': executor})
        try:
            publisher = subprocess.Popen([sys.executable, str(HERE / 'stream_publisher.py'),
                                          ','.join(names), str(rate), str(seconds)],
                                         stdout=subprocess.PIPE, text=True)
            assert publisher.stdout.readline().strip() == 'publishing'
            cpu = _cpu_seconds(recorder.pid)
            out, _ = publisher.communicate(timeout=seconds + 120)
            cpu = _cpu_seconds(recorder.pid) - cpu
            sent = json.loads(out)
        finally:
            recorder.send_signal(signal.SIGINT)
            code = recorder.wait(30)
        with Reader(bag) as reader:
            stamps = collections.defaultdict(set)
            for connection, _, raw in reader.messages():
                stamps[connection.topic].add(int.from_bytes(raw[4:8], 'little'))
    recorded = sum(len(s) for s in stamps.values())
    return {'topics': topics, 'rate_hz': rate, 'executor': executor,
            'published': sent['published'], 'recorded': recorded,
            'lost': sent['published'] - recorded,
            'throughput_per_s': recorded / sent['seconds'],
            'recorder_cpu_s_per_s': cpu / sent['seconds'], 'recorder_exit': code}


def bench_record(seconds: float = 10.0) -> dict:
    return {'runs': [measure(topics, rate, seconds, executor) for topics, rate in CASES
                     for executor in ('stream', 'batched')],
            'target': 'every message in the bag'}


def show(result: dict) -> None:
    for run in result['runs']:
        print(f"  {run['topics']} x {run['rate_hz']:.0f} Hz, {run['executor']:<7}: published "
              f"{run['published']}, in the bag {run['recorded']}, lost {run['lost']} (target 0); "
              f"recorder {run['throughput_per_s']:.0f} msg/s at "
              f"{run['recorder_cpu_s_per_s'] * 100:.0f} % CPU while publishing; exit "
              f"{run['recorder_exit']}")
