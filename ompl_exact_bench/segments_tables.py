"""Experiments ``colliding-segments`` (paper Table 2) and ``free-segments`` (Table 3), §4.1.

Segments are drawn as in :func:`ompl_exact_bench.segments.random_segments` (``qa`` uniform within
the joint limits and ≥ 1 cm from collision, ``qb = qa + u (q_rand − qa)``, ``u ~ U(0.05, 1)``,
``qb`` ≥ 1 cm from collision), one item at a time from the item's own seed, and kept when they
belong to the set:

* **colliding** (Table 2): the ground-truth judge — the exact checker with the 10 µm margin, its
  witness verified with coal's exact distance, as in :func:`~ompl_exact_bench.segments.ground_truth`
  — finds a collision;
* **free at δ** (Table 3): the exact checker with clearance δ proves the segment free (δ = 1 mm and,
  on a second set, δ = 1 cm, as the paper does).

Parameter ``bounds``: ``"joint-limits"`` (default, as ``random_segments``) or ``"planning"`` (the
scene's planning bounds, ±π on the arms, whose UR joints have ±2π limits: shorter segments).

Worlds with several robots (``car-body``: six arms) make a uniform configuration ≥ 1 cm from
collision very rare (about 1 in 10^5 here: 30 s per segment with ``random_segments``). There ``qa``
is drawn by *factored* rejection sampling, which has exactly the same distribution: each robot's
coordinates are drawn uniformly until that robot alone (its own bodies against each other and the
obstacles) is valid, then the whole configuration (robot–robot pairs too) is tested and, if it
fails, every robot is drawn again. Accepted samples are uniform on the valid set because the
per-robot draws are uniform on the product of the per-robot valid sets, which contains it.

Timing (reusing :mod:`ompl_exact_bench.segments`):

* Table 2 — the exact checker with δ = 0 (``time_exact``), the simple bisection checker with ε = 0
  (:class:`ompl_exact.discrete.DiscretePathChecker` with ``resolution=0``: static checks in
  bisection order until the collision is found), and OMPL's DiscreteMotionValidator at OMPL's
  default resolution 0.01 (``time_discrete``), with its missed collisions.
* Table 3, phase 1 (``ladder``) — OMPL's DiscreteMotionValidator at every resolution of a ladder on
  the *colliding* set of Table 2 (same seed → same segments): the needed resolution is the coarsest
  one that misses no collision; misses of the coarser ones are reported. Phase 2 (``timing``) — on
  the free sets, the DiscreteMotionValidator at the needed resolution (and at 0.01), the exact
  checker with δ = 1 mm (its set) and δ = 1 cm (its set).

Resolutions are OMPL's: a fraction of the maximum extent of the joint-limit box (the space
``time_discrete`` builds); the absolute step in radians is reported too.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pinocchio as pin

from ompl_exact.distance import DEFAULT_BREAK_DISTANCE, MIN_MARGIN
from ompl_exact.errors import InvalidArgumentError

from . import paper, report
from . import segments as seglib
from .executors import Task, chunks, item_rng
from .experiments import Context, Experiment, load_scene, records

__all__ = ["EXPERIMENTS", "CollidingSegments", "FreeSegments", "run_trial", "FreeSampler", "draw_segment",
           "colliding_segment", "free_segment", "LADDER"]

#: Discrete resolutions tried for Table 3 (fraction of the maximum extent), coarse to fine.
LADDER = (0.05, 0.02, 0.01, 0.005, 0.002, 0.001, 0.0005, 0.0002, 0.0001)
ENDPOINT_CLEARANCE = 1e-2
SCALE = (0.05, 1.0)
MAX_ATTEMPTS = 20_000
#: Where segment endpoints are drawn: the world's joint limits (``random_segments``) or the scene's
#: planning bounds (±π on the arms; the UR joints' limits are ±2π).
BOUNDS = ("joint-limits", "planning")


class FreeSampler:
    """Uniform configurations in [lower, upper] (default: the joint limits) ≥ ``clearance`` from
    collision, factored over robots when there are several (module docstring)."""

    def __init__(self, world, clearance: float, lower=None, upper=None):
        self.world = world
        self.static = world.static_checker(clearance)
        self.lower = world.lower if lower is None else np.asarray(lower, dtype=float)
        self.upper = world.upper if upper is None else np.asarray(upper, dtype=float)
        prefixes = [p for p in world.robot_prefixes]
        self.groups: list[tuple[np.ndarray, object]] = []
        if len(prefixes) > 1 and all(prefixes):
            model, gm = world.model, world.collision_model
            names = world.joint_names
            bodies = world.bodies
            margin = max(float(clearance), MIN_MARGIN)
            import coal  # noqa: PLC0415

            for p in prefixes:
                idx = np.array([k for k, n in enumerate(names) if n.startswith(p)])
                gd = pin.GeometryData(gm)
                for k, (i, j) in enumerate(world.pair_indices):
                    req = gd.collisionRequests[k]
                    req.security_margin = margin
                    req.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
                    req.enable_contact = False
                    req.num_max_contacts = 1
                    owners = {bodies[i].owner, bodies[j].owner} - {None}
                    if owners != {p}:
                        gd.deactivateCollisionPair(k)
                self.groups.append((idx, gd))
            self._model, self._gm, self._data = model, gm, model.createData()
        self.draws = 0

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        while True:
            if not self.groups:
                self.draws += 1
                q = rng.uniform(self.lower, self.upper)
                if self.static(q):
                    return q
                continue
            q = rng.uniform(self.lower, self.upper)
            for idx, gd in self.groups:
                while True:
                    self.draws += 1
                    q[idx] = rng.uniform(self.lower[idx], self.upper[idx])
                    if not pin.computeCollisions(self._model, self._data, self._gm, gd, q, True):
                        break
            if self.static(q):
                return q


def draw_segment(world, rng: np.random.Generator, sampler: FreeSampler | None) -> tuple[np.ndarray, np.ndarray]:
    """One segment with free endpoints (``random_segments``' distribution; see module docstring).

    Without a sampler: :func:`~ompl_exact_bench.segments.random_segments` itself (joint limits)."""
    if sampler is None:
        s = seglib.random_segments(world, 1, rng, endpoint_clearance=ENDPOINT_CLEARANCE, scale=SCALE)
        return s.starts[0], s.ends[0]
    while True:
        qa = sampler.sample(rng)
        qb = qa + rng.uniform(*SCALE) * (rng.uniform(sampler.lower, sampler.upper) - qa)
        if sampler.static(qb):
            return qa, qb


class _Scene:
    """Per-process objects of one scene (stateless between segments)."""

    def __init__(self, name: str, break_distance: float, bounds: str):
        from ompl_exact.checker import SegmentChecker  # noqa: PLC0415

        self.scene = load_scene(name)
        self.world = self.scene.world
        multi = len(self.world.robot_prefixes) > 1
        if bounds == "planning":
            self.sampler = FreeSampler(self.world, ENDPOINT_CLEARANCE, self.scene.lower, self.scene.upper)
        else:
            self.sampler = FreeSampler(self.world, ENDPOINT_CLEARANCE) if multi else None
        self.judge = SegmentChecker(self.world, 0.0, break_distance=break_distance)
        self.free_checkers = {}
        self.break_distance = break_distance

    def free_checker(self, clearance: float):
        from ompl_exact.checker import SegmentChecker  # noqa: PLC0415

        c = self.free_checkers.get(clearance)
        if c is None:
            c = self.free_checkers[clearance] = SegmentChecker(self.world, clearance,
                                                               break_distance=self.break_distance)
        return c


_CACHE: dict = {}


def _scene(name: str, params) -> _Scene:
    key = (name, float(params["break_distance"]), params["bounds"])
    s = _CACHE.get(key)
    if s is None:
        s = _CACHE[key] = _Scene(name, *key[1:])
    return s


def witness_distance(world, q: np.ndarray, pair: tuple[str, str]) -> float:
    """coal's exact distance [m] between the two bodies of ``pair`` at ``q``."""
    import coal  # noqa: PLC0415

    names = world.body_names
    i, j = names.index(pair[0]), names.index(pair[1])
    M = world.placements(q)
    g = world.collision_model.geometryObjects
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
    return float(coal.distance(g[i].geometry, coal.Transform3s(M[i]), g[j].geometry, coal.Transform3s(M[j]),
                               req, res))


def colliding_segment(sc: _Scene, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, int, float]:
    """(qa, qb, candidates drawn, witness distance): the first drawn segment the ground-truth judge
    finds colliding — :func:`~ompl_exact_bench.segments.ground_truth`'s rule (exact checker with the
    10 µm margin; witness verified by coal's exact distance), with one judge for all candidates and
    the exact distance of the witness pair only (the whole world's costs 0.44 s on car-body)."""
    for attempt in range(1, MAX_ATTEMPTS + 1):
        qa, qb = draw_segment(sc.world, rng, sc.sampler)
        r = sc.judge.check(qa, qb)
        if not r.free:
            d = witness_distance(sc.world, r.q, r.pair)
            if d > MIN_MARGIN + 1e-6:
                raise AssertionError(f"witness at distance {d} m is not a collision")
            return qa, qb, attempt, d
    raise RuntimeError(f"no colliding segment in {MAX_ATTEMPTS} candidates")


def free_segment(sc: _Scene, rng: np.random.Generator, clearance: float) -> tuple[np.ndarray, np.ndarray, int]:
    """(qa, qb, candidates drawn): the first drawn segment the exact checker proves free at ``clearance``."""
    chk = sc.free_checker(clearance)
    for attempt in range(1, MAX_ATTEMPTS + 1):
        qa, qb = draw_segment(sc.world, rng, sc.sampler)
        if chk.check(qa, qb).free:
            return qa, qb, attempt
    raise RuntimeError(f"no segment free at clearance {clearance:g} m in {MAX_ATTEMPTS} candidates")


def _set(pairs) -> seglib.SegmentSet:
    return seglib.SegmentSet(np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs]), "bench")


