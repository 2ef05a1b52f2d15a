"""Benchmark group ``stack``: the whole suite as a user runs it, at 1 kHz.

``scripts/launch.sh --record DIR --view --foxglove`` for ``seconds`` (60), with one
Foxglove-protocol client (websockets, offering both subprotocols) subscribed to
every channel it advertises, and the loop benchmark's DDS observer (joint_states
and controller_state, for the reaction). Over the measured window it reports:
- messages lost per topic, in the bag and at the client: for the stamped
  joint_states and controller_state, stamps missing from the 1 ms grid; for
  effort_command (unstamped), how many fewer than joint_states;
- the joint-state-to-controller-state reaction seen by the observer, p50 and p99;
- the CPU of every process the launcher started (children included: the viewer's
  meshcat server), and the total.
"""
from __future__ import annotations

import json
import pathlib
import re
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
TICK_NS = 1_000_000
STAMPED = ('joint_states', 'controller_state')
TOPICS = ('joint_states', 'effort_command', 'controller_state')


def _cdr_stamp(payload: bytes) -> int:
    """header.stamp (ns) of a CDR message whose first field is a std_msgs/Header."""
    sec, nanosec = struct.unpack_from('<iI', payload, 4)  # after the encapsulation
    return sec * 1_000_000_000 + nanosec


class FoxgloveClient(threading.Thread):
    """Subscribes to every channel; keeps (receive ns, stamp or None) per topic name."""

    def __init__(self, url: str = 'ws://127.0.0.1:8765') -> None:
        super().__init__(daemon=True)
        self.url = url
        self.stop = threading.Event()
        self.received: dict[str, list] = {}
        self.channels: dict[int, str] = {}
        self.error = None

    def frames(self) -> int:
        """Message frames received so far, every channel."""
        return sum(len(rows) for rows in list(self.received.values()))

    def run(self) -> None:
        from websockets.exceptions import ConnectionClosed
        from websockets.sync.client import connect

        deadline = time.monotonic() + 60.0
        while True:
            try:
                socket = connect(self.url, max_size=None, legacy=True,  # (the with below)
                                 subprotocols=['foxglove.sdk.v1', 'foxglove.websocket.v1'])
                break
            except OSError as error:
                if time.monotonic() > deadline:
                    self.error = str(error)
                    return
                time.sleep(0.5)
        subscriptions: dict[int, str] = {}
        with socket:
            while not self.stop.is_set():
                try:
                    frame = socket.recv(timeout=0.5)
                except TimeoutError:
                    continue
                except ConnectionClosed:  # the bridge stopped first: the run is over
                    return
                if isinstance(frame, str):
                    message = json.loads(frame)
                    if message.get('op') == 'advertise':
                        new = [c for c in message['channels'] if c['id'] not in self.channels]
                        for channel in new:
                            self.channels[channel['id']] = channel['topic']
                            subscriptions[channel['id']] = channel['topic']
                        socket.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                            {'id': c['id'], 'channelId': c['id']} for c in new]}))
                    continue
                if frame[0] != 1:  # message data: op, subscription id, log time, payload
                    continue
                subscription = struct.unpack_from('<I', frame, 1)[0]
                topic = subscriptions.get(subscription, '?').rsplit('/', 1)[-1]
                payload = frame[13:]
                stamp = _cdr_stamp(payload) if topic in STAMPED else None
                self.received.setdefault(topic, []).append((time.time_ns(), stamp))


def _lost_on_grid(stamps) -> int:
    if not len(stamps):
        return -1
    grid = (np.array(sorted(set(stamps))) - min(stamps)) // TICK_NS
    return int(grid[-1] + 1 - len(grid))


def _losses(rows: dict, start_ns: int, end_ns: int) -> dict:
    """rows: {topic: [(time ns, stamp or None)]}; judged on the window by time."""
    window = {t: [r for r in rows.get(t, []) if start_ns <= r[0] <= end_ns] for t in TOPICS}
    out = {t: _lost_on_grid([s for _, s in window[t]]) for t in STAMPED}
    out['effort_command'] = max(0, len(window['joint_states']) - len(window['effort_command']))
    out['counts'] = {t: len(window[t]) for t in TOPICS}
    return out


