"""A stall probe: what the machine itself does to a real-time thread (cyclictest's idea).

    python scripts/bench/stall_probe.py SECONDS [PRIORITY [CPU]]

One thread at SCHED_FIFO PRIORITY (60: above the suite's 50) sleeps to each
millisecond of a 1 kHz grid for SECONDS and prints, one line each, every wake
later than STALL_NS: the wall-clock time (ns) it was due and how late it woke. A
thread at that priority is preempted by nothing in this machine but the kernel's
own work, so what it sees is a stall of the machine (a hypervisor that holds the
virtual CPUs, say), which every process of the loop suffers alike. With CPU it is
pinned to that CPU and sees that CPU's stalls (one probe per CPU sees them all).
"""
from __future__ import annotations

import os
import sys
import time

#: A wake this late (ns) is a stall.
STALL_NS = 300_000


def main(argv: list[str]) -> int:
    seconds = float(argv[1])
    priority = int(argv[2]) if len(argv) > 2 else 60
    if len(argv) > 3:
        os.sched_setaffinity(0, {int(argv[3])})
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    offset = time.time_ns() - time.monotonic_ns()
    start = time.monotonic_ns()
    end = start + int(seconds * 1e9)
    k = 1
    while (due := start + k * 1_000_000) < end:
        pause = due - time.monotonic_ns()
        if pause > 0:
            time.sleep(pause * 1e-9)
        late = time.monotonic_ns() - due
        if late > STALL_NS:
            print(due + offset, late, flush=True)
            k += late // 1_000_000  # the ticks it slept through are not counted again
        k += 1
    return 0


if __name__ == '__main__':
    raise SystemExit(main(sys.argv))
