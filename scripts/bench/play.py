"""The bag player: a bag of five 1 kHz topics, 60 s, played to one outside subscriber.

The bag is written here (bag.mcap_writer, JointState bytes from runtime.cdr). It is
played by bag_player at rate 1 and at rate 5 to a raw subscription in this process
(scara_testing.ros.Capture, depth 1000 per topic, reliable). Reported per rate:
- messages lost (the bag's count minus those received);
- the publish-time error against the schedule: each message's publish time (its DDS
  source timestamp, taken by the player's writer) minus its due time, origin + its
  log-time offset / rate, the origin being the earliest publish time less offset /
  rate (so the figure is lateness), p50 and p99;
- the player's CPU while playing, as a share of one core: its rusage at exit less what
  it had used when the first message arrived (its start-up, given apart).
Beside them, the reading speed of bag.reader (what the player reads with) over the same
bag against rosbags' own Reader in the same run (messages per second each, and the
ratio).
"""
from __future__ import annotations

import os
import pathlib
import subprocess
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
PLAYER = ROOT / 'ros2_ws' / 'install' / 'scara_runtime' / 'lib' / 'scara_runtime' / 'bag_player'
TOPICS = [f'/bench_play/topic{k}' for k in range(5)]
MS = 1_000_000
T0 = 1_700_000_000 * 10**9


def write_bag(path: pathlib.Path, seconds: float) -> int:
    from scara_runtime.bag.mcap_writer import BagWriter, message_definition, share_msg_reader
    from scara_runtime.cdr import encoder
    from sensor_msgs.msg import JointState

    encode = encoder(JointState)
    read = share_msg_reader(os.environ['AMENT_PREFIX_PATH'].split(':'))
    definition = message_definition('sensor_msgs/msg/JointState', read)
    from scara_runtime.bag.mcap_writer import INFINITE
    offered = [{'history': 'keep_last', 'depth': 100, 'reliability': 'reliable',
                'durability': 'volatile', 'deadline': dict(INFINITE),
                'lifespan': dict(INFINITE), 'liveliness': 'automatic',
                'liveliness_lease_duration': dict(INFINITE),
                'avoid_ros_namespace_conventions': False}]  # all of rosbag2's keys
    bag = BagWriter(path)
    for topic in TOPICS:
        bag.add_topic(topic, 'sensor_msgs/msg/JointState', definition, offered, '')
    msg = JointState(name=['j1', 'j2', 'j3', 'j4'], position=[0.0] * 4, velocity=[0.0] * 4,
                     effort=[0.0] * 4)
    count = int(seconds * 1000)
    for k in range(count):
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(T0 + k * MS, 10**9)
        msg.position[0] = k * 1e-3
        data = encode(msg)
        for topic in TOPICS:
            bag.write(topic, data, T0 + k * MS)
    bag.close()
    return count * len(TOPICS)


def reading_speed(path: pathlib.Path) -> dict:
    from rosbags.rosbag2 import Reader
    from scara_runtime.bag.reader import BagReader

    started = time.perf_counter()
    ours = sum(1 for _ in BagReader(path).messages())
    ours_s = time.perf_counter() - started
    started = time.perf_counter()
    with Reader(path) as reader:
        theirs = sum(1 for _ in reader.messages())
    theirs_s = time.perf_counter() - started
    return {'ours_per_s': ours / ours_s, 'rosbags_per_s': theirs / theirs_s,
            'ratio': (ours / ours_s) / (theirs / theirs_s)}


def play(path: pathlib.Path, rate: float, total: int) -> dict:
    from scara_testing.ros import Capture
    from sensor_msgs.msg import JointState

    capture = Capture({topic: JointState for topic in TOPICS}, f'bench_play_{int(rate)}',
                      source_time=True)
    try:
        process = subprocess.Popen([str(PLAYER), str(path), '--rate', str(rate),
                                    '--wait-for-subscribers', '10',
                                    '--disable-keyboard-controls'],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        # its CPU when the first message arrives: the start-up's (imports, discovery, the
        # bag's summary), taken off the figure of the run
        while not any(capture.raw[topic] for topic in TOPICS) and process.poll() is None:
            time.sleep(0.001)
        started_cpu = cpu_seconds(process.pid)
        _, status, usage = os.wait4(process.pid, 0)
        process.returncode = os.waitstatus_to_exitcode(status)
        time.sleep(1.0)  # the last messages on their way
        received = {topic: list(capture.raw[topic]) for topic in TOPICS}
    finally:
        capture.close()
    times = sorted(t for topic in TOPICS for t, _ in received[topic])
    # each topic's k-th message was logged at T0 + k ms, due at origin + k ms / rate; the
    # origin is the earliest (publish time - offset / rate): lateness against it
    offsets = np.array([t - k * MS / rate for items in received.values()
                        for k, (t, _) in enumerate(items)])
    errors = (offsets - offsets.min()) * 1e-6
    wall = (times[-1] - times[0]) * 1e-9 if times else float('nan')
    return {'rate': rate, 'lost': total - len(times), 'exit_code': process.returncode,
            'error_p50_ms': float(np.percentile(errors, 50)),
            'error_p99_ms': float(np.percentile(errors, 99)),
            'cpu': (usage.ru_utime + usage.ru_stime - started_cpu) / max(wall, 1e-9),
            'startup_cpu_s': started_cpu, 'wall_s': wall}


def cpu_seconds(pid: int) -> float:
    """The user and system CPU a live process has used (s), from /proc."""
    try:
        fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def bench_play(seconds: float = 60.0) -> dict:
    with tempfile.TemporaryDirectory(prefix='bench-play-') as workdir:
        bag = pathlib.Path(workdir) / 'bag'
        total = write_bag(bag, seconds)
        speed = reading_speed(bag)
        runs = [play(bag, rate, total) for rate in (1.0, 5.0)]
    return {'messages': total, 'runs': runs, 'reading': speed}


def show(result: dict) -> None:
    print(f"  a bag of {len(TOPICS)} topics at 1 kHz, {result['messages']} messages")
    for run in result['runs']:
        print(f"  rate {run['rate']:g}: lost {run['lost']} (target 0); publish-time error "
              f"p50 {run['error_p50_ms']:.3f} ms, p99 {run['error_p99_ms']:.3f} ms (target "
              f"p99 <= 1); player CPU {run['cpu'] * 100:.1f} % of a core (target <= 15 %) "
              f"over {run['wall_s']:.1f} s, after a start-up of {run['startup_cpu_s']:.2f} "
              f"s of CPU; exit {run['exit_code']}")
    reading = result['reading']
    print(f"  reading: bag.reader {reading['ours_per_s']:.0f} messages/s, rosbags "
          f"{reading['rosbags_per_s']:.0f}/s: ratio {reading['ratio']:.2f}")
