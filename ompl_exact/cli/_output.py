"""What the subcommands share: progress lines on stderr and checked output files.

Output paths are checked before any work (a typo in ``--out`` should not cost a planning run) and a
failed write is an :class:`~ompl_exact.errors.InvalidArgumentError` naming the option, so it ends
as every bad input does: one error line, exit code 2.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from ompl_exact.errors import InvalidArgumentError

__all__ = ["Progress", "ProgressLines", "check_writable", "write_text"]


class Progress:
    """``progress(done, total)`` callback of certify/verify: at most one stderr line every
    ``interval`` seconds [s], and only for paths of 20 segments or more."""

    def __init__(self, quiet: bool, what: str, interval: float = 1.0):
        self.quiet, self.what, self.interval, self.last = quiet, what, interval, time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if not self.quiet and (now - self.last >= self.interval or done == total) and total >= 20:
            print(f"{self.what}: {done}/{total} segments", file=sys.stderr, flush=True)
            self.last = now


class ProgressLines:
    """Text progress lines on stderr, each prefixed with the seconds since ``t0``."""

    def __init__(self, quiet: bool, t0: float):
        self.quiet, self.t0 = quiet, t0

    def __call__(self, text: str) -> None:
        if not self.quiet:
            print(f"[{time.perf_counter() - self.t0:7.1f} s] {text}", file=sys.stderr, flush=True)


def check_writable(option: str, path: str | None) -> None:
    """Raise InvalidArgumentError unless ``path`` (the value of ``option``) can be written as a file."""
    if path is None:
        return
    p = Path(path)
    if p.is_dir():
        raise InvalidArgumentError(f"{option} {path!r} is a directory, expected a file path")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InvalidArgumentError(f"{option} {path!r}: directory {str(parent)!r} does not exist")
    if (p.exists() and not os.access(p, os.W_OK)) or not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidArgumentError(f"{option} {path!r} is not writable")


def write_text(option: str, path: str, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path``; a failure is an InvalidArgumentError naming ``option``."""
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InvalidArgumentError(f"{option} {path!r}: cannot write: {exc.strerror or exc}") from None
