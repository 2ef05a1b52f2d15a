"""A process held to a share of one CPU, as a busy or slow machine would hold it: a cgroup
of its own with a CFS quota (cgroup v1's cpu controller, or v2's cpu.max). Needs root, as
CI has. Tests make their own overrun with it instead of asking for a rate the machine may
well keep."""
from __future__ import annotations

import os
import pathlib

V1 = pathlib.Path('/sys/fs/cgroup/cpu')
V2 = pathlib.Path('/sys/fs/cgroup')
PERIOD_US = 100_000


def available() -> str | None:
    """None when a throttle can be made here; else why not."""
    if os.geteuid() != 0:
        return 'a cgroup CPU quota needs root (CI runs as root)'
    v2 = (V2 / 'cgroup.controllers').exists() and 'cpu' in (
        V2 / 'cgroup.controllers').read_text().split()
    if not (V1 / 'cpu.cfs_quota_us').exists() and not v2:
        return 'no cgroup cpu controller on this machine'
    return None


class Throttle:
    """``share`` of one CPU (0.1: 10 ms of every 100 ms) for the processes ``add``-ed, until
    ``close`` (they go back to the parent group, and the group is removed)."""

    def __init__(self, share: float) -> None:
        quota = max(1000, int(share * PERIOD_US))
        self.v1 = (V1 / 'cpu.cfs_quota_us').exists()
        root = V1 if self.v1 else V2
        self.group = root / f'scara-throttle-{os.getpid()}-{id(self)}'
        self.parent = root
        self.group.mkdir()
        if self.v1:
            (self.group / 'cpu.cfs_period_us').write_text(str(PERIOD_US))
            (self.group / 'cpu.cfs_quota_us').write_text(str(quota))
        else:
            (self.group / 'cpu.max').write_text(f'{quota} {PERIOD_US}')
        self.pids: list[int] = []

    def add(self, pid: int) -> None:
        """Move process ``pid`` (all its threads) into the group."""
        (self.group / 'cgroup.procs').write_text(str(pid))
        self.pids.append(pid)

    def close(self) -> None:
        for pid in self.pids:
            try:
                (self.parent / 'cgroup.procs').write_text(str(pid))
            except (ProcessLookupError, OSError):
                pass  # (gone already)
        try:
            self.group.rmdir()
        except OSError:
            pass

    def __enter__(self) -> 'Throttle':
        return self

    def __exit__(self, *exc) -> None:
        self.close()
