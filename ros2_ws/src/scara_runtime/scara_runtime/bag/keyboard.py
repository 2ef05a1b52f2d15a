"""The player's keyboard controls, as ``ros2 bag play`` has them: space pauses and resumes,
→ plays the next message (while paused), ↑ and ↓ change the rate by 10 %.

Only when standard input is a terminal: it is put in cbreak mode (keys come one by
one, unechoed; Ctrl-C still signals) and restored by ``close()``, also when the
player stops on a signal. A thread reads the keys and hands each command to
``on_command`` ('toggle', 'next', 'faster', 'slower'); the player applies them
between its ticks.
"""
from __future__ import annotations

import os
import select
import sys
import termios
import threading
import tty
from typing import Callable

#: Key sequences (cbreak mode: the arrows come as ESC [ A..D).
KEYS = {b' ': 'toggle', b'\x1b[C': 'next', b'\x1b[A': 'faster', b'\x1b[B': 'slower'}
HELP = 'keys: space pause/resume, right arrow next message, up/down rate +/-10 %'


class Keyboard:
    """Reads commands from ``fd`` (a terminal) until closed."""

    def __init__(self, on_command: Callable[[str], None], fd: int | None = None) -> None:
        self.fd = sys.stdin.fileno() if fd is None else fd
        self.on_command = on_command
        self.saved = termios.tcgetattr(self.fd)
        tty.setcbreak(self.fd)
        self.closing = False
        self.thread = threading.Thread(target=self._read, name='keyboard', daemon=True)
        self.thread.start()

    @staticmethod
    def wanted(disabled: bool, fd: int | None = None) -> bool:
        fd = sys.stdin.fileno() if fd is None else fd
        try:
            return not disabled and os.isatty(fd)
        except (OSError, ValueError):
            return False

    def _read(self) -> None:
        pending = b''
        while not self.closing:
            ready, _, _ = select.select([self.fd], [], [], 0.1)
            if not ready:
                continue
            try:
                chunk = os.read(self.fd, 16)
            except OSError:
                return
            if not chunk:
                return
            pending += chunk
            while pending:
                for keys, command in KEYS.items():
                    if pending.startswith(keys):
                        self.on_command(command)
                        pending = pending[len(keys):]
                        break
                else:
                    if pending.startswith(b'\x1b') and len(pending) < 3:
                        break  # the rest of an arrow is coming
                    pending = pending[1:]  # a key with no meaning here

    def close(self) -> None:
        self.closing = True
        try:
            termios.tcsetattr(self.fd, termios.TCSADRAIN, self.saved)
        except termios.error:
            pass
