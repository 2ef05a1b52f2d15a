"""Command lines of the suite's executables and scripts: a bad argument is one line.

argparse prints its usage and then the error, two lines or more; the suite's
programs say what is wrong in one line on stderr and exit 2 (``--help`` still
prints the whole usage).
"""
from __future__ import annotations

import argparse
import re


class ArgumentParser(argparse.ArgumentParser):
    """argparse.ArgumentParser whose errors are one line: ``PROG: MESSAGE (PROG --help)``."""

    def error(self, message: str):
        self.exit(2, f'{self.prog}: {message} (see {self.prog} --help)\n')


def check_patterns(parser: argparse.ArgumentParser, *patterns: str | None) -> None:
    """Each regular expression given compiles, or the parser's one-line error says why."""
    for pattern in patterns:
        if pattern is not None:
            try:
                re.compile(pattern)
            except re.error as error:
                parser.error(f'regex {pattern!r}: {error}')
