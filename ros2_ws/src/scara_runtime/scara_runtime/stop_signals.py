"""SIGINT and SIGTERM for the suite's executables: a stop asked, never an exception thrown.

rclpy's own handlers (installed by ``rclpy.init``) shut the context down from a thread of
their own, and the executors return when they see it. Python's default SIGINT handler,
which rclpy chains to, also raises KeyboardInterrupt in the main thread wherever it is:
in the middle of a ``with lock:``, a bag write or a middleware call, whose clean-up at
shutdown can then wait for ever on what it left half done. Twice a loaded process got its
signal and neither logged nor exited again. So ``install`` puts one handler on both
signals that raises nothing: it notes the stop and arms a watchdog, so a shutdown that
does not end within ``grace`` seconds prints every thread's Python stack on stderr (the
node's log) and exits 1, where it would otherwise hang until SIGKILL with nothing said.
"""
from __future__ import annotations

import faulthandler
import signal
import subprocess

#: Seconds a stop may take (the nodes destroyed, bags finished) before the watchdog ends it.
GRACE_S = 10.0
#: Seconds a child sent SIGABRT is given to write its stacks before SIGKILL.
ABORT_S = 5.0

_asked: list[int] = []


def install(grace: float = GRACE_S) -> None:
    """The stop handler on SIGINT and SIGTERM; call it before ``rclpy.init``, whose
    handlers then chain to it."""
    def on_signal(signum, frame) -> None:
        if not _asked:
            faulthandler.dump_traceback_later(grace, exit=True)
        _asked.append(signum)
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, on_signal)


def asked() -> bool:
    """Whether a stop signal came (then the context is, or is about to be, shut down)."""
    return bool(_asked)


def stopped() -> None:
    """The process stopped in time: the watchdog is disarmed."""
    if _asked:
        faulthandler.cancel_dump_traceback_later()


def wait_or_abort(process: subprocess.Popen, timeout: float) -> bool:
    """Wait up to ``timeout`` s for ``process``, already asked to stop; if it has not ended,
    SIGABRT (under PYTHONFAULTHANDLER its log then ends with every thread's stack), then
    SIGKILL after ABORT_S. Whether it ended in time."""
    try:
        process.wait(timeout)
        return True
    except subprocess.TimeoutExpired:
        process.send_signal(signal.SIGABRT)
    try:
        process.wait(ABORT_S)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
    return False
