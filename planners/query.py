"""One planning query on a scene, certified: what ``ompl-exact plan`` runs.

:func:`run_query` solves the scene's problem with one planner — ``asbl`` (SBL with the exact
checker), ``sbl`` (the same with discrete checking at ``resolution``) or one of OMPL's geometric
planners (``rrtconnect``, ``prm``, ``kpiece``, ...) with the motion validator ``validator``
(``exact``: :class:`~ompl_exact.ExactMotionValidator`; ``discrete``: OMPL's
DiscreteMotionValidator at ``resolution``). Whatever produced it, the returned path is re-checked
by a fresh exact checker (:func:`planners.audit`) before it counts as a solution, and again after
``smooth_steps`` of shortcut smoothing (:func:`planners.smooth` certifies every shortcut with the
exact checker). Only an exact solution that passes that audit is *certified*.

The scene is a :class:`scenes.Scene` or anything with its attributes (``name, world, start, goal,
lower, upper, make_setup``): this module does not import :mod:`scenes` (planners and scenes are
separate floors over :mod:`ompl_exact`).

Outcome (:attr:`QueryResult.exit_code`, the exit code of ``ompl-exact plan``): :data:`EXIT_OK` =
certified exact solution; :data:`EXIT_NO_SOLUTION` = no solution (time-out, approximate solution,
planner crash); :data:`EXIT_INVALID_STATE` = invalid start or goal (INVALID_START / INVALID_GOAL,
out of the scene's bounds included); :data:`EXIT_NOT_CERTIFIED` = a path was returned but the exact
checker rejects it.

:attr:`QueryResult.document` (``"schema": "ompl-exact/plan/1"``, written by ``ompl-exact plan
--out``)::

    {"schema", "scene", "seed", "settings": {planner, validator, resolution, clearance, time_limit,
     smooth_steps, start, goal}, "status" (OMPL status name, e.g. "EXACT_SOLUTION"), "solved",
     "certified", "exit_code", "message", "times": {solve, smooth, audit, total} [s],
     "stats": {...planner counters...}, "path_length": {before, after} [c-space units],
     "smoothing": {...} | null, "audit": {...} | null, "path": [[q0...], ...] | null,
     "raw_path": [[...]] | null}

``path`` is the final (smoothed) path, ``raw_path`` the planner's; ``times.total`` is the query's
wall time from :func:`run_query`'s start (loading the scene is not in it).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from ompl_exact.errors import InvalidArgumentError, UnknownNameError
from ompl_exact.path import PathChecker
from ompl_exact.validator import ExactMotionValidator, array_to_state

from .audit import audit
from .config import ASBLConfig
from .sbl import ASBL, SBL, SBLCore
from .smoothing import path_length, smooth

__all__ = ["PLANNERS", "VALIDATORS", "SCHEMA", "QuerySettings", "QueryResult", "run_query", "summary_lines",
           "EXIT_OK", "EXIT_NO_SOLUTION", "EXIT_INVALID_STATE", "EXIT_NOT_CERTIFIED"]

#: ``schema`` of :attr:`QueryResult.document`.
SCHEMA = "ompl-exact/plan/1"

EXIT_OK = 0
EXIT_NO_SOLUTION = 1
EXIT_INVALID_STATE = 3
EXIT_NOT_CERTIFIED = 4

#: Planner name -> OMPL geometric planner class name (None = ours: :class:`planners.ASBL`, :class:`planners.SBL`).
PLANNERS = {
    "asbl": None,
    "sbl": None,
    "rrtconnect": "RRTConnect",
    "rrt": "RRT",
    "prm": "PRM",
    "prmstar": "PRMstar",
    "kpiece": "KPIECE1",
    "bkpiece": "BKPIECE1",
    "lbkpiece": "LBKPIECE1",
    "rrtstar": "RRTstar",
    "informedrrtstar": "InformedRRTstar",
    "sorrtstar": "SORRTstar",
    "bitstar": "BITstar",
    "fmt": "FMT",
    "bfmt": "BFMT",
    "aorrtc": "AORRTC",
}

#: Motion validators of OMPL's planners.
VALIDATORS = ("exact", "discrete")

# Start and goal may exceed the scene's bounds by this much [c-space units] (rounding of a
# configuration written as text), as OMPL's RealVector bounds check would.
_BOUNDS_SLACK = 1e-9


@dataclass(frozen=True)
class QuerySettings:
    """What :func:`run_query` runs (frozen, validated).

    Attributes:
        planner: a name of :data:`PLANNERS`.
        validator: ``"exact"`` or ``"discrete"`` (OMPL planners' motion validator); ``None`` =
            ``"discrete"`` for ``sbl``, ``"exact"`` otherwise. ``asbl`` is always exact, ``sbl``
            always discrete.
        resolution: discrete checking resolution, fraction of the space's maximum extent (OMPL's
            meaning), in (0, 1].
        clearance: δ [m] of the exact checker and of the audit, in [0, 1].
        time_limit: planning time limit [s], > 0.
        seed: random seed (OMPL's RNG and our planners'), in [0, 2^63).
        smooth_steps: shortcut-smoothing steps after planning (0 = none), >= 0.
        start: start configuration overriding the scene's (None = the scene's).
        goal: goal configuration overriding the scene's (None = the scene's goal or goal region).
    """

    planner: str = "asbl"
    validator: str | None = None
    resolution: float = 0.01
    clearance: float = 1e-3
    time_limit: float = 10.0
    seed: int = 0
    smooth_steps: int = 0
    start: tuple[float, ...] | None = None
    goal: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.planner not in PLANNERS:
            raise UnknownNameError("planner", self.planner, PLANNERS)
        if self.validator is not None and self.validator not in VALIDATORS:
            raise UnknownNameError("validator", self.validator, VALIDATORS)
        if self.planner == "asbl" and self.validator == "discrete":
            raise InvalidArgumentError("planner asbl always checks exactly; planner sbl checks discretely")
        if self.planner == "sbl" and self.validator == "exact":
            raise InvalidArgumentError("planner sbl always checks discretely at the resolution; planner asbl "
                                       "checks exactly")
        if self.validator is None:
            object.__setattr__(self, "validator", "discrete" if self.planner == "sbl" else "exact")
        for name, what in (("resolution", "in (0, 1] (fraction of the maximum extent)"),
                           ("clearance", "in [0, 1] metres"), ("time_limit", "a positive number of seconds")):
            v = getattr(self, name)
            ok = not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v) and {
                "resolution": 0 < v <= 1, "clearance": 0 <= v <= 1, "time_limit": v > 0}[name]
            if not ok:
                raise InvalidArgumentError(f"{name} must be {what}, got {v!r}")
        for name, hi in (("seed", 2**63 - 1), ("smooth_steps", 2**31 - 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= hi:
                raise InvalidArgumentError(f"{name} must be an integer in [0, {hi}], got {v!r}")
        for name in ("start", "goal"):
            v = getattr(self, name)
            if v is None:
                continue
            try:
                q = tuple(float(x) for x in v)
            except (TypeError, ValueError):
                raise InvalidArgumentError(f"{name} must be a sequence of numbers, got {v!r}") from None
            if not q or not all(math.isfinite(x) for x in q):
                raise InvalidArgumentError(f"{name} must be a non-empty sequence of finite numbers, got {v!r}")
            object.__setattr__(self, name, q)

    def as_dict(self) -> dict:
        """The settings as JSON-compatible values (start/goal as lists)."""
        return {"planner": self.planner, "validator": self.validator, "resolution": self.resolution,
                "clearance": self.clearance, "time_limit": self.time_limit, "smooth_steps": self.smooth_steps,
                "start": None if self.start is None else list(self.start),
                "goal": None if self.goal is None else list(self.goal)}


@dataclass(frozen=True)
class QueryResult:
    """What :func:`run_query` returns.

    Attributes:
        document: the JSON-compatible record (module docstring).
        path: the final (smoothed) path as configurations, or None when no path was returned.
        world: the scene's world (the path's configurations are of it).
    """

    document: dict
    path: list[np.ndarray] | None
    world: object = field(repr=False)

    @property
    def exit_code(self) -> int:
        """:data:`EXIT_OK`, :data:`EXIT_NO_SOLUTION`, :data:`EXIT_INVALID_STATE` or :data:`EXIT_NOT_CERTIFIED`."""
        return self.document["exit_code"]

    @property
    def certified(self) -> bool:
        """True = an exact solution whose final path a fresh exact checker proved collision-free."""
        return self.document["certified"]

    def to_json(self) -> str:
        """:attr:`document` as JSON text (no trailing newline)."""
        return json.dumps(self.document, indent=1)

    def summary_lines(self) -> list[str]:
        """Human-readable lines on the query (:func:`summary_lines`)."""
        return summary_lines(self.document)


class _Ticker:
    """True at most once every ``interval`` seconds (for progress lines from hot loops)."""

    def __init__(self, interval: float):
        self.interval, self.next = interval, time.perf_counter() + interval

    def due(self) -> bool:
        now = time.perf_counter()
        if now < self.next:
            return False
        self.next = now + self.interval
        return True


def _counting_validator(si, world, clearance: float, progress: Callable[[str], None] | None, interval: float):
    ticker = _Ticker(interval)

    class CountingValidator(ExactMotionValidator):
        """The exact validator, accumulating pair queries and reporting progress."""

        pair_queries = 0

        def checkMotion(self, s1, s2) -> bool:  # noqa: N802 (OMPL's name)
            ok = super().checkMotion(s1, s2)
            if self.last_result is not None:
                self.pair_queries += self.last_result.stats.pair_queries
            if progress is not None and ticker.due():
                progress(f"motions checked {self.valid_count + self.invalid_count} "
                         f"({self.invalid_count} colliding), pair queries {self.pair_queries}")
            return ok

    return CountingValidator(si, world, clearance, cache_size=1 << 16)


def _status_name(status) -> str:
    st = status.getStatus() if hasattr(status, "getStatus") else status
    return getattr(st, "name", str(st))


def _configuration(scene, q, what: str) -> np.ndarray:
    names = scene.world.joint_names
    q = np.asarray(q, dtype=float)
    if q.shape != (len(names),):
        raise InvalidArgumentError(f"{what} has {q.size} numbers; scene {scene.name!r} has {len(names)} joints "
                                   f"({', '.join(names)})")
    return q


def _bounds_problem(scene, start: np.ndarray, goal: np.ndarray | None) -> tuple[str, str] | None:
    """``(status, message)`` when the start or goal is outside the scene's bounds."""
    lo, hi = np.asarray(scene.lower), np.asarray(scene.upper)
    names = scene.world.joint_names
    for what, q, status in (("start", start, "INVALID_START"), ("goal", goal, "INVALID_GOAL")):
        if q is None:
            continue
        bad = np.nonzero((q < lo - _BOUNDS_SLACK) | (q > hi + _BOUNDS_SLACK))[0]
        if bad.size:
            i = int(bad[0])
            return status, (f"{status}: {what}[{i}] ({names[i]}) = {q[i]:.6g} is outside the scene's bounds "
                            f"[{lo[i]:.6g}, {hi[i]:.6g}]")
    return None


