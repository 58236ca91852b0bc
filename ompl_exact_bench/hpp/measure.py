"""The timed runs of both checkers on the same segments, and the judge of their disagreements."""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import ompl_exact as oe
from ompl_exact.errors import InvalidArgumentError

from ..report import progress as show_progress
from ..segments import SegmentSet, random_segments
from .common import DEFAULT_CLEARANCES, DEFAULT_VALIDATORS, JUDGE_SPACING, WARMUP_SEGMENTS
from .job import check_hpp_world, check_validators, describe_world, run_hpp
from .venv import HppVenv, load_scene


@dataclass
class CheckerRun:
    """One checker on every segment.

    Attributes:
        label: e.g. ``"ours δ=0"``, ``"HPP Dichotomy(0)"``.
        free: verdict per segment (True = accepted as collision-free).
        times: wall time per segment [s] (the deciding call only).
        witness_s: segment parameter in [0, 1] of the colliding sample (NaN when free).
        exact: whether a free verdict is a proof (False for Progressive).
        queries: coal pair queries per segment (ours only).
    """

    label: str
    free: np.ndarray
    times: np.ndarray
    witness_s: np.ndarray
    exact: bool = True
    queries: np.ndarray | None = None


@dataclass
class Disagreement:
    """A segment where an HPP verdict differs from ours at δ = 0, as the judge saw it.

    Attributes:
        index: segment index.
        verdicts: checker label → free?
        judge_collides: the independent judge found contact (exact distance ≤ 0).
        judge_min_distance: smallest exact distance the judge sampled [m].
        witness_distance: checker label → exact distance at its colliding sample [m].
    """

    index: int
    verdicts: dict[str, bool]
    judge_collides: bool
    judge_min_distance: float
    witness_distance: dict[str, float] = field(default_factory=dict)

    @property
    def collides(self) -> bool:
        """Ground truth: the judge found contact, or some checker's witness is in contact."""
        return self.judge_collides or any(d <= 0.0 for d in self.witness_distance.values())


@dataclass
class SceneComparison:
    """Everything measured on one scene (times in [s])."""

    scene: str
    label: str
    seed: int
    segments: SegmentSet
    runs: list[CheckerRun]
    reference: str
    ours_pairs: int
    hpp_default_pairs: int
    hpp_pairs: int
    hpp_extra_pairs: list[tuple[str, str]]
    placement_error: tuple[float, float]
    obstacle_triangles: dict[str, int]
    disagreements: list[Disagreement]
    hpp_groups: int = 0
    placement_checks: int = 0
    hpp_info: dict = field(default_factory=dict)

    def run(self, label: str) -> CheckerRun:
        for r in self.runs:
            if r.label == label:
                return r
        raise InvalidArgumentError(f"no checker {label!r}; valid choices: {', '.join(r.label for r in self.runs)}")

    @property
    def colliding(self) -> np.ndarray:
        """Our δ = 0 verdict: True where the segment was rejected."""
        return ~self.run(self.reference).free


def joint_pair_groups(world) -> int:
    """How many interval validators HPP builds for the world's pairs: one per pair of joints
    (obstacles and base links share the universe joint 0)."""
    joint = {b.name: b.joint for b in world.bodies}
    return len({frozenset((joint[a], joint[b])) for a, b in world.pairs})


def our_label(clearance: float) -> str:
    return f"ours δ={clearance:g}"


def hpp_label(kind: str, tolerance: float) -> str:
    return f"HPP {kind.capitalize()}({tolerance:g})"


def time_ours(world, segments: SegmentSet, clearance: float, repeat: int = 1, warmup: int = WARMUP_SEGMENTS,
              progress: bool = True) -> CheckerRun:
    """Our compiled checker at ``clearance`` [m] on every segment (see the module docstring)."""

    sc = oe.SegmentChecker(world, clearance, backend="compiled")
    for qa, qb in zip(segments.starts[:warmup], segments.ends[:warmup]):
        sc.check(qa, qb)
    n = len(segments)
    free, times, queries, witness = np.zeros(n, bool), np.zeros(n), np.zeros(n, int), np.full(n, np.nan)
    t0 = time.perf_counter()
    for i, (qa, qb) in enumerate(zip(segments.starts, segments.ends)):
        best = math.inf
        for _ in range(repeat):
            t = time.perf_counter()
            r = sc.check(qa, qb)
            best = min(best, time.perf_counter() - t)
        free[i], times[i], queries[i] = r.free, best, r.stats.pair_queries
        if not r.free:
            witness[i] = r.t
        if progress:
            show_progress(our_label(clearance), i + 1, n, t0)
    return CheckerRun(our_label(clearance), free, times, witness, True, queries)


