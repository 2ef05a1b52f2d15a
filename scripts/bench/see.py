"""Benchmark group ``see``: what seeing the arm costs. The container's CPU over the same
window with the loop alone (reference, simulator, controller), then with state_publisher,
then also the viewer, then also the Foxglove bridge with one client subscribed to every
channel; each step's difference is what that node adds."""
from __future__ import annotations

import signal
import time

from loop import _cpu_seconds, _start
from stack import FoxgloveClient

STEPS = [('loop', 'reference,simulator,controller'),
         ('+ state_publisher', 'reference,simulator,controller,state'),
         ('+ viewer', 'reference,simulator,controller,state,viewer'),
         ('+ foxglove_bridge and a client', 'reference,simulator,controller,state,viewer,'
          'foxglove')]


def bench_see(window: float = 15.0) -> dict:
    rows = []
    for name, nodes in STEPS:
        container = _start('scara_container', '--nodes', nodes)
        client = FoxgloveClient()
        if 'foxglove' in nodes:
            client.start()
        try:
            time.sleep(6.0)  # start-up, discovery, the client subscribed
            before = _cpu_seconds(container.pid)
            frames = client.frames()
            time.sleep(window)
            cpu = (_cpu_seconds(container.pid) - before) / window
            rate = (client.frames() - frames) / window
        finally:
            client.stop.set()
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