def _explain_state(world, q, clearance: float) -> str | None:
    """Why a configuration cannot be a start/goal (None when no reason is found)."""
    if not world.is_valid(q):
        return "in collision"
    if clearance > 0 and not world.is_valid(q, clearance):
        return f"closer than the clearance ({clearance:g} m) to an obstacle"
    return None


def run_query(scene, settings: QuerySettings = QuerySettings(), *,  # noqa: B008 (frozen, immutable default)
              progress: Callable[[str], None] | None = None, progress_interval: float = 1.0) -> QueryResult:
    """Solve, audit and smooth one query on ``scene`` (module docstring).

    Args:
        scene: a :class:`scenes.Scene` (or an object with its attributes).
        settings: the query.
        progress: optional callable receiving progress lines (planner counters, phases), at most
            one every ``progress_interval`` seconds [s] while solving.

    Raises:
        InvalidArgumentError: a start/goal override whose length is not the scene's joint count.
    """
    if not isinstance(settings, QuerySettings):
        raise InvalidArgumentError(f"settings must be a QuerySettings, got {type(settings).__name__}")
    t_start = time.perf_counter()
    world = scene.world
    n = world.nq
    start = np.array(scene.start) if settings.start is None else _configuration(scene, settings.start, "start")
    goal_q = None if settings.goal is None else _configuration(scene, settings.goal, "goal")
    validator = settings.validator
    say = progress or (lambda text: None)
    ou.RNG.setSeed(int(settings.seed) + 1)              # OMPL refuses seed 0

    doc_settings = settings.as_dict()
    doc_settings["start"] = [float(x) for x in start]
    doc_settings["goal"] = ([float(x) for x in goal_q] if goal_q is not None
                            else None if scene.goal is None else [float(x) for x in scene.goal])
    doc = {"schema": SCHEMA, "scene": scene.name, "seed": int(settings.seed), "settings": doc_settings,
           "status": None, "solved": False, "certified": False, "exit_code": None, "message": None,
           "times": {}, "stats": {}, "path_length": {"before": None, "after": None}, "smoothing": None,
           "audit": None, "path": None, "raw_path": None}

    # Problem: the scene's bounds and goal; out-of-bounds start/goal are reported as OMPL would.
    ss = scene.make_setup("exact" if validator == "exact" and settings.planner != "sbl" else "discrete",
                          resolution=settings.resolution, clearance=settings.clearance)
    si = ss.getSpaceInformation()
    counting = None
    if PLANNERS[settings.planner] is not None and validator == "exact":
        counting = _counting_validator(si, world, settings.clearance, progress, progress_interval)
        si.setMotionValidator(counting)
    ss.clearStartStates()
    ss.setStartState(array_to_state(si, start))
    if goal_q is not None:
        ss.setGoalState(array_to_state(si, goal_q))

    invalid = _bounds_problem(scene, start, goal_q)
    if invalid is not None:
        status_name, message = invalid
        return _finish(settings, doc, world, status_name, message, None, None, say, t_start)

    config = ASBLConfig(seed=int(settings.seed), clearance=settings.clearance)
    if settings.planner == "asbl":
        planner = ASBL(si, checker=PathChecker(world, settings.clearance, cache_size=config.cache_size),
                       config=config)
    elif settings.planner == "sbl":
        planner = SBL(si, settings.resolution, config=config, world=world)
    else:
        planner = getattr(og, PLANNERS[settings.planner])(si)
    ours = isinstance(planner, SBLCore)
    if ours:
        def report(stats):
            say(f"milestones {stats.milestones_start}+{stats.milestones_goal}, bridges tested "
                f"{stats.bridges} ({stats.bridge_collisions + stats.edge_collisions} colliding), "
                f"pair queries {stats.pair_queries}, static probes {stats.probes}")
        planner.progress, planner.progress_interval = (None if progress is None else report), progress_interval
    ss.setPlanner(planner)
    say(f"planning on scene {scene.name!r} with {settings.planner} ({validator} checking), "
        f"up to {settings.time_limit:g} s")

    t0 = time.perf_counter()
    status = ss.solve(ob.timedPlannerTerminationCondition(float(settings.time_limit)))
    doc["times"]["solve"] = time.perf_counter() - t0
    status_name = _status_name(status)

    # Planner statistics
    if ours:
        stats = planner.last_stats.as_dict()
        stats["milestones"] = stats["milestones_start"] + stats["milestones_goal"]
        stats["segments_checked"] = stats["edges_tested"]
    else:
        data = ob.PlannerData(si)
        planner.getPlannerData(data)
        stats = {"milestones": int(data.numVertices()), "edges": int(data.numEdges())}
        if counting is not None:
            stats["segments_checked"] = counting.valid_count + counting.invalid_count
            stats["segments_colliding"] = counting.invalid_count
            stats["pair_queries"] = counting.pair_queries
        else:
            stats["segments_checked"] = int(si.getCheckedMotionCount())
    doc["stats"] = stats

    raw = None
    if status_name in ("EXACT_SOLUTION", "APPROXIMATE_SOLUTION") and ss.haveSolutionPath():
        p = ss.getSolutionPath()
        raw = [np.array(p.getState(i)[0:n], dtype=float) for i in range(p.getStateCount())]
    message = planner.last_error if ours else None
    if status_name in ("INVALID_START", "INVALID_GOAL"):
        q = start if status_name == "INVALID_START" else (goal_q if goal_q is not None else scene.goal)
        why = None if q is None else _explain_state(world, q, settings.clearance)
        if why is not None:
            message = f"{status_name}: the {status_name[8:].lower()} configuration is {why}"
    return _finish(settings, doc, world, status_name, message, raw, planner if ours else None, say, t_start)


