"""The compiled core's speed levers, each switched off in turn, on the same segments in one run.

A *lever* is a setting of the core (``ompl_exact/_core/core.hpp``, ``Config``) that changes how
much work a proof takes, never what is proven: capsule bounds before coal, BVH fronts for large
static meshes, λ re-derived per sub-segment, the broad phases (bodies' boxes swept and pruned, for
segments grown by each body's λ; worlds of 64+ pairs), the probe depth. Levers that did not pay
were removed from the core; results/levers.md lists them with their figures. For every segment
the variants run interleaved (so a burst of load on the shared machine hits them alike) and each
time is the minimum of ``repeats`` runs (load only ever adds time).
Every variant must reach the default's verdict on every segment, or the run stops.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ompl_exact import _compiled
from ompl_exact.errors import InvalidArgumentError
from ompl_exact.settings import DEFAULT_PROBE_DEPTH, CheckerConfig, pair_settings

__all__ = ["VARIANTS", "LeverResult", "measure", "format_report"]

#: name -> (core options, probe depth): the default and each lever off.
VARIANTS: dict[str, tuple[dict, int]] = {
    "default": ({}, DEFAULT_PROBE_DEPTH),
    "no capsule bounds": ({"use_capsules": False}, DEFAULT_PROBE_DEPTH),
    "no BVH fronts": ({"use_fronts": False}, DEFAULT_PROBE_DEPTH),
    "no λ per sub-segment": ({"segment_lambda": False}, DEFAULT_PROBE_DEPTH),
    "no broad phases": ({"use_sweep": False}, DEFAULT_PROBE_DEPTH),  # acts from 64 pairs on
    "probe depth 0": ({}, 0),
    "probe depth 2": ({}, 2),
    "probe depth 4": ({}, 4),
}


@dataclass(frozen=True)
class LeverResult:
    """Per variant: times [s] (min over repeats) and coal queries per segment, and the verdicts."""

    free: np.ndarray
    times: dict[str, np.ndarray]
    queries: dict[str, np.ndarray]


def measure(world, segments: Sequence[tuple[np.ndarray, np.ndarray]], clearance: float = 1e-3,
            variants: Sequence[str] = tuple(VARIANTS), repeats: int = 3) -> LeverResult:
    """Time every variant on every segment (interleaved, min of ``repeats``)."""
    if not _compiled.available():
        raise InvalidArgumentError(f"the lever benchmark needs the compiled core: {_compiled.unavailable_reason()}")
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        raise InvalidArgumentError(f"unknown variants {unknown}; valid choices: {', '.join(VARIANTS)}")
    engines = {}
    for name in variants:
        options, depth = VARIANTS[name]
        config = CheckerConfig(clearance, probe_depth=depth)
        engines[name] = _compiled.CompiledEngine(world, pair_settings(world, config), config, 0, options)
    n = len(segments)
    times = {v: np.zeros(n) for v in variants}
    queries = {v: np.zeros(n, dtype=int) for v in variants}
    free = np.zeros(n, dtype=bool)
    for i, (qa, qb) in enumerate(segments):
        verdict = None
        for name in variants:
            best = np.inf
            for _ in range(repeats):
                t = time.perf_counter()
                r = engines[name].check_segment(qa, qb)
                best = min(best, time.perf_counter() - t)
            if verdict is None:
                verdict = r.free
            elif r.free != verdict:
                raise AssertionError(f"segment {i}: {name!r} says free={r.free}, the default free={verdict}")
            times[name][i] = best
            queries[name][i] = r.stats.pair_queries
        free[i] = verdict
    return LeverResult(free, times, queries)


def format_report(title: str, r: LeverResult) -> str:
    """Markdown: medians and means of free and colliding segments per variant, vs the default."""
    free, col = r.free, ~r.free
    base = r.times["default"]
    lines = [f"# Levers: {title}", "", f"{len(free)} segments ({int(free.sum())} free, {int(col.sum())} colliding); "
             "time per segment = min over repeats [ms]; \"× default\" = variant median / default median.", "",
             "| variant | free median | free mean | × default (free) | colliding median | × default (colliding) | "
             "coal queries / free segment (median) |", "|---|---|---|---|---|---|---|"]

    def med(x, m):
        return float(np.median(x[m])) if m.any() else float("nan")

    def cell(x: float, digits: int) -> str:  # no segments of that kind: a dash, not "nan"
        return "–" if math.isnan(x) else f"{x:.{digits}f}"

    for name, t in r.times.items():
        mean_free = 1e3 * float(np.mean(t[free])) if free.any() else float("nan")
        lines.append(f"| {name} | {cell(1e3 * med(t, free), 3)} | {cell(mean_free, 3)} | "
                     f"{cell(med(t, free) / med(base, free), 2)} | {cell(1e3 * med(t, col), 3)} | "
                     f"{cell(med(t, col) / med(base, col), 2)} | "
                     f"{int(np.median(r.queries[name][free])) if free.any() else '–'} |")
    return "\n".join(lines)
