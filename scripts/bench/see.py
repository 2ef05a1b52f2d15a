"""Benchmark group ``see``: what seeing the arm costs. The container's CPU over the same
window with the loop alone (reference, simulator, controller), then with state_publisher,
then also the viewer, then also the Foxglove bridge with one client subscribed to every
channel; each step's difference is what that node adds."""
from __future__ import annotations

import json
import signal
import threading
import time

from loop import _cpu_seconds, _start

STEPS = [('loop', 'reference,simulator,controller'),
         ('+ state_publisher', 'reference,simulator,controller,state'),
         ('+ viewer', 'reference,simulator,controller,state,viewer'),
         ('+ foxglove_bridge and a client', 'reference,simulator,controller,state,viewer,'
          'foxglove')]


def _foxglove_client(stop: threading.Event, counts: dict) -> None:
    from websockets.sync.client import connect

    deadline = time.monotonic() + 30.0
    while True:
        try:
            socket = connect('ws://127.0.0.1:8765', max_size=None,
                             subprotocols=['foxglove.sdk.v1', 'foxglove.websocket.v1'])
            break
        except OSError:
            if time.monotonic() > deadline:
                return
            time.sleep(0.5)
    subscribed = set()
    with socket:
        while not stop.is_set():
            try:
                frame = socket.recv(timeout=0.5)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                message = json.loads(frame)
                if message['op'] == 'advertise':
                    new = [c['id'] for c in message['channels'] if c['id'] not in subscribed]
                    subscribed.update(new)
                    socket.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                        {'id': c, 'channelId': c} for c in new]}))
            else:
                counts['frames'] = counts.get('frames', 0) + 1


def bench_see(window: float = 15.0) -> dict:
    rows = []
    for name, nodes in STEPS:
        container = _start('scara_container', '--nodes', nodes)
        stop, counts = threading.Event(), {}
        client = None
        if 'foxglove' in nodes:
            client = threading.Thread(target=_foxglove_client, args=(stop, counts),
                                      daemon=True)
            client.start()
        try:
            time.sleep(6.0)  # start-up, discovery, the client subscribed
            before = _cpu_seconds(container.pid)
            frames = counts.get('frames', 0)
            time.sleep(window)
            cpu = (_cpu_seconds(container.pid) - before) / window
            rate = (counts.get('frames', 0) - frames) / window
        finally:
            stop.set()
            container.send_signal(signal.SIGTERM)
            container.wait(15)
        rows.append({'step': name, 'cpu': cpu, 'client_messages_per_s': rate})
    return {'rows': rows, 'window_s': window}


def show(result: dict) -> None:
    previous = None
    for row in result['rows']:
        added = '' if previous is None else f'  (adds {(row["cpu"] - previous) * 100:.1f} %)'
        client = (f', client receives {row["client_messages_per_s"]:.0f} msg/s'
                  if row['client_messages_per_s'] else '')
        print(f"{row['step']:<34} container {row['cpu'] * 100:5.1f} % of a core{added}{client}")
        previous = row['cpu']
