"""Recorder throughput and loss: JointState published at 1 kHz and 5 kHz by another
process for ``seconds``, recorded by bag_recorder, counted back with rosbags. The
recorder's CPU is compared in the same run with its executor waking once a message
(SCARA_EXECUTOR=stream, the baseline) and batched (its default: one wake per 10 ms)."""
from __future__ import annotations

import json
import pathlib
import signal
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
RECORDER = ROOT / 'ros2_ws/install/scara_dynamics/lib/scara_dynamics/bag_recorder'


def _cpu_seconds(pid: int) -> float:
    fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / 100.0


def measure(rate: float, seconds: float, executor: str = 'batched') -> dict:
    import os

    from rosbags.rosbag2 import Reader

    with tempfile.TemporaryDirectory() as tmp:
        bag = pathlib.Path(tmp) / 'bag'
        recorder = subprocess.Popen([str(RECORDER), str(bag), '--ros-args', '-r',
                                     '__ns:=/benchrec'], stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL,
                                    env={**os.environ, 'SCARA_EXECUTOR': executor})
        try:
            publisher = subprocess.Popen([sys.executable, str(HERE / 'stream_publisher.py'),
                                          '/benchrec/joint_states', str(rate), str(seconds)],
                                         stdout=subprocess.PIPE, text=True)
            cpu = None
            out, _ = publisher.communicate(timeout=seconds + 120)
            cpu = _cpu_seconds(recorder.pid)
            sent = json.loads(out)
        finally:
            recorder.send_signal(signal.SIGINT)
            code = recorder.wait(30)
        with Reader(bag) as reader:
            stamps = [int.from_bytes(raw[4:8], 'little') for _, _, raw in reader.messages()]
    recorded = len(stamps)
    return {'rate_hz': rate, 'executor': executor, 'published': sent['published'], 'recorded': recorded,
            'lost': sent['published'] - len(set(stamps)),
            'throughput_per_s': recorded / sent['seconds'],
            'recorder_cpu_s_per_s': cpu / sent['seconds'] if cpu else None,
            'recorder_exit': code}


def bench_record(seconds: float = 10.0) -> dict:
    return {'runs': [measure(rate, seconds, executor) for rate in (1000.0, 5000.0)
                     for executor in ('stream', 'batched')],
            'target': 'every message in the bag'}


def show(result: dict) -> None:
    for run in result['runs']:
        print(f"  {run['rate_hz']:.0f} Hz, {run['executor']:<7}: published {run['published']}, in the bag "
              f"{run['recorded']}, lost {run['lost']} (target 0); recorder "
              f"{run['throughput_per_s']:.0f} msg/s at {run['recorder_cpu_s_per_s'] * 100:.0f} "
              f"% CPU (whole process, incl. start-up); exit {run['recorder_exit']}")