def _colliding_items(task: Task, sc: _Scene) -> tuple[list, list]:
    """The colliding segments of ``task.items``; seeds of experiment ``colliding-segments``."""
    segs, tries, dists = [], [], []
    for i in range(*task.items):
        rng = item_rng(task.seed, "colliding-segments", task.scene, i)
        qa, qb, k, d = colliding_segment(sc, rng)
        segs.append((qa, qb))
        tries.append(k)
        dists.append(d)
    return segs, tries, dists


def _trial_colliding(task: Task) -> list[dict]:
    from ompl_exact.discrete import DiscretePathChecker  # noqa: PLC0415

    p = task.params
    sc = _scene(task.scene, p)
    segs, tries, dists = _colliding_items(task, sc)
    S = _set(segs)
    exact = seglib.time_exact(sc.world, S, 0.0, float(p["break_distance"]), progress=False, backend=p["backend"])
    ref = _python_reference(sc, S, 0.0, p, exact)
    disc = seglib.time_discrete(sc.world, S, float(p["default_resolution"]), progress=False)
    bis = DiscretePathChecker(sc.world, 0.0, cache_size=0)
    out = []
    for k, i in enumerate(range(*task.items)):
        qa, qb = segs[k]
        t = time.perf_counter()
        try:
            r = bis.check_segment(qa, qb)
            found, checks = (not r.free), r.stats.points
        except InvalidArgumentError:
            found, checks = False, None
        t_bis = time.perf_counter() - t
        out.append({"item": i, "data": {
            "qa": qa.tolist(), "qb": qb.tolist(), "candidates": tries[k], "witness_distance": dists[k],
            "exact_found": not bool(exact["free"][k]), "exact_queries": int(exact["queries"][k]),
            "bisection_found": found, "bisection_checks": checks,
            "discrete_default_missed": bool(disc["free"][k])},
            "timing": {"exact_s": float(exact["times"][k]), "bisection_s": t_bis,
                       "discrete_default_s": float(disc["times"][k]), "backend": exact["backend"],
                       "exact_python_s": None if ref is None else float(ref["times"][k])}})
    return out


