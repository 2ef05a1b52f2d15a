"""Load and soak of compute_ik: four client processes (soak_client.py) with random and
malformed requests for ``seconds`` against one kinematics_server; its RSS is read
from /proc after a warm-up and at the end.

    python -m scara_testing.soak [SECONDS]    (default 300; scripts/soak.sh)
"""
from __future__ import annotations

import json
import pathlib
import signal
import subprocess
import sys
import time

from .ros import CONFIG, executable


def rss_mb(pid: int) -> float:
    for line in pathlib.Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f'no VmRSS for {pid}')


def run_soak(seconds: float, clients: int = 4, warmup: float = 10.0) -> dict:
    server = subprocess.Popen(
        [str(executable('scara_kinematics', 'kinematics_server')),
         '--ros-args', '--params-file', str(CONFIG), '-r', '__ns:=/scara'],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        workers = [subprocess.Popen([sys.executable, '-m', 'scara_testing.soak_client',
                                     str(seconds + warmup), str(seed)],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                   for seed in range(clients)]
        time.sleep(warmup)  # discovery, first calls, allocator settled
        rss_start = rss_mb(server.pid)
        reports = []
        for worker in workers:
            out, err = worker.communicate(timeout=seconds + warmup + 120)
            if worker.returncode != 0:
                raise RuntimeError(f'soak client failed:\n{err[-2000:]}')
            reports.append(json.loads(out))
        rss_end = rss_mb(server.pid)
        alive = server.poll() is None
    finally:
        server.send_signal(signal.SIGINT)
        code = server.wait(15)
    total = {key: sum(r[key] for r in reports)
             for key in ('calls', 'valid', 'malformed', 'retried', 'unanswered')}
    return {**total, 'seconds': seconds, 'clients': clients,
            'rate_per_s': total['calls'] / (seconds + warmup),
            'wrong': [w for r in reports for w in r['wrong']],
            'rss_start_mb': rss_start, 'rss_end_mb': rss_end,
            'rss_growth_mb': rss_end - rss_start, 'server_alive': alive, 'server_exit': code}


def show(report: dict) -> None:
    print(f"soak: {report['clients']} clients, {report['seconds']:g} s: {report['calls']} "
          f"compute_ik calls ({report['rate_per_s']:.0f}/s; {report['valid']} valid, "
          f"{report['malformed']} malformed), wrong answers {len(report['wrong'])}, "
          f"unanswered after 3 tries {report['unanswered']} (retried {report['retried']}); "
          f"server RSS {report['rss_start_mb']:.1f} -> {report['rss_end_mb']:.1f} MB "
          f"(growth {report['rss_growth_mb']:+.1f} MB, limit 10); server alive "
          f"{report['server_alive']}, exit {report['server_exit']}")
    for line in report['wrong'][:10]:
        print(f'    {line}')


def parse(argv: list[str]) -> float:
    from scara_runtime.cli import ArgumentParser

    parser = ArgumentParser(prog='scripts/soak.sh', description='Load and soak of compute_ik.')
    parser.add_argument('seconds', nargs='?', type=float, default=300.0,
                        help='how long (default 300)')
    seconds = parser.parse_args(argv).seconds
    if not seconds > 0:
        parser.error(f'{seconds:g}: expected a positive number of seconds')
    return seconds


if __name__ == '__main__':
    result = run_soak(parse(sys.argv[1:]))
    show(result)
    sys.exit(0 if (not result['wrong'] and not result['unanswered']
                   and result['rss_growth_mb'] <= 10 and result['server_alive']) else 1)
