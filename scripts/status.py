"""The suite's health from /diagnostics, one screen (see status.sh).

Subscribes to /diagnostics (reliable, volatile), keeps the newest status of each name
and hardware_id (the node's namespace: an arm of a cell), and prints them every --period
seconds: level, name and message, one line each, worst first, with the age of each report;
with several hardware ids (a cell), grouped by it, each line saying whose it is. A status
not heard from for three periods is shown STALE. In a terminal the screen is redrawn;
otherwise each refresh is a block. --once waits for the first report (10 s at most), then
one period, prints that screen and exits: 0 when every status is OK, 1 when one is WARN,
ERROR or STALE, 3 when nothing was heard. Ctrl-C: 130.
"""
from __future__ import annotations

import sys
import time

from scara_runtime.cli import ArgumentParser

LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}
#: --once: how long the first report may take (the nodes' discovery, their period).
FIRST_REPORT_S = 10.0


def parse(argv: list[str]):
    parser = ArgumentParser(prog='scripts/status.sh', description=__doc__.split('\n\n')[0])
    parser.add_argument('--period', type=float, default=1.0, metavar='S',
                        help='seconds between two screens (1, the nodes\' diagnostics.period)')
    parser.add_argument('--once', action='store_true', help='one screen, then exit')
    args = parser.parse_args(argv)
    if not 0.05 <= args.period <= 60.0:
        parser.error(f'--period {args.period:g}: expected seconds in [0.05, 60]')
    return args


def screen(latest: dict, now: float, period: float) -> tuple[str, int]:
    """(the text, the worst level) of the newest statuses: {(hardware_id, name): (received,
    status)}."""
    rows = []
    for (hardware, name), (received, status) in latest.items():
        level = status.level[0] if isinstance(status.level, bytes) else int(status.level)
        if now - received > 3 * period:
            level = 3
        rows.append((hardware, level, name, status.message, now - received))
    groups = sorted({r[0] for r in rows})
    worst_of = {g: max(r[1] for r in rows if r[0] == g) for g in groups}
    # one arm: worst first; a cell: arm by arm (the worst arm first), worst first within
    rows.sort(key=lambda r: (-worst_of[r[0]], r[0], -r[1], r[2]) if len(groups) > 1
              else (-r[1], r[2]))
    worst = max((r[1] for r in rows), default=0)
    width = max((len(r[2]) for r in rows), default=4)
    owner = max((len(g) for g in groups), default=0) + 2
    lines = [f'{time.strftime("%H:%M:%S")}  {len(rows)} statuses on /diagnostics'
             + (f' from {len(groups)} arms' if len(groups) > 1 else '')
             + f', worst {LEVELS[worst]}']
    for hardware, level, name, message, age in rows:
        whose = f'{"[" + hardware + "]":<{owner}}  ' if len(groups) > 1 else ''
        lines.append(f'{LEVELS[level]:<5}  {whose}{name:<{width}}  {message}  '
                     f'({age:.1f} s ago)')
    return '\n'.join(lines), worst


def main(argv: list[str]) -> int:
    args = parse(argv)
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from scara_runtime.diagnostics import DIAGNOSTICS_QOS

    rclpy.init()
    node = rclpy.create_node('scara_status')
    latest: dict = {}

    def on_report(array) -> None:
        now = time.monotonic()
        for status in array.status:
            latest[(status.hardware_id, status.name)] = (now, status)
    node.create_subscription(DiagnosticArray, '/diagnostics', on_report, DIAGNOSTICS_QOS)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    terminal = sys.stdout.isatty()

    def spin(seconds: float) -> None:
        until = time.monotonic() + seconds
        while time.monotonic() < until:
            executor.spin_once(timeout_sec=max(0.0, until - time.monotonic()))
    try:
        if args.once:  # the first report (discovery takes a moment), then a whole period
            deadline = time.monotonic() + FIRST_REPORT_S
            while not latest and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.1)
        while True:
            spin(args.period)
            text, worst = screen(latest, time.monotonic(), args.period)
            if args.once:
                if not latest:
                    print(f'status.sh: no /diagnostics heard in {FIRST_REPORT_S:g} s: is '
                          'the suite running?', file=sys.stderr)
                    return 3
                print(text)
                return 0 if worst == 0 else 1
            print(('\x1b[H\x1b[2J' if terminal else '\n') + text, flush=True)
    except KeyboardInterrupt:
        return 130
    except ExternalShutdownException:  # SIGTERM (rclpy's handler): a stop asked for
        return 0
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