def _finish(settings: QuerySettings, doc: dict, world, status_name: str, message: str | None,
            raw: list[np.ndarray] | None, planner, say: Callable[[str], None], t_start: float) -> QueryResult:
    """Audit (and smooth) the returned path and complete the document."""
    doc["status"] = status_name
    doc["message"] = message
    solved = status_name == "EXACT_SOLUTION" and raw is not None
    doc["solved"] = solved
    final = raw
    verdict = None
    if raw is not None:
        doc["raw_path"] = [[float(x) for x in q] for q in raw]
        doc["path_length"]["before"] = path_length(raw)
        if planner is not None and planner.last_audit is not None and planner.last_audit.fresh:
            verdict = planner.last_audit                      # audited inside solve, before reporting
            audit_time = planner.last_stats.audit_seconds
        else:   # no planner audit, or A-SBL's re-check through its own checker: the report's is fresh
            verdict = audit(world, raw, settings.clearance)
            audit_time = verdict.seconds
        if solved and verdict.valid and settings.smooth_steps > 0:
            say(f"smoothing ({settings.smooth_steps} steps)")
            sm = smooth(raw, PathChecker(world, settings.clearance), steps=settings.smooth_steps,
                        rng=np.random.default_rng(settings.seed))
            final = sm.path
            doc["smoothing"] = {"steps": sm.steps, "shortcuts": sm.shortcuts, "rejected": sm.rejected,
                                "stopped": sm.stopped, "seconds": sm.seconds,
                                "length_before": sm.length_before, "length_after": sm.length_after}
            doc["times"]["smooth"] = sm.seconds
            verdict = audit(world, final, settings.clearance)       # the path we report
            audit_time += verdict.seconds
        elif settings.smooth_steps > 0:
            doc["smoothing"] = {"skipped": "the path is not certified; only certified paths are smoothed"}
        doc["times"]["audit"] = audit_time
        doc["path_length"]["after"] = path_length(final)
        doc["path"] = [[float(x) for x in q] for q in final]
        doc["audit"] = verdict.as_dict()
    certified = bool(solved and verdict is not None and verdict.valid)
    doc["certified"] = certified
    if certified:
        code = EXIT_OK
    elif status_name in ("INVALID_START", "INVALID_GOAL"):
        code = EXIT_INVALID_STATE
    elif solved:
        code = EXIT_NOT_CERTIFIED
    else:
        code = EXIT_NO_SOLUTION
    doc["exit_code"] = code
    doc["times"]["total"] = time.perf_counter() - t_start
    return QueryResult(doc, None if final is None else [np.asarray(q, dtype=float) for q in final], world)


