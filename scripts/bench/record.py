"""Recorder throughput, loss and CPU: JointState published by another process on one topic
at 1 kHz and 5 kHz, and on five topics at 1 kHz each, for ``seconds``, recorded by
bag_recorder, counted back with rosbags. The recorder's CPU is taken over the publishing
window (start-up and discovery excluded) and compared in the same run with its executor
waking once a message (SCARA_EXECUTOR=stream, the baseline) and batched (its default:
one wake per 10 ms).

Then issue 36's targets, five topics at 1 kHz for ``long_seconds``, each against plain
recording timed in the same run: split every 10 s (``--max-bag-duration 10``: 0 lost, CPU
within 1.1x), and snapshot mode (``--snapshot-mode --snapshot-duration 10``, a snapshot
asked for at the end: CPU within 1.2x; the bag holds every message of its last 10 s)."""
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


def measure(topics: int, rate: float, seconds: float, executor: str = 'batched',
            options: tuple = (), snapshot: bool = False) -> dict:
    import collections
    import os

    from rosbags.rosbag2 import Reader

    names = [f'/benchrec/joint_states_{k}' for k in range(topics)]
    with tempfile.TemporaryDirectory() as tmp:
        bag = pathlib.Path(tmp) / 'bag'
        recorder = subprocess.Popen([str(RECORDER), str(bag), *names, *options,
                                     '--ros-args', '-r', '__ns:=/benchrec'],
                                    stdout=subprocess.DEVNULL,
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
            if snapshot:
                asked = subprocess.run([str(ROOT / 'scripts' / 'call.sh'), '--namespace',
                                        '/benchrec', 'recorder', 'snapshot'],
                                       capture_output=True, text=True, timeout=60)
                assert asked.returncode == 0, asked.stdout + asked.stderr
        finally:
            recorder.send_signal(signal.SIGINT)
            code = recorder.wait(30)
        files = len(list(bag.glob('*.mcap')))
        with Reader(bag) as reader:
            stamps = collections.defaultdict(set)
            for connection, _, raw in reader.messages():
                stamps[connection.topic].add(int.from_bytes(raw[4:8], 'little'))
    recorded = sum(len(s) for s in stamps.values())
    if snapshot:  # the window: every message from each topic's first in the bag to its last
        expected = sum(max(s) - min(s) + 1 for s in stamps.values() if s)
        window_s = min((max(s) - min(s) + 1) / rate for s in stamps.values()) if stamps else 0
    else:
        expected, window_s = sent['published'], None
    return {'topics': topics, 'rate_hz': rate, 'executor': executor,
            'options': ' '.join(options), 'files': files, 'window_s': window_s,
            'published': sent['published'], 'recorded': recorded,
            'lost': expected - recorded,
            'throughput_per_s': recorded / sent['seconds'],
            'recorder_cpu_s_per_s': cpu / sent['seconds'], 'recorder_exit': code}


#: issue 36's cases: (name, recorder options, a snapshot asked for at the end)
TARGETS = (('recording', (), False),
           ('split every 10 s', ('--max-bag-duration', '10'), False),
           ('snapshot mode', ('--snapshot-mode', '--snapshot-duration', '10'), True))


def bench_record(seconds: float = 10.0, long_seconds: float = 25.0) -> dict:
    runs = [measure(topics, rate, seconds, executor) for topics, rate in CASES
            for executor in ('stream', 'batched')]
    targets = {name: measure(5, 1000.0, long_seconds, options=options, snapshot=snapshot)
               for name, options, snapshot in TARGETS}
    base = targets['recording']['recorder_cpu_s_per_s']
    for run in targets.values():
        run['cpu_ratio'] = run['recorder_cpu_s_per_s'] / base
    return {'runs': runs, 'targets': targets,
            'target': 'every message in the bag; split: 0 lost, CPU <= 1.1x recording; '
                      'snapshot: CPU <= 1.2x recording'}


def show(result: dict) -> None:
    for run in result['runs']:
        print(f"  {run['topics']} x {run['rate_hz']:.0f} Hz, {run['executor']:<7}: published "
              f"{run['published']}, in the bag {run['recorded']}, lost {run['lost']} (target 0); "
              f"recorder {run['throughput_per_s']:.0f} msg/s at "
              f"{run['recorder_cpu_s_per_s'] * 100:.0f} % CPU while publishing; exit "
              f"{run['recorder_exit']}")
    limits = {'split every 10 s': 1.1, 'snapshot mode': 1.2}
    for name, run in result.get('targets', {}).items():
        held = (f", the snapshot holds {run['window_s']:.2f} s" if run['window_s'] is not None
                else '')
        limit = f" (target <= {limits[name]})" if name in limits else ' (the baseline)'
        print(f"  5 x 1000 Hz, {name:<16}: published {run['published']}, in the bag "
              f"{run['recorded']}, lost {run['lost']} (target 0){held}; recorder "
              f"{run['recorder_cpu_s_per_s'] * 100:.1f} % CPU, {run['cpu_ratio']:.2f}x "
              f"recording{limit}; {run['files']} file(s); exit {run['recorder_exit']}")
