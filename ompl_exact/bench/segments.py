"""Segment benchmark: the exact checker against OMPL's DiscreteMotionValidator on the same segments.

Everything is measured in one run on one segment set, so the ratios are comparable even on a
noisy shared machine:

1. ground truth: the exact checker with the smallest clearance (10 µm) decides each segment;
   every collision witness is verified with coal's exact distance;
2. the exact checker at the requested clearances (ms per segment, pair queries);
3. OMPL's own ``DiscreteMotionValidator`` (``si.checkMotion``) at a ladder of resolutions, with
   the fastest static checker a user would write in Python: one ``pin.computeCollisions`` call
   in C++ per state, stopping at the first collision;
4. the share of the exact checker's time spent inside Pinocchio and coal calls (a separate,
   instrumented run).

A discrete setting *misses* a segment when the ground truth has a verified collision and the
discrete validator accepts it. The "needed" resolution is the coarsest one of the ladder that
misses nothing on the set.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._kernel import PythonKernel
from ..checker import SegmentChecker
from ..distance import DEFAULT_BREAK_DISTANCE, MIN_MARGIN
from ..errors import InvalidArgumentError
from ..validator import array_to_state, make_setup

__all__ = ["SegmentSet", "random_segments", "MAX_DRAWS_PER_SEGMENT", "ground_truth", "time_exact", "time_discrete",
           "kernel_share", "SegmentBenchmark", "run", "format_report"]


@dataclass(frozen=True)
class SegmentSet:
    """Segments with free endpoints. ``kind`` says how they were drawn (for the report)."""

    starts: np.ndarray
    ends: np.ndarray
    kind: str

    def __len__(self) -> int:
        return len(self.starts)


#: Configurations drawn per requested segment before :func:`random_segments` gives up.
MAX_DRAWS_PER_SEGMENT = 1000


def random_segments(world, n: int, rng: np.random.Generator, *, endpoint_clearance: float = 1e-2,
                    scale: tuple[float, float] = (0.05, 1.0)) -> SegmentSet:
    """``n`` segments: ``qa`` uniform and free, ``qb = qa + u (q_rand − qa)`` free, ``u ~ U(scale)``.

    Endpoints keep ``endpoint_clearance`` [m] so that every checker setting accepts them.
    Shrinking towards ``qa`` mixes short (mostly free) and long (mostly colliding) segments.

    Raises:
        InvalidArgumentError: fewer than ``n`` segments after ``MAX_DRAWS_PER_SEGMENT × n`` draws
            (the clearance leaves (almost) no free configuration) — instead of looping forever.
    """
    a, b = [], []
    budget = MAX_DRAWS_PER_SEGMENT * max(1, n)
    while len(a) < n:
        budget -= 1
        if budget < 0:
            raise InvalidArgumentError(
                f"endpoint_clearance={endpoint_clearance!r} m: only {len(a)} of {n} segments with both ends "
                f"that far from collision in {MAX_DRAWS_PER_SEGMENT * max(1, n):,} draws; use a smaller clearance")
        qa = world.random_configuration(rng)
        if not world.is_valid(qa, endpoint_clearance):
            continue
        qb = qa + rng.uniform(*scale) * (world.random_configuration(rng) - qa)
        if world.is_valid(qb, endpoint_clearance):
            a.append(qa)
            b.append(qb)
    return SegmentSet(np.array(a), np.array(b), f"qa uniform, qb = qa + U{scale}·(q_rand − qa), "
                      f"endpoints ≥ {endpoint_clearance * 1e3:g} mm from collision")


def _progress(label: str, i: int, n: int, t0: float) -> None:
    if i == n or i % max(1, n // 20) == 0:
        sys.stderr.write(f"\r  {label}: {i}/{n} ({time.perf_counter() - t0:.0f} s)")
        if i == n:
            sys.stderr.write("\n")
        sys.stderr.flush()


def ground_truth(world, segments: SegmentSet, progress: bool = True) -> np.ndarray:
    """True where the segment collides (verified witness: exact distance ≤ 10 µm + GJK tol)."""
    judge = SegmentChecker(world, 0.0)
    out = np.zeros(len(segments), dtype=bool)
    t0 = time.perf_counter()
    for i, (qa, qb) in enumerate(zip(segments.starts, segments.ends)):
        r = judge.check(qa, qb)
        if not r.free:
            d = world.distance(r.q).distance
            if d > MIN_MARGIN + 1e-6:
                raise AssertionError(f"segment {i}: witness at distance {d} m is not a collision")
            out[i] = True
        if progress:
            _progress("ground truth", i + 1, len(segments), t0)
    return out


def time_exact(world, segments: SegmentSet, clearance: float, break_distance: float,
               progress: bool = True, backend: str = "auto") -> dict:
    """Per-segment wall time [s], verdicts and pair queries of the exact checker."""
    chk = SegmentChecker(world, clearance, break_distance=break_distance, backend=backend)
    times, free, queries = [], [], []
    t0 = time.perf_counter()
    for i, (qa, qb) in enumerate(zip(segments.starts, segments.ends)):
        t = time.perf_counter()
        r = chk.check(qa, qb)
        times.append(time.perf_counter() - t)
        free.append(r.free)
        queries.append(r.stats.pair_queries)
        if progress:
            _progress(f"exact δ={clearance:g}", i + 1, len(segments), t0)
    return {"times": np.array(times), "free": np.array(free), "queries": np.array(queries),
            "backend": chk.backend}


def time_discrete(world, segments: SegmentSet, resolution: float, clearance: float = 0.0,
                  progress: bool = True) -> dict:
    """Per-segment wall time [s] and verdicts of OMPL's DiscreteMotionValidator."""
    ss = make_setup(world, "discrete", resolution=resolution, clearance=clearance)
    si = ss.getSpaceInformation()
    si.setup()
    sa = [array_to_state(si, q) for q in segments.starts]
    sb = [array_to_state(si, q) for q in segments.ends]
    times, free = [], []
    t0 = time.perf_counter()
    for i, (a, b) in enumerate(zip(sa, sb)):
        t = time.perf_counter()
        ok = si.checkMotion(a, b)
        times.append(time.perf_counter() - t)
        free.append(bool(ok))
        if progress:
            _progress(f"discrete ε={resolution:g}", i + 1, len(segments), t0)
    # (No si.freeState: the bindings free allocated states with their Python objects.)
    return {"times": np.array(times), "free": np.array(free)}


