"""A small disk of the test's own, to fill: a tmpfs mounted for it (mounting needs root,
as CI has; the tests that use it are skipped without, saying why)."""
from __future__ import annotations

import contextlib
import pathlib
import subprocess


@contextlib.contextmanager
def tmpfs(path: pathlib.Path, options: str = 'size=1m'):
    """``path`` as a tmpfs with mount ``options`` (its size: 1 MB), unmounted after."""
    path.mkdir(parents=True, exist_ok=True)
    subprocess.run(['mount', '-t', 'tmpfs', '-o', options, 'tmpfs', str(path)], check=True)
    try:
        yield path
    finally:
        subprocess.run(['umount', '-l', str(path)], check=True)
