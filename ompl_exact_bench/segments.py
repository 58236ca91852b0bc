"""Segment benchmark: the exact checker against OMPL's DiscreteMotionValidator on the same segments.

Everything is measured in one run on one segment set, so the ratios are comparable even on a
noisy shared machine:

1. ground truth: the exact checker with the smallest clearance (10 µm) decides each segment;
   every collision witness is verified with coal's exact distance;
2. the exact checker at the requested clearances (ms per segment, pair queries);
3. OMPL's own ``DiscreteMotionValidator`` (``si.checkMotion``) at a ladder of resolutions, with
   the fastest static check we know: ompl-exact's compiled one (capsules, then coal; one C++ call
   per state, stopping at the first collision) — or, with ``static="pinocchio"``, the one a user
   would write in Python: one ``pin.computeCollisions`` call per state.

A discrete setting *misses* a segment when the ground truth has a verified collision and the
discrete validator accepts it. The "needed" resolution is the coarsest one of the ladder that
misses nothing on the set.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ompl_exact.checker import SegmentChecker
from ompl_exact.distance import MIN_MARGIN
from ompl_exact.errors import InvalidArgumentError
from ompl_exact.geometry import mesh
from ompl_exact.validator import array_to_state, make_setup
from ompl_exact.world import CollisionWorld, StaticChecker
from scenes import meshes  # the procedural obstacle meshes live with the scenes

from .report import progress as show_progress

__all__ = ["SegmentSet", "random_segments", "walk_segments", "MAX_DRAWS_PER_SEGMENT", "ground_truth", "time_exact",
           "time_discrete", "SegmentBenchmark", "run", "format_report", "STATIC_CHECKS"]

#: Static checks the discrete validator can use (see the module docstring).
STATIC_CHECKS = ("compiled", "pinocchio")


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


def walk_segments(world, start: np.ndarray, n: int, rng: np.random.Generator, *, step: float = 0.2,
                  endpoint_clearance: float = 1e-3) -> SegmentSet:
    """``n`` segments of a random walk from ``start`` that moves one joint per step by
    ``U(−step, step)`` [rad or m] (clipped to the limits), as the paper's Table 5 walk does; steps
    whose end is not ``endpoint_clearance`` [m] free are redrawn (cluttered worlds where uniform
    configurations always collide: car-body, lattice-9).

    Raises:
        InvalidArgumentError: ``start`` is not that free, or ``MAX_DRAWS_PER_SEGMENT × n`` draws
            gave fewer than ``n`` segments.
    """
    q = np.asarray(start, dtype=float)
    if not world.is_valid(q, endpoint_clearance):
        raise InvalidArgumentError(f"the walk's start is not {endpoint_clearance} m from collision")
    a, b = [], []
    budget = MAX_DRAWS_PER_SEGMENT * max(1, n)
    while len(a) < n:
        budget -= 1
        if budget < 0:
            raise InvalidArgumentError(f"only {len(a)} of {n} walk steps found free in "
                                       f"{MAX_DRAWS_PER_SEGMENT * n:,} draws")
        nxt = q.copy()
        j = int(rng.integers(world.nq))
        nxt[j] = np.clip(nxt[j] + rng.uniform(-step, step), world.lower[j], world.upper[j])
        if world.is_valid(nxt, endpoint_clearance):
            a.append(q)
            b.append(nxt)
            q = nxt
    return SegmentSet(np.array(a), np.array(b), f"random walk from the scene's start, one joint per step "
                      f"± U(0, {step:g}), endpoints ≥ {endpoint_clearance * 1e3:g} mm from collision")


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
            show_progress("ground truth", i + 1, len(segments), t0)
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
            show_progress(f"exact δ={clearance:g}", i + 1, len(segments), t0)
    return {"times": np.array(times), "free": np.array(free), "queries": np.array(queries),
            "backend": chk.backend}


def time_discrete(world, segments: SegmentSet, resolution: float, clearance: float = 0.0,
                  progress: bool = True, static: str = "compiled") -> dict:
    """Per-segment wall time [s] and verdicts of OMPL's DiscreteMotionValidator."""
    if static not in STATIC_CHECKS:
        raise InvalidArgumentError(f"static must be one of {', '.join(STATIC_CHECKS)}, got {static!r}")
    ss = make_setup(world, "discrete", resolution=resolution, clearance=clearance)
    if static == "pinocchio":

        test, n = StaticChecker(world, clearance, backend="python"), world.nq
        ss.setStateValidityChecker(lambda state: test(np.array(state[0:n], dtype=float)))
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
            show_progress(f"discrete ε={resolution:g}", i + 1, len(segments), t0)
    # (No si.freeState: the bindings free allocated states with their Python objects.)
    return {"times": np.array(times), "free": np.array(free)}