def _python_reference(sc: _Scene, S, clearance: float, p, primary: dict) -> dict | None:
    """The Python backend's timing on the same segments when the primary backend is another one.

    The two backends evaluate different configurations (the compiled core re-derives λ per
    sub-segment), and with the default (non-strict) clearance a verdict is about the evaluated
    ones: where a pair passes closer than δ but never touches, one backend may evaluate a
    configuration inside δ ("colliding") and the other prove the segment free. Such a
    disagreement is checked, not assumed: the "free" side must be contact-free by the independent
    judge (:class:`ompl_exact.Judge`, coal's exact distance) and the "colliding" side's witness
    must be within δ by coal's exact distance; anything else raises.
    """
    if not p["python_reference"] or primary.get("backend") == "python":
        return None
    from ompl_exact.checker import SegmentChecker  # noqa: PLC0415
    from ompl_exact.judge import Judge  # noqa: PLC0415

    bd = float(p["break_distance"])
    ref = seglib.time_exact(sc.world, S, clearance, bd, progress=False, backend="python")
    for k in np.flatnonzero(ref["free"] != primary["free"]):
        qa, qb = S.starts[k], S.ends[k]
        colliding = SegmentChecker(sc.world, clearance, break_distance=bd,
                                   backend="python" if primary["free"][k] else primary["backend"]).check(qa, qb)
        judged = Judge(sc.world).check(qa, qb)
        if (colliding.free or judged.collides
                or witness_distance(sc.world, colliding.q, colliding.pair) > clearance + 1e-9):
            raise AssertionError(f"segment {k}: the Python and the compiled backend disagree beyond the clearance "
                                 f"semantics (judge: contact {judged.collides}, min distance {judged.min_distance} m)")
    return ref


