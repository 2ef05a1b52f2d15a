"""Real-time scheduling of a process: SCHED_FIFO for every one of its threads (no ROS).

A 1 kHz loop on the wall clock split over processes waits on the kernel's
scheduler at every hop: on a machine shared with other work the normal scheduler
lets a woken loop process wait for a busy one's time slice, and an effort then
reaches the simulator several periods after the state it answers. Under
SCHED_FIFO a woken thread runs at once, ahead of every normal process
(``scripts/bench.sh load`` measures both). ros2_control's controller manager
does the same (its ``thread_priority``, 50).

Every thread of the process is set, the DDS ones included; threads started later
inherit the policy (pthreads' default). Linux keeps 5 % of each second for normal
processes (``/proc/sys/kernel/sched_rt_runtime_us``), so a runaway real-time loop
cannot lock the machine up. It needs CAP_SYS_NICE (root) or an ``ulimit -r`` of
at least the priority; without, nothing changes and the reason is given.
"""
from __future__ import annotations

import os
import resource

#: The highest SCHED_FIFO priority Linux gives.
MAX_PRIORITY = 99


class RealtimeError(RuntimeError):
    """The scheduling could not be changed; the message says why and what to do."""


def _threads() -> list[int]:
    try:
        return [int(tid) for tid in os.listdir('/proc/self/task')]
    except OSError:  # no /proc: the calling thread only
        return [0]


def set_fifo(priority: int) -> int:
    """Put every thread of this process under SCHED_FIFO at ``priority`` (1..99);
    returns how many threads were set. RealtimeError (nothing changed for the threads
    not yet set, the reason said) if the kernel refuses."""
    if not 1 <= priority <= MAX_PRIORITY:
        raise RealtimeError(f'priority {priority}: SCHED_FIFO takes 1..{MAX_PRIORITY}')
    param = os.sched_param(priority)
    done = 0
    for tid in _threads():
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, param)
            done += 1
        except ProcessLookupError:  # a thread that ended meanwhile
            continue
        except PermissionError:
            limit = _rtprio_limit()
            raise RealtimeError(
                f'SCHED_FIFO {priority} refused: not permitted (it needs CAP_SYS_NICE, '
                f'e.g. root, or an rtprio limit of at least {priority}: `ulimit -r` is '
                f'{limit} here)') from None
        except OSError as error:
            raise RealtimeError(f'SCHED_FIFO {priority} refused: {error.strerror}') from None
    return done


def _rtprio_limit() -> str:
    soft, _ = resource.getrlimit(resource.RLIMIT_RTPRIO)
    return 'unlimited' if soft == resource.RLIM_INFINITY else str(soft)


def scheduling(pid: int = 0) -> str:
    """A thread's policy as a person reads it (``SCHED_FIFO 50``, ``SCHED_OTHER``): the
    calling thread's, or that of ``pid`` (a process's main thread)."""
    policy = os.sched_getscheduler(pid)
    if policy in (os.SCHED_FIFO, os.SCHED_RR):
        name = 'SCHED_FIFO' if policy == os.SCHED_FIFO else 'SCHED_RR'
        return f'{name} {os.sched_getparam(pid).sched_priority}'
    return {os.SCHED_OTHER: 'SCHED_OTHER', os.SCHED_BATCH: 'SCHED_BATCH',
            os.SCHED_IDLE: 'SCHED_IDLE'}.get(policy, f'policy {policy}')