def summary_lines(doc: dict) -> list[str]:
    """Human-readable lines on a query document (:attr:`QueryResult.document`)."""
    s, st = doc["settings"], doc["stats"]
    lines = [f"scene {doc['scene']}, planner {s['planner']} ({s['validator']} checking"
             + (f", resolution {s['resolution']:g}" if s["validator"] == "discrete" else "")
             + f", clearance {s['clearance']:g} m), seed {doc['seed']}",
             f"status {doc['status']} in {doc['times'].get('solve', 0.0):.3f} s"]
    if doc["message"]:
        lines.append(f"message: {doc['message'].splitlines()[0]}")
    parts = []
    if "milestones" in st:
        parts.append(f"milestones {st['milestones']}")
    if "segments_checked" in st:
        parts.append(f"segments checked {st['segments_checked']}")
    if "pair_queries" in st:
        parts.append(f"pair queries {st['pair_queries']}")
    if st.get("probes"):
        parts.append(f"static probes {st['probes']}")
    if parts:
        lines.append(", ".join(parts))
    length = doc["path_length"]
    if length["before"] is not None:
        lines.append(f"path: {len(doc['path'])} configurations, length {length['before']:.4g} -> "
                     f"{length['after']:.4g}" + (" (smoothed)" if doc["smoothing"] and "steps" in doc["smoothing"]
                                                 else ""))
    if doc["audit"] is not None:
        a = doc["audit"]
        if a["valid"]:
            lines.append(f"audit: CERTIFIED collision-free by a fresh exact checker ({a['n_segments']} segments, "
                         f"clearance {a['clearance']:g} m)")
        else:
            kind = {True: "touches an obstacle", False: "comes closer than the clearance",
                    None: "collides"}[a["contact"]]
            lines.append(f"audit: REJECTED: segment {a['segment']} {kind}"
                         + (f" ({a['pair'][0]} / {a['pair'][1]})" if a["pair"] else ""))
    lines.append(f"exit code {doc['exit_code']}" + (" (certified exact solution)" if doc["certified"] else ""))
    return lines

