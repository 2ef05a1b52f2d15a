"""Service round trips of every service against a bare std_srvs/Trigger server, timed in
the same run across processes: one client (interleaved calls), then four concurrent
client processes per service. The servers are the suite's own executables."""
from __future__ import annotations

import json
import pathlib
import signal
import subprocess
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'scara.yaml'
INSTALL = ROOT / 'ros2_ws' / 'install'
HERE = pathlib.Path(__file__).resolve().parent
SERVICES = ['trigger', 'compute_fk', 'compute_ik', 'compute_jacobian', 'compute_dynamics']


def _servers() -> list[subprocess.Popen]:
    ros = ['--ros-args', '--params-file', str(CONFIG), '-r', '__ns:=/scara']
    commands = [[str(INSTALL / 'scara_kinematics/lib/scara_kinematics/kinematics_server'), *ros],
                [str(INSTALL / 'scara_dynamics/lib/scara_dynamics/dynamics_server'), *ros],
                [sys.executable, str(HERE / 'trigger_server.py')]]
    return [subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for c in commands]


def _clients(service: str, count: int, clients: int) -> dict:
    """{service: (latencies ms, unanswered)} over ``clients`` processes."""
    processes = [subprocess.Popen([sys.executable, str(HERE / 'service_client.py'), service,
                                   str(count)], stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True)
                 for _ in range(clients)]
    merged: dict = {}
    for process in processes:
        out, err = process.communicate(timeout=300)
        if process.returncode != 0:
            raise RuntimeError(f'benchmark client of {service} failed:\n{err[-2000:]}')
        answer = json.loads(out)
        for key, times in answer['ms'].items():
            old_times, old_lost = merged.get(key, ([], 0))
            merged[key] = (old_times + times, old_lost + answer['lost'][key])
    return merged


def _row(service: str, measured, base) -> dict:
    (times, lost), (base_times, _) = measured, base
    p50, p99 = np.percentile(times, [50, 99])
    b50 = float(np.percentile(base_times, 50))
    return {'service': service, 'calls': len(times), 'lost': lost, 'p50_ms': float(p50),
            'p99_ms': float(p99), 'p50_ratio': float(p50 / b50)}


def bench_services(calls: int = 2000, concurrent_calls: int = 500) -> dict:
    servers = _servers()
    try:
        # one client calling every service in turn: all see the same machine load
        single = _clients('all', calls, 1)
        concurrent = {service: _clients(service, concurrent_calls, 4)[service]
                      for service in SERVICES}
    finally:
        for server in servers:
            server.send_signal(signal.SIGINT)
            server.wait(15)
    return {
        'one_client': [_row(s, single[s], single['trigger']) for s in SERVICES],
        'four_clients': [_row(s, concurrent[s], concurrent['trigger']) for s in SERVICES],
        'target': 'p50 <= 1.25 x trigger, p99 <= 2 ms (one client)',
    }


def show(result: dict) -> None:
    for key, title in (('one_client', 'one client'), ('four_clients', 'four clients')):
        print(f'  {title}:')
        for row in result[key]:
            print(f"    {row['service']:<18} p50 {row['p50_ms']:6.3f} ms  p99 "
                  f"{row['p99_ms']:6.3f} ms  p50/trigger {row['p50_ratio']:5.2f}  "
                  f"({row['calls']} calls, {row['lost']} unanswered in 2 s)")
    print(f"  target: {result['target']}")