def _bag_rows(bag: pathlib.Path) -> dict:
    from mcap.reader import make_reader

    rows: dict[str, list] = {}
    for path in sorted(bag.glob('*.mcap')):
        with open(path, 'rb') as stream:
            for _, channel, message in make_reader(stream).iter_messages():
                topic = channel.topic.rsplit('/', 1)[-1]
                if topic in TOPICS:
                    stamp = _cdr_stamp(message.data) if topic in STAMPED else None
                    rows.setdefault(topic, []).append((message.log_time, stamp))
    return rows


def _tree_cpu(pids: dict) -> dict:
    """{name: utime + stime (s) of the process and its children}."""
    import psutil

    out = {}
    for name, pid in pids.items():
        try:
            process = psutil.Process(pid)
            total = sum(process.cpu_times()[:2])
            for child in process.children(recursive=True):
                try:
                    total += sum(child.cpu_times()[:2])
                except psutil.NoSuchProcess:
                    pass
            out[name] = total
        except psutil.NoSuchProcess:
            out[name] = float('nan')
    return out


def measure(seconds: float = 60.0, warmup: float = 8.0) -> dict:
    from loop import Observer, _stamp

    with tempfile.TemporaryDirectory(prefix='scara-stack-') as tmp:
        bag = pathlib.Path(tmp) / 'bag'
        launcher = subprocess.Popen(
            [sys.executable, str(ROOT / 'scripts' / 'launch.py'), '--record', str(bag),
             '--view', '--foxglove', '--log-dir', str(pathlib.Path(tmp) / 'logs')],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        pids = {}
        lines = []

        def read():
            for line in launcher.stdout:
                lines.append(line)
                found = re.search(r'started (\S+) \(pid (\d+)\)', line)
                if found:
                    pids[found.group(1)] = int(found.group(2))
        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        client = FoxgloveClient()
        client.start()
        observer = Observer()
        try:
            observer.capture.wait_for_publishers(60.0)
            time.sleep(warmup)
            marks = observer.marks()
            before = _tree_cpu(pids)
            start_ns, started = time.time_ns(), time.monotonic()
            time.sleep(seconds)
            elapsed = time.monotonic() - started
            end_ns = time.time_ns()
            after = _tree_cpu(pids)
            end = observer.marks()
        finally:
            launcher.send_signal(signal.SIGINT)
            code = launcher.wait(60)
            client.stop.set()
            reader.join(5)
        cpu = {name: (after[name] - before[name]) / elapsed for name in before}
        capture = observer.capture
        states = capture.messages('/scara/joint_states', marks['/scara/joint_states'])[
            :end['/scara/joint_states'] - marks['/scara/joint_states']]
        answers = capture.messages('/scara/controller_state',
                                   marks['/scara/controller_state'])[
            :end['/scara/controller_state'] - marks['/scara/controller_state']]
        observer.close()
        t_state = {_stamp(m): t for t, m in states}
        t_answer = {_stamp(m): t for t, m in answers}
        reaction = np.array([t_answer[s] - t for s, t in t_state.items() if s in t_answer]) * 1e-6
        bag_rows = _bag_rows(bag)
        # the bag's log times are the recorder's receive times: the same window
        return {
            'seconds': elapsed, 'launcher_exit': code, 'client_error': client.error,
            'bag_lost': _losses(bag_rows, start_ns, end_ns),
            'client_lost': _losses(client.received, start_ns, end_ns),
            'reaction_p50_ms': float(np.percentile(reaction, 50)) if len(reaction) else None,
            'reaction_p99_ms': float(np.percentile(reaction, 99)) if len(reaction) else None,
            'cpu': cpu, 'cpu_total': float(sum(cpu.values())),
            'launcher_output_tail': ''.join(lines[-5:]),
        }


def bench_stack(seconds: float = 60.0) -> dict:
    return measure(seconds)


def show(result: dict) -> None:
    for where in ('bag_lost', 'client_lost'):
        row = result[where]
        print(f"{where.split('_')[0]:<7} lost: " + ', '.join(
            f'{t} {row[t]} of {row["counts"][t]}' for t in TOPICS) + '  (target 0)')
    print(f"reaction p50 {result['reaction_p50_ms']:.3f} ms, p99 "
          f"{result['reaction_p99_ms']:.3f} ms (target p99 <= 2 ms)")
    print('CPU: ' + ', '.join(f'{name} {100 * value:.1f} %'
                              for name, value in result['cpu'].items())
          + f"; total {100 * result['cpu_total']:.1f} % (target <= 100 %)")