def _trial_ladder(task: Task) -> list[dict]:
    p = task.params
    sc = _scene(task.scene, p)
    segs, tries, _ = _colliding_items(task, sc)
    S = _set(segs)
    ladder = [float(e) for e in p["ladder"]]
    runs = {e: seglib.time_discrete(sc.world, S, e, progress=False) for e in ladder}
    return [{"item": i, "data": {"candidates": tries[k], "missed": [bool(runs[e]["free"][k]) for e in ladder]},
             "timing": {"discrete_s": [float(runs[e]["times"][k]) for e in ladder]}}
            for k, i in enumerate(range(*task.items))]


def _trial_timing(task: Task) -> list[dict]:
    p = task.params
    bd = float(p["break_distance"])
    sc = _scene(task.scene, p)
    c1, c2 = (float(c) for c in p["clearances"])
    A, B, ka, kb = [], [], [], []
    for i in range(*task.items):
        qa, qb, k = free_segment(sc, item_rng(task.seed, "free-segments", task.scene, i, f"free-{c1:g}"), c1)
        A.append((qa, qb))
        ka.append(k)
        qa, qb, k = free_segment(sc, item_rng(task.seed, "free-segments", task.scene, i, f"free-{c2:g}"), c2)
        B.append((qa, qb))
        kb.append(k)
    SA, SB = _set(A), _set(B)
    eps = float(p["needed"][task.scene]["eps"])
    default = float(p["default_resolution"])
    ea = seglib.time_exact(sc.world, SA, c1, bd, progress=False, backend=p["backend"])
    eb = seglib.time_exact(sc.world, SB, c2, bd, progress=False, backend=p["backend"])
    ra, rb = _python_reference(sc, SA, c1, p, ea), _python_reference(sc, SB, c2, p, eb)
    dn = seglib.time_discrete(sc.world, SA, eps, progress=False)
    dd = seglib.time_discrete(sc.world, SA, default, progress=False)
    return [{"item": i, "data": {
        "candidates": [ka[k], kb[k]], "exact_free": [bool(ea["free"][k]), bool(eb["free"][k])],
        "exact_queries": [int(ea["queries"][k]), int(eb["queries"][k])],
        "discrete_free": [bool(dn["free"][k]), bool(dd["free"][k])],
        "length": [float(np.linalg.norm(A[k][1] - A[k][0])), float(np.linalg.norm(B[k][1] - B[k][0]))]},
        "timing": {"exact_s": [float(ea["times"][k]), float(eb["times"][k])],
                   "discrete_needed_s": float(dn["times"][k]), "discrete_default_s": float(dd["times"][k]),
                   "backend": ea["backend"],
                   "exact_python_s": None if ra is None else [float(ra["times"][k]), float(rb["times"][k])]}}
        for k, i in enumerate(range(*task.items))]


def run_trial(task: Task) -> list[dict]:
    if task.experiment == "colliding-segments":
        return _trial_colliding(task)
    if task.phase == "ladder":
        return _trial_ladder(task)
    return _trial_timing(task)


def _ms(xs) -> float | None:
    xs = [x for x in xs if x is not None]
    return 1e3 * float(np.mean(xs)) if xs else None


def _median_ms(xs) -> float | None:
    xs = [x for x in xs if x is not None]
    return 1e3 * float(np.median(xs)) if xs else None


def _backend(timings: list[dict]) -> str:
    names = sorted({x.get("backend") or "?" for x in timings})
    return "/".join(names) if names else "?"


def _extent(world) -> float:
    return float(np.linalg.norm(world.upper - world.lower))