def judge_disagreements(world, segments: SegmentSet, runs: Sequence[CheckerRun], reference: str,
                        indices: Iterable[int], spacing: float = JUDGE_SPACING,
                        progress: bool = True) -> list[Disagreement]:
    """Judge the segments ``indices`` independently, and measure every checker's witness there."""

    judge = oe.Judge(world, spacing=spacing)
    out = []
    indices = list(indices)
    t0 = time.perf_counter()
    for k, i in enumerate(indices):
        qa, qb = segments.starts[i], segments.ends[i]
        j = judge.check(qa, qb)
        wd = {}
        for r in runs:
            if not r.free[i] and math.isfinite(r.witness_s[i]):
                s = float(np.clip(r.witness_s[i], 0.0, 1.0))
                wd[r.label] = float(world.distance(qa + s * (qb - qa)).distance)
        out.append(Disagreement(int(i), {r.label: bool(r.free[i]) for r in runs}, bool(j.collides),
                                float(j.min_distance), wd))
        if progress:
            show_progress("judge", k + 1, len(indices), t0)
    return out


def compare(scene: str, n: int, seed: int, venv: HppVenv, *, clearances: Sequence[float] = DEFAULT_CLEARANCES,
            validators: Sequence[tuple[str, float]] = DEFAULT_VALIDATORS, wire_radius: float = 0.003,
            repeat: int = 1, judge_spacing: float = JUDGE_SPACING, progress: bool = True,
            workdir: Path | str | None = None) -> SceneComparison:
    """Measure ours and HPP's validators on ``n`` random segments (``seed``) of ``scene``.

    The reference verdict is ours at the first clearance of ``clearances`` (must be 0).

    Raises:
        InvalidArgumentError: bad scene, ``n``, ``repeat`` or clearances.
        WorldMismatchError: HPP's world is not ours (nothing timed).
        HppWorkerError: the HPP worker failed.
    """

    if not isinstance(n, int) or n <= 0:
        raise InvalidArgumentError(f"n must be a positive integer, got {n!r}")
    if not isinstance(repeat, int) or repeat <= 0:
        raise InvalidArgumentError(f"repeat must be a positive integer, got {repeat!r}")
    if not clearances or clearances[0] != 0.0:
        raise InvalidArgumentError(f"the first clearance is the reference and must be 0, got {list(clearances)}")
    check_validators(validators)
    world, robot, label = load_scene(scene, wire_radius)
    segments = random_segments(world, n, np.random.default_rng(seed))
    with tempfile.TemporaryDirectory(prefix="bench-hpp-", dir=workdir) as tmp:
        job = describe_world(world, robot, Path(tmp))
        # Check the worlds match before spending any time (a worker run without validators).
        first = run_hpp(venv, job, SegmentSet(segments.starts[:1], segments.ends[:1], segments.kind), (), tmp)
        placement_error = check_hpp_world(job, first)
        runs = [time_ours(world, segments, c, repeat, progress=progress) for c in clearances]
        result = run_hpp(venv, job, segments, validators, tmp, repeat)
    for r in result["runs"]:
        runs.append(CheckerRun(hpp_label(r["kind"], r["tolerance"]), np.array(r["free"], bool),
                               np.array(r["times"], float), np.array(r["witness_s"], float),
                               exact=r["kind"] == "dichotomy"))
    reference = runs[0].label
    ref_free = runs[0].free
    hpp_runs = [r for r in runs if r.label.startswith("HPP")]
    differ = sorted({int(i) for r in hpp_runs for i in np.flatnonzero(r.free != ref_free)})
    disagreements = judge_disagreements(world, segments, runs, reference, differ, judge_spacing, progress)
    wanted = {frozenset(p) for p in job.data["pairs"]}
    extra = [tuple(p) for p in result["default_pairs"] if frozenset(p) not in wanted]
    tri = {b.name: b.triangles for b in world.bodies if b.owner is None or b.attached}
    info = {"pinocchio": result.get("pinocchio"), "joint_types": result.get("joint_types")}
    return SceneComparison(scene, label, seed, segments, runs, reference, len(world.pairs),
                           len(result["default_pairs"]), len(result["active_pairs"]), extra, placement_error, tri,
                           disagreements, joint_pair_groups(world), len(job.data["check_configurations"]), info)
