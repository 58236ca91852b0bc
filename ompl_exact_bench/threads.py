"""Throughput of ``SegmentChecker.check_many`` / ``PathChecker.check_many`` on K threads.

The same batch is checked with 1 and with K threads (compiled core: each thread its own engine,
the world shared, the GIL released for the whole batch); each setting runs ``repeats`` times and
the fastest run counts. Throughput = segments (or paths) per second; the verdicts of every run
must equal those of the 1-thread run (an inequality raises).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

import ompl_exact as oe
from ompl_exact.errors import InvalidArgumentError

from .report import md_table

__all__ = ["ThreadRun", "measure", "format_report"]


@dataclass(frozen=True)
class ThreadRun:
    what: str            # "segments" or "paths"
    threads: int
    items: int
    seconds: float       # fastest of the repeats [s]

    @property
    def throughput(self) -> float:
        """Items per second."""
        return self.items / self.seconds


def _run(fn, repeats: int):
    best, verdicts = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
        verdicts = [(r.free, r.pair) for r in out]
    return best, verdicts


def measure(world, segments: Sequence[tuple[np.ndarray, np.ndarray]], threads: Sequence[int] = (1, 2),
            path_length: int = 5, clearance: float = 1e-3, repeats: int = 3) -> list[ThreadRun]:
    """Time the batch of segments, then the same configurations as paths of ``path_length`` vertices."""
    if repeats < 1 or not segments or any(k < 1 for k in threads):
        raise InvalidArgumentError("need repeats >= 1, at least one segment and thread counts >= 1")
    sc = oe.SegmentChecker(world, clearance, backend="compiled")
    pc = oe.PathChecker(world, clearance, backend="compiled")
    flat = [q for a, b in segments for q in (a, b)]
    paths = [flat[i:i + path_length] for i in range(0, len(flat), path_length)]
    out, reference = [], {}
    for what, items, fn in (("segments", segments, sc.check_many), ("paths", paths, pc.check_many)):
        for k in threads:
            seconds, verdicts = _run(lambda fn=fn, items=items, k=k: fn(items, threads=k), repeats)
            if reference.setdefault(what, verdicts) != verdicts:
                raise AssertionError(f"{what} on {k} threads: verdicts differ from the first run")
            out.append(ThreadRun(what, k, len(items), seconds))
    return out


def format_report(runs: Sequence[ThreadRun]) -> str:

    base = {r.what: r.throughput for r in runs if r.threads == 1}
    rows = [[r.what, r.threads, r.items, f"{r.seconds:.3f}", f"{r.throughput:.0f}",
             f"{r.throughput / base[r.what]:.2f}×" if r.what in base else "–"] for r in runs]
    return md_table(["batch", "threads", "items", "time [s]", "items/s", "vs 1 thread"], rows)
