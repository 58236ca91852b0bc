"""Table 5's paths judged independently of the certificate.

Each run of the ``smoothing`` experiment (:mod:`ompl_exact_bench.smoothing`) is regenerated from its seeds
with the experiment's own code (:func:`ompl_exact_bench.smoothing.walk_and_smooth`: the same walk and the
same shortcuts, segment for segment), and its smoothed path — and, on request, its walk path — is
handed to :class:`ompl_exact.judge.Judge`: the world's pairs, coal's exact distances,
conservative advancement with its own motion bound, ``spacing`` [m] near contact; nothing of the
certificate. *Contact* means some sample had exact distance 0 or less; the closest approach is
reported too (below δ is allowed between the configurations the checker evaluated, with the
default non-strict clearance).

The judge costs far more than the check (lattice-9: ~4 s per segment with 16,299 pairs), so a
path can be judged in slices of segments (``segments``) by several processes.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ompl_exact.errors import InvalidArgumentError

__all__ = ["JudgedRun", "judge_table5", "markdown", "DEFAULT_SPACING"]

#: The judge's spacing near contact [m] for Table 5's paths: a contact it misses would have to
#: cut less than this deep between two samples.
DEFAULT_SPACING = 2.5e-4


@dataclass(frozen=True)
class JudgedRun:
    """One run's path and the judge's verdict on it.

    Attributes:
        scene, run: the run (``run`` = the experiment's item index).
        path: ``"walk"`` or ``"smoothed"``.
        walk_segments: segments the walk tested; ``reached``: it reached its goal.
        sigma: length after smoothing / before.
        segments: ``(lo, hi)``: the path segments judged (all unless sliced), of ``total`` segments.
        contact: the judge found a sample at exact distance <= 0.
        min_distance: smallest exact distance sampled [m]; ``pair``: the pair at that sample.
        samples: exact-distance evaluations; ``judge_s``: the judge's wall time [s].
    """

    scene: str
    run: int
    path: str
    walk_segments: int
    reached: bool
    sigma: float
    segments: tuple[int, int]
    total: int
    contact: bool
    min_distance: float
    pair: tuple[str, str] | None
    samples: int
    judge_s: float


def judge_table5(scene: str, runs: int = 1, *, walks: bool = False, params: Mapping | None = None,
                 segments: tuple[int, int] | None = None, spacing: float = DEFAULT_SPACING, seed: int = 0,
                 progress: Callable[[str], None] | None = None) -> list[JudgedRun]:
    """Regenerate runs ``0 .. runs-1`` of Table 5 on ``scene`` and judge their paths.

    Args:
        scene: a linkage scene of the experiment (``tori``, ``lattice``, ``lattice-9``).
        runs: how many runs (the experiment's items 0..runs-1).
        walks: judge the walk paths too (before the smoothed ones).
        params: experiment parameters overriding the defaults (e.g. ``{"vertex_shortcuts": 0}``).
        segments: judge only path segments ``[lo, hi)`` (clipped to the path).
        spacing: the judge's spacing near contact [m].
        seed: the experiment's base seed (Table 5's runs: 0).
        progress: called with one line per judged path.

    Raises:
        UnknownNameError, InvalidArgumentError: a scene, parameter or value the experiment
            rejects, ``runs < 1`` or a bad slice.
    """
    from ompl_exact import Judge  # noqa: PLC0415

    from .experiments import load_scene, make_context  # noqa: PLC0415
    from .smoothing import walk_and_smooth  # noqa: PLC0415

    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise InvalidArgumentError(f"runs must be an integer >= 1, got {runs!r}")
    if segments is not None:
        lo, hi = segments
        if not (isinstance(lo, int) and isinstance(hi, int) and 0 <= lo < hi):
            raise InvalidArgumentError(f"segments must be (lo, hi) with 0 <= lo < hi, got {segments!r}")
    ctx = make_context("smoothing", scenes=[scene], n=runs, seed=seed, params=dict(params or {}))
    judge = Judge(load_scene(scene).world, spacing)
    out = []
    for i in range(runs):
        walk, sm, _ = walk_and_smooth(scene, ctx.params, ctx.seed, i)
        paths = ([("walk", walk.path)] if walks else []) + [("smoothed", sm.path)]
        for label, path in paths:
            q = np.asarray(path, dtype=float)
            total = len(q) - 1
            lo, hi = (0, total) if segments is None else (min(segments[0], total), min(segments[1], total))
            t0 = time.perf_counter()
            contact, closest, pair, samples = False, float("inf"), None, 0
            for k in range(lo, hi):
                r = judge.check(q[k], q[k + 1])
                samples += r.samples
                contact = contact or r.collides
                if r.min_distance < closest:
                    closest, pair = r.min_distance, r.pair
            run = JudgedRun(scene, i, label, walk.segments, bool(walk.reached), float(sm.ratio), (lo, hi), total,
                            contact, closest, pair, samples, time.perf_counter() - t0)
            out.append(run)
            if progress:
                progress(f"{scene} run {i} {label}: segments [{lo}, {hi}) of {total}: "
                         f"{'CONTACT' if contact else 'no contact'}; closest {1e3 * closest:.3f} mm {pair}; "
                         f"{samples} samples; {run.judge_s:.1f} s")
    return out


def markdown(runs: list[JudgedRun], spacing: float = DEFAULT_SPACING) -> str:
    """The judged runs as a Markdown table."""
    lines = [f"`ompl_exact.judge.Judge` (the world's pairs, coal's exact distances, spacing {1e3 * spacing:g} mm "
             "near contact) on Table 5's paths, regenerated from the experiment's seeds. \"contact\" = some "
             "sample at exact distance ≤ 0.", "",
             "| scene | run | path | walk segments | σ | segments judged | contact (judge) | closest mm | pair "
             "| judge s |",
             "|:--|--:|:--|--:|--:|:--|:--|--:|:--|--:|"]
    for r in runs:
        lines.append(f"| {r.scene} | {r.run} | {r.path} | {r.walk_segments:,} | {100 * r.sigma:.2f} % | "
                     f"[{r.segments[0]}, {r.segments[1]}) of {r.total} | {'yes' if r.contact else 'no'} | "
                     f"{1e3 * r.min_distance:.3f} | {' / '.join(r.pair) if r.pair else '–'} | {r.judge_s:.1f} |")
    return "\n".join(lines) + "\n"