@dataclass
class SegmentBenchmark:
    """All measurements of one run (times in seconds)."""

    world_label: str
    segments: SegmentSet
    colliding: np.ndarray
    exact: dict[tuple[float, str], dict] = field(default_factory=dict)
    discrete: dict[tuple[float, str], dict] = field(default_factory=dict)
    break_distance: float = 0.0


def run(world, world_label: str, segments: SegmentSet, clearances: Sequence[float],
        resolutions: Sequence[float], break_distance: float, progress: bool = True,
        backends: Sequence[str] = ("compiled", "python"), statics: Sequence[str] = STATIC_CHECKS) -> SegmentBenchmark:
    """Measure everything on ``segments`` (see the module docstring), all in this one run."""
    bench = SegmentBenchmark(world_label, segments, ground_truth(world, segments, progress),
                             break_distance=break_distance)
    for c in clearances:
        for backend in backends:
            bench.exact[(c, backend)] = time_exact(world, segments, c, break_distance, progress, backend)
    for r in sorted(resolutions, reverse=True):
        for static in statics:
            bench.discrete[(r, static)] = time_discrete(world, segments, r, 0.0, progress, static)
    return bench


def _stat(x: np.ndarray, f) -> float:
    return float(f(x)) if len(x) else float("nan")


def _ms(x: np.ndarray) -> str:
    if len(x) == 0:
        return "    –    "
    return f"{1e3 * np.median(x):8.3f} / {1e3 * np.percentile(x, 95):8.3f}"


def format_report(b: SegmentBenchmark) -> str:
    """Markdown report: medians and means, misses, and ratios measured in this one run."""
    col = b.colliding
    free = ~col
    lines = [f"# Segment benchmark: {b.world_label}", "",
             f"{len(b.segments)} segments ({b.segments.kind}); ground truth: {int(free.sum())} free, "
             f"{int(col.sum())} colliding (every witness verified by coal's exact distance). "
             f"Break distance {b.break_distance:g} m. Times per segment [ms].", "",
             "| checker | free median | free mean | colliding median | colliding mean | missed collisions | "
             "coal queries / free segment (median) |",
             "|---|---|---|---|---|---|---|"]

    def row(label, e, queries):
        t = e["times"]
        wrong = int(np.sum(e["free"] & col))
        lines.append(f"| {label} | {_stat(1e3 * t[free], np.median):.3f} | {_stat(1e3 * t[free], np.mean):.3f} | "
                     f"{_stat(1e3 * t[col], np.median):.3f} | {_stat(1e3 * t[col], np.mean):.3f} | {wrong} "
                     f"| {queries} |")

    for (c, backend), e in b.exact.items():
        row(f"exact δ={c:g} m ({backend})", e, int(np.median(e["queries"][free])) if free.any() else "–")
    needed: dict[str, float] = {}
    for (r, static), d in sorted(b.discrete.items(), key=lambda x: (x[0][1], -x[0][0])):
        if int(np.sum(d["free"] & col)) == 0 and static not in needed:
            needed[static] = r
        row(f"discrete ε={r:g} ({static} static check)", d, "–")
    lines.append("")
    for static in sorted({s for _, s in b.discrete}):
        if static not in needed:
            lines.append(f"- {static} static check: every discrete resolution on the ladder misses collisions.")
            continue
        r = needed[static]
        d = b.discrete[(r, static)]
        lines.append(f"- coarsest discrete resolution missing no collision on this set ({static} static check): "
                     f"ε = {r:g}.")
        for (c, backend), e in b.exact.items():
            if free.any():
                med = np.median(d["times"][free]) / np.median(e["times"][free])
                mean = np.mean(d["times"][free]) / np.mean(e["times"][free])
                lines.append(f"  - free segments: exact δ={c:g} ({backend}) is {med:.2f}× faster (medians), "
                             f"{mean:.2f}× (means) than discrete ε={r:g}.")
    for static in sorted({s for _, s in b.discrete}):
        if (0.01, static) in b.discrete and col.any():
            d = b.discrete[(0.01, static)]
            for (c, backend), e in b.exact.items():
                med = np.median(e["times"][col]) / np.median(d["times"][col])
                lines.append(f"- colliding segments: exact δ={c:g} ({backend}) takes {med:.2f}× the median time of "
                             f"discrete ε=0.01 (OMPL's default, {static} static check).")
    return "\n".join(lines)


def cage_world(robot: str = "ur5", wire_radius: float = 0.003, spacing: float = 0.2):
    """``robot`` at the origin inside a box cage of thin wires (one merged BVH), paper Fig. 6."""

    world = CollisionWorld.from_robot(robot)
    cage = meshes.cage(wire_radius=wire_radius, spacing=spacing)
    world.add_obstacle("cage", mesh(cage.vertices, cage.triangles))
    return world