class _SegmentsBase(Experiment):
    def scene_names(self) -> list[str]:
        import scenes  # noqa: PLC0415

        return scenes.names()

    def default_scenes(self) -> list[str]:
        names = self.scene_names()
        return [paper.SCENE_OF[k] for k in paper.TABLE2 if paper.SCENE_OF[k] in names]

    def tiny_scenes(self) -> list[str]:
        return ["cage"]

    def check_params(self, p: dict) -> None:
        bd = p.get("break_distance")
        if not (isinstance(bd, (int, float)) and math.isfinite(bd) and bd >= 0):
            raise InvalidArgumentError(f"break_distance must be a finite number >= 0, got {bd!r}")
        r = p.get("default_resolution")
        if not (isinstance(r, (int, float)) and 0 < r <= 1):
            raise InvalidArgumentError(f"default_resolution must be in (0, 1], got {r!r}")
        if p.get("backend") not in ("auto", "python", "compiled"):
            raise InvalidArgumentError(f"backend must be auto, python or compiled, got {p.get('backend')!r}")
        if not isinstance(p.get("python_reference"), bool):
            raise InvalidArgumentError(f"python_reference must be true or false, got {p.get('python_reference')!r}")
        if p.get("bounds") not in BOUNDS:
            raise InvalidArgumentError(f"bounds must be one of {', '.join(BOUNDS)}, got {p.get('bounds')!r}")


class CollidingSegments(_SegmentsBase):
    def summarize(self, doc: dict) -> dict:
        out = {}
        for scene in doc["scenes"]:
            recs = records(doc, "main", scene)
            d = [r["data"] for r in recs]
            t = [r["timing"] for r in recs]
            out[scene] = {
                "paper": load_scene(scene).paper,
                "segments": len(recs),
                "backend": _backend(t),
                "exact_ms": _ms([x["exact_s"] for x in t]),
                "exact_median_ms": _median_ms([x["exact_s"] for x in t]),
                "exact_python_ms": _ms([x.get("exact_python_s") for x in t]),
                "bisection_ms": _ms([x["bisection_s"] for x, y in zip(t, d) if y["bisection_found"]]),
                "bisection_median_ms": _median_ms([x["bisection_s"] for x, y in zip(t, d) if y["bisection_found"]]),
                "discrete_default_ms": _ms([x["discrete_default_s"] for x in t]),
                "discrete_default_median_ms": _median_ms([x["discrete_default_s"] for x in t]),
                "discrete_default_missed": sum(y["discrete_default_missed"] for y in d),
                "exact_found": sum(y["exact_found"] for y in d),
                "bisection_found": sum(bool(y["bisection_found"]) for y in d),
                "exact_queries_median": float(np.median([y["exact_queries"] for y in d])) if d else None,
                "bisection_checks_median": float(np.median([y["bisection_checks"] for y in d
                                                            if y["bisection_checks"] is not None] or [0])),
                "candidates_per_segment": float(np.mean([y["candidates"] for y in d])) if d else None,
            }
        return out

    def write(self, doc: dict, out):
        s = doc["summary"]
        res = doc["params"]["default_resolution"]
        rows = []
        for scene, r in s.items():
            pr = paper.row(paper.TABLE2, r["paper"])
            rows.append([f"{scene} ({r['paper']})", str(r["segments"]), r["bisection_ms"], r["exact_ms"],
                         r["exact_python_ms"], report.ratio(r["exact_ms"], r["bisection_ms"]),
                         pr["simple"] if pr else None, pr["new"] if pr else None,
                         report.ratio(pr["new"], pr["simple"]) if pr else None,
                         r["discrete_default_ms"], f"{r['discrete_default_missed']}/{r['segments']}",
                         report.ratio(r["exact_ms"], r["discrete_default_ms"])])
        lines = [f"# {self.title}", "",
                 f"{doc['n']} random colliding segments with free endpoints (≥ 1 cm) per scene, seed {doc['seed']}. "
                 "Mean ms per segment. Simple = static checks in bisection order until the collision is found "
                 "(ε = 0); new = exact checker with δ = 0 (10 µm margin).", "",
                 report.md_table(["scene (paper)", "segments", "simple ε=0 ms", "new δ=0 ms", "new (Python) ms",
                                  "new/simple",
                                  "paper simple", "paper new", "paper new/simple",
                                  f"OMPL discrete ε={res:g} ms", "its misses", "new/discrete"], rows), "",
                 f"- exact checker backend: {', '.join(sorted({r['backend'] for r in s.values()}))}; \"new (Python)\" "
                 "is the Python reference backend on the same segments (same verdicts, checked).",
                 "- every segment's collision was found by both checkers: "
                 + ", ".join(f"{sc}: exact {r['exact_found']}/{r['segments']}, "
                             f"simple {r['bisection_found']}/{r['segments']}" for sc, r in s.items()) + ".",
                 f"- median ms (new / simple / OMPL discrete ε={res:g}): " + ", ".join(
                     f"{sc}: {report.fmt(r['exact_median_ms'])} / {report.fmt(r['bisection_median_ms'])}"
                     f" / {report.fmt(r.get('discrete_default_median_ms'))}"
                     for sc, r in s.items()) + "."]
        md = out / f"{self.name}.md"
        md.write_text("\n".join(lines) + "\n")
        csv_rows = [{"scene": sc, **r} for sc, r in s.items()]
        return [md, report.write_csv(out / f"{self.name}.csv", csv_rows), self._plot(doc, out / f"{self.name}.png")]

    def _plot(self, doc, path):
        s = doc["summary"]
        names = list(s)
        fig, ax = report.figure(1, 1, figsize=(7, 4))
        x = np.arange(len(names))
        series = [("simple ε=0", "bisection_ms"), ("new δ=0", "exact_ms"),
                  (f"OMPL discrete ε={doc['params']['default_resolution']:g}", "discrete_default_ms")]
        w = 0.8 / (len(series) + 2)
        for k, (label, key) in enumerate(series):
            ax.bar(x + (k - 2) * w, [s[n][key] or np.nan for n in names], w, label=label)
        pv = [paper.row(paper.TABLE2, s[n]["paper"]) for n in names]
        ax.bar(x + 1 * w, [p["simple"] if p else np.nan for p in pv], w, color="0.75", label="paper simple")
        ax.bar(x + 2 * w, [p["new"] if p else np.nan for p in pv], w, color="0.45", label="paper new")
        ax.set_yscale("log")
        ax.set_xticks(x, names, rotation=15)
        ax.set_ylabel("ms per colliding segment (mean)")
        ax.set_title("Table 2: colliding segments")
        ax.legend(fontsize=7)
        return report.save_png(fig, path)

    def headline(self, doc: dict) -> list[str]:
        s = doc["summary"]
        res = doc["params"]["default_resolution"]
        return [f"Table 2 (colliding segments): new δ=0 vs OMPL discrete ε={res:g}, mean (median) ms: " + ", ".join(
            f"{sc} {report.fmt(r['exact_ms'])} ({report.fmt(r['exact_median_ms'])}) vs "
            f"{report.fmt(r['discrete_default_ms'])} ({report.fmt(r.get('discrete_default_median_ms'))}) "
            f"({r['discrete_default_missed']} missed by discrete)" for sc, r in s.items())]


