"""runtime.stop_signals: SIGINT and SIGTERM note a stop and raise nothing; a shutdown
that hangs past the grace prints every thread's stack and exits 1 (each case in a child
Python process of its own, since signal handlers are per process)."""
from __future__ import annotations

import subprocess
import sys
import time

import pytest

CHILD = """
import os, signal, sys, threading, time
from scara_runtime import stop_signals
stop_signals.install(grace={grace})
lock = threading.Lock()
with lock:  # a KeyboardInterrupt here would leave what the lock guards half done
    os.kill(os.getpid(), signal.{signal})
    time.sleep(0.2)
    print('asked', stop_signals.asked(), flush=True)
{after}
"""


def child(signal_name: str, grace: float, after: str):
    """The child's run (CompletedProcess) and how long it took (s)."""
    begun = time.monotonic()
    code = CHILD.format(grace=grace, signal=signal_name, after=after)
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60)
    return done, time.monotonic() - begun


@pytest.mark.parametrize('signal_name', ['SIGINT', 'SIGTERM'])
def test_a_stop_signal_is_noted_and_raises_nothing(signal_name):
    # Python's default SIGINT handler would raise KeyboardInterrupt inside the with-block
    # (exit code 1 or -2) and SIGTERM's default would kill the child (-15) before the print
    done, _ = child(signal_name, 30.0, "stop_signals.stopped(); print('clean', flush=True)")
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ['asked', 'True', 'clean']
    assert 'KeyboardInterrupt' not in done.stderr


def test_a_stop_that_hangs_is_ended_with_every_threads_stack():
    after = ("threading.Thread(target=time.sleep, args=(60,), name='stuck', daemon=True)"
             ".start()\ntime.sleep(60)")
    done, took = child('SIGTERM', 1.0, after)
    assert done.returncode == 1  # faulthandler's exit once the grace is over
    assert took < 30  # not the 60 s the child would have slept
    assert done.stderr.count('Thread 0x') == 2, done.stderr  # the main thread and 'stuck'
    assert 'File "<string>"' in done.stderr  # where the main thread hung


def test_a_child_that_does_not_stop_is_aborted_with_its_stacks_then_waited_for():
    # the launcher's and the tests' stop of a child: SIGTERM ignored here, so after the
    # timeout SIGABRT, which faulthandler answers with the stack before the default abort
    import os
    import signal

    from scara_runtime.stop_signals import wait_or_abort
    code = ("import signal, sys, time\nsignal.signal(signal.SIGTERM, signal.SIG_IGN)\n"
            "print('ready', flush=True)\ntime.sleep(60)")
    child = subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True,
                             env={**os.environ, 'PYTHONFAULTHANDLER': '1'})
    assert child.stdout.readline() == 'ready\n'
    child.send_signal(signal.SIGTERM)
    begun = time.monotonic()
    assert not wait_or_abort(child, 0.5)
    assert time.monotonic() - begun < 30
    assert child.returncode == -signal.SIGABRT
    assert 'Fatal Python error: Aborted' in child.stderr.read()
    # one that stops in time: True, nothing sent after
    quick = subprocess.Popen([sys.executable, '-c', 'pass'])
    assert wait_or_abort(quick, 30.0) and quick.returncode == 0