class _TimedKernel(PythonKernel):
    """PythonKernel that accumulates the time spent inside Pinocchio and coal calls."""

    def __init__(self, *args):
        super().__init__(*args)
        self.inside = 0.0
        self._pin_collide = self._timed(self._pin_collide)
        self._pin_collide_all = self._timed(self._pin_collide_all)
        self._fk = self._timed(self._fk)
        self._placements = self._timed(self._placements)
        self._pair_data = [(via, a, b, None if f is None else self._timed(f), req, res, m, tol)
                           for via, a, b, f, req, res, m, tol in self._pair_data]

    def _timed(self, f: Callable) -> Callable:
        def call(*args):
            t = time.perf_counter()
            try:
                return f(*args)
            finally:
                self.inside += time.perf_counter() - t
        return call

    def _transform(self, point, body):
        import coal
        if self._fk_point is not point:
            self._place(point)
        t = time.perf_counter()
        tf = coal.Transform3s(self.geometry_data.oMg[body])
        self.inside += time.perf_counter() - t
        point.tfs[body] = tf
        return tf


def kernel_share(world, segments: SegmentSet, clearance: float, break_distance: float) -> float:
    """Fraction of the Python checker's wall time spent inside Pinocchio/coal calls."""
    chk = SegmentChecker(world, clearance, break_distance=break_distance, backend="python")
    eng = chk._engine
    eng.kernel = _TimedKernel(world, np.array(eng.kernel.margins), break_distance)
    t0 = time.perf_counter()
    for qa, qb in zip(segments.starts, segments.ends):
        chk.check(qa, qb)
    total = time.perf_counter() - t0
    return eng.kernel.inside / total if total > 0 else 0.0


@dataclass
class SegmentBenchmark:
    """All measurements of one run (times in seconds)."""

    world_label: str
    segments: SegmentSet
    colliding: np.ndarray
    exact: dict[float, dict] = field(default_factory=dict)
    discrete: dict[float, dict] = field(default_factory=dict)
    kernel_share: dict[float, float] = field(default_factory=dict)
    break_distance: float = 0.0