class FreeSegments(_SegmentsBase):
    def plan(self, ctx: Context, phase: str, previous) -> list[Task]:
        if phase == "ladder":
            return [Task(self.name, scene, k, ab, ctx.seed, ctx.params, phase)
                    for scene in ctx.scenes for k, ab in enumerate(chunks(ctx.n, self.chunk))]
        needed = self.needed(ctx.params["ladder"], previous["ladder"], ctx.scenes)
        params = dict(ctx.params, needed=needed)
        return [Task(self.name, scene, k, ab, ctx.seed, params, phase)
                for scene in ctx.scenes for k, ab in enumerate(chunks(ctx.n, self.chunk))]

    @staticmethod
    def needed(ladder, results: list[dict], scenes) -> dict:
        """Per scene: coarsest rung with no miss (``eps``), misses per rung, whether any rung sufficed."""
        out = {}
        for scene in scenes:
            recs = [rec for r in results if r["scene"] == scene for rec in r["records"]]
            misses = [sum(rec["data"]["missed"][k] for rec in recs) for k in range(len(ladder))]
            # The coarsest rung that misses nothing and whose finer rungs miss nothing either (OMPL's
            # checked states are not nested across resolutions, so a coarse rung can be lucky).
            eps, found = min(ladder), False
            for e, m in sorted(zip(ladder, misses)):
                if m:
                    break
                eps, found = e, True
            out[scene] = {"eps": eps, "found": found, "misses": misses, "segments": len(recs)}
        return out

    def check_params(self, p: dict) -> None:
        super().check_params(p)
        lad = p.get("ladder")
        if not (isinstance(lad, (list, tuple)) and lad
                and all(isinstance(e, (int, float)) and 0 < e <= 1 for e in lad)):
            raise InvalidArgumentError(f"ladder must be a non-empty list of resolutions in (0, 1], got {lad!r}")
        p["ladder"] = sorted((float(e) for e in lad), reverse=True)
        cl = p.get("clearances")
        if not (isinstance(cl, (list, tuple)) and len(cl) == 2
                and all(isinstance(c, (int, float)) and c >= 0 for c in cl)):
            raise InvalidArgumentError(f"clearances must be two numbers >= 0 [m], got {cl!r}")

    def summarize(self, doc: dict) -> dict:
        ladder = doc["params"]["ladder"]
        needed = self.needed(ladder, doc["phases"]["ladder"], doc["scenes"])
        out = {}
        for scene in doc["scenes"]:
            recs = records(doc, "timing", scene)
            d = [r["data"] for r in recs]
            t = [r["timing"] for r in recs]
            world = load_scene(scene).world
            nd = needed[scene]
            ms_needed = _ms([x["discrete_needed_s"] for x in t])
            ms_default = _ms([x["discrete_default_s"] for x in t])
            e1, e2 = _ms([x["exact_s"][0] for x in t]), _ms([x["exact_s"][1] for x in t])
            py = [x.get("exact_python_s") for x in t]
            out[scene] = {
                "paper": load_scene(scene).paper, "segments": len(recs), "backend": _backend(t),
                "exact_python_ms": [_ms([x[0] for x in py if x]), _ms([x[1] for x in py if x])],
                "eps_needed": nd["eps"], "eps_found": nd["found"], "eps_needed_rad": nd["eps"] * _extent(world),
                "ladder_misses": dict(zip([f"{e:g}" for e in ladder], nd["misses"])),
                "ladder_segments": nd["segments"],
                "discrete_needed_ms": ms_needed, "discrete_default_ms": ms_default,
                "exact_1_ms": e1, "exact_2_ms": e2,
                "speedup_1": report.ratio(ms_needed, e1), "speedup_2": report.ratio(ms_needed, e2),
                "exact_median_ms": [_median_ms([x["exact_s"][0] for x in t]), _median_ms([x["exact_s"][1] for x in t])],
                "discrete_needed_median_ms": _median_ms([x["discrete_needed_s"] for x in t]),
                "exact_not_free": sum(not y["exact_free"][0] for y in d) + sum(not y["exact_free"][1] for y in d),
                "discrete_not_free": sum(not y["discrete_free"][0] for y in d),
                "mean_length": [float(np.mean([y["length"][0] for y in d])) if d else None,
                                float(np.mean([y["length"][1] for y in d])) if d else None],
            }
        return out

    def write(self, doc: dict, out):
        s = doc["summary"]
        c1, c2 = doc["params"]["clearances"]
        res = doc["params"]["default_resolution"]
        rows = []
        for scene, r in s.items():
            pr = paper.row(paper.TABLE3, r["paper"])
            eps = f"{r['eps_needed']:g}" + ("" if r["eps_found"] else " (all miss)")
            rows.append([f"{scene} ({r['paper']})", eps, f"{r['eps_needed_rad']:.3g}", r["discrete_needed_ms"],
                         r["exact_1_ms"], r["speedup_1"], r["exact_2_ms"], r["speedup_2"],
                         r["exact_python_ms"][0], r["exact_python_ms"][1],
                         f"{pr['eps']:g}" if pr else "–", pr["simple"] if pr else None,
                         pr["new_1e-3"] if pr else None, report.ratio(pr["simple"], pr["new_1e-3"]) if pr else None,
                         pr["new_1e-2"] if pr else None, report.ratio(pr["simple"], pr["new_1e-2"]) if pr else None])
        lad = doc["params"]["ladder"]
        miss_rows = [[f"{sc}", f"{r['ladder_segments']}"] + [str(r["ladder_misses"][f"{e:g}"]) for e in lad]
                     for sc, r in s.items()]
        lines = [f"# {self.title}", "",
                 f"{doc['n']} random free segments per scene and clearance (seed {doc['seed']}): set δ={c1:g} m "
                 f"(free for the exact checker at δ={c1:g}) and set δ={c2:g} m. Mean ms per segment. "
                 "Discrete = OMPL's DiscreteMotionValidator at the resolution a user would need: the coarsest "
                 f"of the ladder that misses no collision on the {doc['n']} colliding segments of Table 2 "
                 "(same seed). ε as OMPL's fraction of the maximum extent, and in rad.", "",
                 report.md_table(["scene (paper)", "needed ε", "ε [rad]", "discrete ms", f"new δ={c1:g} ms",
                                  "speed-up", f"new δ={c2:g} ms", "speed-up", f"Python δ={c1:g} ms",
                                  f"Python δ={c2:g} ms", "paper ε", "paper simple",
                                  "paper new 1e-3", "paper speed-up", "paper new 1e-2", "paper speed-up"], rows), "",
                 "Misses of each ladder resolution on the colliding set (a miss = the discrete validator accepts a "
                 "segment the ground truth proves colliding):", "",
                 report.md_table(["scene", "colliding segments", *[f"ε={e:g}" for e in lad]], miss_rows), "",
                 f"- exact checker backend: {', '.join(sorted({r['backend'] for r in s.values()}))}; \"Python\" "
                 "columns: the Python reference backend on the same segments (same verdicts, checked).",
                 f"- OMPL default ε={res:g} on the δ={c1:g} set: " + ", ".join(
                     f"{sc} {report.fmt(r['discrete_default_ms'])} ms" for sc, r in s.items()) + ".",
                 "- the exact checker proved every segment of both sets free again when timed: "
                 + ("yes" if all(r["exact_not_free"] == 0 for r in s.values()) else "NO") + "; mean c-space length "
                 + ", ".join(f"{sc} {report.fmt(r['mean_length'][0])}/{report.fmt(r['mean_length'][1])} rad"
                             for sc, r in s.items()) + "."]
        md = out / f"{self.name}.md"
        md.write_text("\n".join(lines) + "\n")
        csv_rows = [{"scene": sc, **{k: v for k, v in r.items() if not isinstance(v, (dict, list))},
                     **{f"misses_eps_{k}": v for k, v in r["ladder_misses"].items()}} for sc, r in s.items()]
        return [md, report.write_csv(out / f"{self.name}.csv", csv_rows), self._plot(doc, out / f"{self.name}.png")]

    def _plot(self, doc, path):
        s = doc["summary"]
        names = list(s)
        c1, c2 = doc["params"]["clearances"]
        fig, (ax1, ax2) = report.figure(1, 2, figsize=(11, 4))
        x = np.arange(len(names))
        series = [("discrete (needed ε)", "discrete_needed_ms"), (f"new δ={c1:g}", "exact_1_ms"),
                  (f"new δ={c2:g}", "exact_2_ms")]
        w = 0.8 / (len(series) + 3)
        for k, (label, key) in enumerate(series):
            ax1.bar(x + (k - 3) * w, [s[n][key] or np.nan for n in names], w, label=label)
        pv = [paper.row(paper.TABLE3, s[n]["paper"]) for n in names]
        for k, (label, key, c) in enumerate([("paper simple", "simple", "0.8"), ("paper new 1e-3", "new_1e-3", "0.55"),
                                             ("paper new 1e-2", "new_1e-2", "0.3")]):
            ax1.bar(x + k * w, [p[key] if p else np.nan for p in pv], w, color=c, label=label)
        ax1.set_yscale("log")
        ax1.set_xticks(x, names, rotation=15)
        ax1.set_ylabel("ms per free segment (mean)")
        ax1.set_title("(a) Table 3: free segments")
        ax1.legend(fontsize=7)
        lad = doc["params"]["ladder"]
        for n in names:
            r = s[n]
            frac = [r["ladder_misses"][f"{e:g}"] / max(1, r["ladder_segments"]) for e in lad]
            ax2.plot(lad, frac, "o-", label=n)
        ax2.set_xscale("log")
        ax2.invert_xaxis()
        ax2.set_xlabel("discrete resolution ε (fraction of extent)")
        ax2.set_ylabel("missed collisions (fraction of colliding set)")
        ax2.set_title("(b) what a coarser ε misses")
        ax2.legend(fontsize=7)
        return report.save_png(fig, path)

    def headline(self, doc: dict) -> list[str]:
        s = doc["summary"]
        return ["Table 3 (free segments): speed-up of the exact checker over the needed discrete ε: " + ", ".join(
            f"{sc} {report.fmt(r['speedup_1'], 2)}× (δ=1 mm) / {report.fmt(r['speedup_2'], 2)}× (δ=1 cm) "
            f"at ε={r['eps_needed']:g}"
            for sc, r in s.items())]


_COMMON = {"break_distance": DEFAULT_BREAK_DISTANCE, "default_resolution": 0.01, "bounds": "joint-limits",
           "backend": "auto", "python_reference": True}

EXPERIMENTS = {
    "colliding-segments": CollidingSegments(
        name="colliding-segments",
        title="Table 2 — colliding segments: simple bisection (ε = 0) vs exact checker (δ = 0)",
        n_meaning="random colliding segments per scene",
        default_n=1000, tiny_n=3, chunk=20, defaults=dict(_COMMON)),
    "free-segments": FreeSegments(
        name="free-segments",
        title="Table 3 — free segments: OMPL discrete validator at the needed ε vs exact checker",
        n_meaning="random free segments per scene and clearance (and colliding segments for the ε ladder)",
        default_n=1000, tiny_n=3, chunk=20, phases=("ladder", "timing"),
        defaults=dict(_COMMON, ladder=list(LADDER), clearances=[1e-3, 1e-2]),
        tiny_params={"ladder": [0.05, 0.01, 0.002]}),
}