def run(world, world_label: str, segments: SegmentSet, clearances: Sequence[float],
        resolutions: Sequence[float], break_distance: float, progress: bool = True,
        backends: Sequence[str] = ("python", "native")) -> SegmentBenchmark:
    """Measure everything on ``segments`` (see the module docstring).

    Each backend of ``backends`` that is available is timed (the compiled one is skipped when it
    does not build here).
    """
    from .. import native

    bench = SegmentBenchmark(world_label, segments, ground_truth(world, segments, progress),
                             break_distance=break_distance)
    for c in clearances:
        for backend in backends:
            if backend == "native" and not native.available():
                continue
            bench.exact[(c, backend)] = time_exact(world, segments, c, break_distance, progress, backend)
        bench.kernel_share[c] = kernel_share(world, segments, c, break_distance)
    for r in sorted(resolutions, reverse=True):
        bench.discrete[r] = time_discrete(world, segments, r, 0.0, progress)
    return bench


def _ms(x: np.ndarray) -> str:
    if len(x) == 0:
        return "    –    "
    return f"{1e3 * np.median(x):8.3f} / {1e3 * np.percentile(x, 95):8.3f}"


def format_report(b: SegmentBenchmark) -> str:
    """Markdown report with medians, p95, misses and ratios."""
    col = b.colliding
    free = ~col
    lines = [f"# Segment benchmark: {b.world_label}", "",
             f"{len(b.segments)} segments ({b.segments.kind}); ground truth: {int(free.sum())} free, "
             f"{int(col.sum())} colliding (witnesses verified by exact distance). "
             f"Break distance {b.break_distance:g} m.", "",
             "| checker | free ms (median / p95) | colliding ms (median / p95) | missed collisions | "
             "pair queries / segment (median) |",
             "|---|---|---|---|---|"]
    for (c, backend), e in b.exact.items():
        wrong = int(np.sum(e["free"] & col))
        lines.append(f"| exact δ={c:g} m ({backend}) | {_ms(e['times'][free])} | {_ms(e['times'][col])} | {wrong} | "
                     f"{int(np.median(e['queries']))} |")
    needed = None
    for r, d in sorted(b.discrete.items(), reverse=True):
        missed = int(np.sum(d["free"] & col))
        if missed == 0 and needed is None:
            needed = r
        lines.append(f"| discrete ε={r:g} | {_ms(d['times'][free])} | {_ms(d['times'][col])} | {missed} | – |")
    lines.append("")
    for c, share in b.kernel_share.items():
        lines.append(f"- exact δ={c:g}, Python backend: {100 * share:.0f}% of the time inside Pinocchio/coal "
                     "calls (instrumented run), the rest is Python bookkeeping.")
    if needed is None:
        lines.append("- every discrete resolution on the ladder misses collisions: extend the ladder.")
    else:
        d = b.discrete[needed]
        lines.append(f"- coarsest discrete resolution missing no collision on this set: ε = {needed:g}.")
        for (c, backend), e in b.exact.items():
            if free.any():
                ratio = np.median(d["times"][free]) / np.median(e["times"][free])
                lines.append(f"- free segments: exact δ={c:g} ({backend}) is {ratio:.2f}× faster than discrete "
                             f"ε={needed:g} (ratio of medians).")
    if 0.01 in b.discrete and col.any():
        d = b.discrete[0.01]
        for (c, backend), e in b.exact.items():
            ratio = np.median(d["times"][col]) / np.median(e["times"][col])
            lines.append(f"- colliding segments: exact δ={c:g} ({backend}) takes {1 / ratio:.2f}× the time of "
                         "discrete ε=0.01 (OMPL default), ratio of medians.")
    return "\n".join(lines)


def cage_world(robot: str = "ur5", wire_radius: float = 0.003, spacing: float = 0.2):
    """``robot`` at the origin inside a box cage of thin wires (one merged BVH), paper Fig. 6."""
    from scenes import meshes  # the procedural obstacle meshes live with the scenes

    from ..geometry import mesh
    from ..world import CollisionWorld

    world = CollisionWorld.from_robot(robot)
    cage = meshes.cage(wire_radius=wire_radius, spacing=spacing)
    world.add_obstacle("cage", mesh(cage.vertices, cage.triangles))
    return world
