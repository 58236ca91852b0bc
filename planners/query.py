"""Run one planning query on a scene and certify the path: ``ompl-exact plan``.

    ompl-exact plan --scene cage --planner asbl --time 30 --seed 1 --smooth 200 \\
        --out path.json --html view.html

Planners: ``asbl`` (SBL with the exact checker), ``sbl`` (the same with discrete checking at
``--resolution``) and OMPL's geometric planners (``rrtconnect``, ``prm``, ``kpiece``, ...) with the
motion validator chosen by ``--validator`` (``exact``: :class:`~ompl_exact.ExactMotionValidator`;
``discrete``: OMPL's DiscreteMotionValidator at ``--resolution``). Whatever produced it, the path is
re-checked by a fresh exact checker (:func:`planners.audit`) before it counts as a solution, and
again after ``--smooth`` (the smoother certifies every shortcut with the exact checker).

Exit codes: 0 = certified exact solution; 1 = no solution (time-out, approximate solution,
planner crash); 2 = bad input (unknown scene/planner/validator, bad values, unwritable output
path; printed as one error line); 3 = invalid start or goal (INVALID_START / INVALID_GOAL);
4 = a path was returned but the exact checker rejects it (not certified).

JSON written by ``--out`` (``"schema": "ompl-exact/plan/1"``)::

    {"schema", "scene", "seed", "settings": {planner, validator, resolution, clearance, time_limit,
     smooth_steps, start, goal}, "status" (OMPL status name, e.g. "EXACT_SOLUTION"), "solved",
     "certified", "exit_code", "message", "times": {solve, smooth, audit, total} [s],
     "stats": {...planner counters...}, "path_length": {before, after} [c-space units],
     "smoothing": {...} | null, "audit": {...} | null, "path": [[q0...], ...] | null,
     "raw_path": [[...]] | null}

``path`` is the final (smoothed) path, ``raw_path`` the planner's. ``--certificate OUT.json``
writes the replayable certificate of ``path`` (:func:`ompl_exact.certify`; check it with
``ompl-exact verify --scene NAME OUT.json``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from ompl_exact.errors import InvalidArgumentError, UnknownNameError

__all__ = ["add_arguments", "run", "PLANNERS", "VALIDATORS", "EXIT_OK", "EXIT_NO_SOLUTION", "EXIT_BAD_INPUT",
           "EXIT_INVALID_STATE", "EXIT_NOT_CERTIFIED", "SCHEMA"]

SCHEMA = "ompl-exact/plan/1"

EXIT_OK = 0
EXIT_NO_SOLUTION = 1
EXIT_BAD_INPUT = 2
EXIT_INVALID_STATE = 3
EXIT_NOT_CERTIFIED = 4

#: --planner name -> OMPL class name (None = ours).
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

VALIDATORS = ("exact", "discrete")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``ompl-exact plan`` (see the module docstring)."""
    parser.add_argument("--scene", required=True, metavar="NAME",
                        help="built-in scene name (see 'ompl-exact scenes') or scene file (.toml)")
    parser.add_argument("--planner", default="asbl", metavar="NAME",
                        help=f"planner: {', '.join(PLANNERS)} (default asbl)")
    parser.add_argument("--validator", default=None, metavar="NAME",
                        help="motion validator of OMPL planners: exact (default) or discrete; asbl is always "
                             "exact, sbl always discrete")
    parser.add_argument("--resolution", type=float, default=0.01, metavar="EPS",
                        help="discrete checking resolution, fraction of the space's maximum extent "
                             "(OMPL's meaning; default 0.01)")
    parser.add_argument("--clearance", type=float, default=1e-3, metavar="DELTA",
                        help="exact checker clearance delta in metres (default 0.001)")
    parser.add_argument("--time", type=float, default=10.0, metavar="S", help="planning time limit in seconds")
    parser.add_argument("--seed", type=int, default=0, metavar="N", help="random seed (default 0)")
    parser.add_argument("--smooth", type=int, default=0, metavar="STEPS",
                        help="shortcut-smoothing steps after planning (default 0 = none)")
    parser.add_argument("--start", default=None, metavar="Q",
                        help="start configuration overriding the scene's, comma-separated")
    parser.add_argument("--goal", default=None, metavar="Q",
                        help="goal configuration overriding the scene's, comma-separated")
    parser.add_argument("--out", default=None, metavar="PATH.json", help="write the result as JSON")
    parser.add_argument("--html", default=None, metavar="VIEW.html",
                        help="write a self-contained HTML page animating the path")
    parser.add_argument("--certificate", default=None, metavar="OUT.json",
                        help="write the certificate of the returned path (ompl_exact.certify; replay with "
                             "ompl-exact verify)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


# ---------------------------------------------------------------------------- input checks
def _check_args(args) -> None:
    if args.planner not in PLANNERS:
        raise UnknownNameError("planner", args.planner, PLANNERS)
    if args.validator is not None and args.validator not in VALIDATORS:
        raise UnknownNameError("validator", args.validator, VALIDATORS)
    if args.planner == "asbl" and args.validator == "discrete":
        raise InvalidArgumentError("--planner asbl always checks exactly; use --planner sbl for discrete checking")
    if args.planner == "sbl" and args.validator == "exact":
        raise InvalidArgumentError("--planner sbl always checks discretely at --resolution; use --planner asbl "
                                   "for exact checking")
    if not (math.isfinite(args.time) and args.time > 0):
        raise InvalidArgumentError(f"--time must be a positive number of seconds, got {args.time!r}")
    if not (math.isfinite(args.resolution) and 0 < args.resolution <= 1):
        raise InvalidArgumentError(f"--resolution must be in (0, 1] (fraction of the maximum extent), "
                                   f"got {args.resolution!r}")
    if not (math.isfinite(args.clearance) and 0 <= args.clearance <= 1):
        raise InvalidArgumentError(f"--clearance must be in [0, 1] metres, got {args.clearance!r}")
    if args.seed < 0:
        raise InvalidArgumentError(f"--seed must be >= 0, got {args.seed}")
    if args.smooth < 0:
        raise InvalidArgumentError(f"--smooth must be >= 0 steps, got {args.smooth}")
    for opt in ("out", "html", "certificate"):
        path = getattr(args, opt)
        if path is not None:
            _check_writable(f"--{opt}", path)


def _check_writable(option: str, path: str) -> None:
    p = Path(path)
    if p.is_dir():
        raise InvalidArgumentError(f"{option} {path!r} is a directory, expected a file path")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InvalidArgumentError(f"{option} {path!r}: directory {str(parent)!r} does not exist")
    if (p.exists() and not os.access(p, os.W_OK)) or not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidArgumentError(f"{option} {path!r} is not writable")


def _parse_q(text: str, what: str, n: int) -> np.ndarray:
    try:
        q = np.array([float(x) for x in text.replace(",", " ").split()], dtype=float)
    except ValueError:
        raise InvalidArgumentError(f"--{what} must be {n} comma-separated numbers, got {text!r}") from None
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise InvalidArgumentError(f"--{what} must be {n} finite comma-separated numbers, got {text!r}")
    return q


# ---------------------------------------------------------------------------- helpers
def _status_name(status) -> str:
    st = status.getStatus() if hasattr(status, "getStatus") else status
    return getattr(st, "name", str(st))


class _Progress:
    """Progress lines on stderr, at most one per second."""

    def __init__(self, quiet: bool, t0: float):
        self.quiet, self.t0, self.next = quiet, t0, t0 + 1.0

    def due(self) -> bool:
        now = time.perf_counter()
        if self.quiet or now < self.next:
            return False
        self.next = now + 1.0
        return True

    def line(self, text: str) -> None:
        if not self.quiet:
            print(f"[{time.perf_counter() - self.t0:7.1f} s] {text}", file=sys.stderr, flush=True)


def _counting_validator(si, world, clearance, progress: _Progress):
    from ompl_exact.validator import ExactMotionValidator

    class CountingValidator(ExactMotionValidator):
        """The exact validator, accumulating pair queries and printing progress."""

        pair_queries = 0

        def checkMotion(self, s1, s2) -> bool:  # noqa: N802
            ok = super().checkMotion(s1, s2)
            if self.last_result is not None:
                self.pair_queries += self.last_result.stats.pair_queries
            if progress.due():
                progress.line(f"motions checked {self.valid_count + self.invalid_count} "
                              f"({self.invalid_count} colliding), pair queries {self.pair_queries}")
            return ok

    return CountingValidator(si, world, clearance, cache_size=1 << 16)


def _frames(path: list[np.ndarray], max_frames: int = 300, witness=None):
    """Configurations along the path for the viewer, evenly spaced in c-space arc length, with
    the segment each lies on; with a witness ``(segment, t, q)`` its configuration is one of
    them. Returns ``(frames, (segment, t) of each, witness_frame)``."""
    P = np.asarray(path, dtype=float)
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1) if len(P) > 1 else np.zeros(0)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if len(P) == 1 or cum[-1] == 0:
        return [P[0]], [(0, 0.0)], (0 if witness is not None else None)
    out, where = [], []
    for s_ in np.linspace(0.0, cum[-1], max(max_frames, len(P))):
        i = min(int(np.searchsorted(cum, s_, side="right")) - 1, len(P) - 2)
        u = 0.0 if seg[i] == 0 else (s_ - cum[i]) / seg[i]
        u = min(max(u, 0.0), 1.0)
        out.append(P[i] + u * (P[i + 1] - P[i]))
        where.append((i, u))
    k = None
    if witness is not None:
        i, t, q = witness
        k = int(np.searchsorted(np.linspace(0.0, cum[-1], len(out)), cum[i] + t * seg[i]))
        out.insert(k, np.asarray(q, dtype=float))
        where.insert(k, (i, t))
    return out, where, k


def _clearance_at(entries: np.ndarray, u: float) -> float:
    """Lower bound [m] on every pair's distance at segment parameter ``u`` from certificate
    entries (rows ``pair, t_a, t_b, λ, ref_t, ref_len, η_a, η_b``)."""
    e = entries[(entries[:, 1] <= u) & (u <= entries[:, 2])]
    return float(np.min(0.5 * (e[:, 6] + e[:, 7] - e[:, 3]))) if len(e) else 0.0


def write_view(path: str, world, configurations: list[np.ndarray], title: str, info: str,
               certificate=None) -> Path:
    """Write the HTML viewer for ``configurations`` of ``world`` (see :mod:`ompl_exact.viewer`),
    the camera framed on the robots over the path. With a :class:`~ompl_exact.PathCertificate` of
    that path: a collision opens paused at the witness with its two bodies in red; a certified
    path shows its clearance lower bound [mm] along the path under the scrub bar: at each frame
    the smallest, over the pairs, of ``(η_a + η_b − λ)/2`` of the certificate entry covering it."""
    from ompl_exact.viewer import ViewerBody, tessellate, write_html

    geoms = world.collision_model.geometryObjects
    bodies = []
    for body, go in zip(world.bodies, geoms):
        V, F = tessellate(go.geometry)
        color = (0.62, 0.64, 0.68) if body.owner is None else (0.93, 0.55, 0.18)
        bodies.append(ViewerBody(body.name, V, F, color))
    w = None if certificate is None or certificate.free else certificate.witness
    frames, where, start = _frames(configurations, witness=None if w is None else (w.segment, w.t, w.q))
    P = np.empty((len(frames), len(bodies), 4, 4))
    for t, q in enumerate(frames):
        for k, M in enumerate(world.placements(q)):
            P[t, k] = M.homogeneous
    names = [b.name for b in world.bodies]
    robots = [k for k, b in enumerate(world.bodies) if b.owner is not None]
    extra = {}
    if w is not None:
        extra = {"start_frame": start, "highlight": [names.index(n) for n in w.pair]}
    elif certificate is not None and certificate.entries:
        extra = {"plot": [1e3 * _clearance_at(certificate.entries[i], u) for i, u in where],
                 "plot_label": "clearance lower bound [mm]"}
    return write_html(path, bodies, P, title=title, info=info, focus=robots or None, **extra)


# ---------------------------------------------------------------------------- the command
def run(args) -> int:
    """Run ``ompl-exact plan``; returns the exit code (module docstring)."""
    t_start = time.perf_counter()
    _check_args(args)

    import scenes                                   # noqa: PLC0415 (heavy imports after the checks)
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    import planners
    from ompl_exact.path import PathChecker
    from ompl_exact.validator import array_to_state

    scene = scenes.load(args.scene)
    world = scene.world
    n = world.nq
    start = _parse_q(args.start, "start", n) if args.start is not None else np.array(scene.start)
    goal_q = _parse_q(args.goal, "goal", n) if args.goal is not None else None
    validator = args.validator or ("discrete" if args.planner == "sbl" else "exact")
    progress = _Progress(args.quiet, t_start)

    if not args.quiet:
        ou.setLogLevel(ou.LOG_WARN)
    else:
        ou.setLogLevel(ou.LOG_ERROR)
    ou.RNG.setSeed(int(args.seed) + 1)              # OMPL refuses seed 0

    settings = {
        "planner": args.planner, "validator": validator, "resolution": args.resolution,
        "clearance": args.clearance, "time_limit": args.time, "smooth_steps": args.smooth,
        "start": [float(x) for x in start],
        "goal": ([float(x) for x in goal_q] if goal_q is not None
                 else None if scene.goal is None else [float(x) for x in scene.goal]),
    }
    result = {"schema": SCHEMA, "scene": scene.name, "seed": int(args.seed), "settings": settings,
              "status": None, "solved": False, "certified": False, "exit_code": None, "message": None,
              "times": {}, "stats": {}, "path_length": {"before": None, "after": None}, "smoothing": None,
              "audit": None, "path": None, "raw_path": None}

    # Problem: the scene's bounds and goal; out-of-bounds start/goal are reported as OMPL would.
    ss = scene.make_setup("exact" if validator == "exact" and args.planner != "sbl" else "discrete",
                          resolution=args.resolution, clearance=args.clearance)
    si = ss.getSpaceInformation()
    counting = None
    if PLANNERS[args.planner] is not None and validator == "exact":
        counting = _counting_validator(si, world, args.clearance, progress)
        si.setMotionValidator(counting)
    ss.clearStartStates()
    ss.setStartState(array_to_state(si, start))
    if goal_q is not None:
        ss.setGoalState(array_to_state(si, goal_q))

    invalid = _bounds_problem(scene, start, goal_q)
    if invalid is not None:
        status_name, message = invalid
        return _finish(args, result, scene, world, status_name, message, None, None, None, progress, t_start)

    config = planners.ASBLConfig(seed=int(args.seed), clearance=args.clearance)
    if args.planner == "asbl":
        planner = planners.ASBL(si, checker=PathChecker(world, args.clearance, cache_size=config.cache_size),
                                config=config)
    elif args.planner == "sbl":
        planner = planners.SBL(si, args.resolution, config=config, world=world)
    else:
        planner = getattr(og, PLANNERS[args.planner])(si)
    ours = isinstance(planner, planners.SBLCore)
    if ours:
        def report(stats):
            progress.line(f"milestones {stats.milestones_start}+{stats.milestones_goal}, bridges tested "
                          f"{stats.bridges} ({stats.bridge_collisions + stats.edge_collisions} colliding), "
                          f"pair queries {stats.pair_queries}, static probes {stats.probes}")
        planner.progress, planner.progress_interval = (None if args.quiet else report), 1.0
    ss.setPlanner(planner)
    progress.line(f"planning on scene {scene.name!r} with {args.planner} ({validator} checking), "
                  f"up to {args.time:g} s")

    t0 = time.perf_counter()
    status = ss.solve(ob.timedPlannerTerminationCondition(float(args.time)))
    result["times"]["solve"] = time.perf_counter() - t0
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
    result["stats"] = stats

    raw = None
    if status_name in ("EXACT_SOLUTION", "APPROXIMATE_SOLUTION") and ss.haveSolutionPath():
        p = ss.getSolutionPath()
        raw = [np.array(p.getState(i)[0:n], dtype=float) for i in range(p.getStateCount())]
    message = planner.last_error if ours else None
    if status_name in ("INVALID_START", "INVALID_GOAL"):
        q = start if status_name == "INVALID_START" else (goal_q if goal_q is not None else scene.goal)
        why = None if q is None else _explain_state(world, q, args.clearance)
        if why is not None:
            message = f"{status_name}: the {status_name[8:].lower()} configuration is {why}"
    return _finish(args, result, scene, world, status_name, message, raw, planner if ours else None, ss,
                   progress, t_start)


def _explain_state(world, q, clearance: float) -> str | None:
    """Why a configuration cannot be a start/goal (None when no reason is found)."""
    if not world.is_valid(q):
        return "in collision"
    if clearance > 0 and not world.is_valid(q, clearance):
        return f"closer than the clearance ({clearance:g} m) to an obstacle"
    return None


def _bounds_problem(scene, start, goal_q):
    lo, hi = np.asarray(scene.lower), np.asarray(scene.upper)
    names = scene.world.joint_names
    for what, q, status in (("start", start, "INVALID_START"), ("goal", goal_q, "INVALID_GOAL")):
        if q is None:
            continue
        bad = np.nonzero((q < lo - 1e-9) | (q > hi + 1e-9))[0]
        if bad.size:
            i = int(bad[0])
            return status, (f"{status}: {what}[{i}] ({names[i]}) = {q[i]:.6g} is outside the scene's bounds "
                            f"[{lo[i]:.6g}, {hi[i]:.6g}]")
    return None


def _finish(args, result, scene, world, status_name, message, raw, planner, ss, progress, t_start) -> int:
    import planners

    result["status"] = status_name
    result["message"] = message
    solved = status_name == "EXACT_SOLUTION" and raw is not None
    result["solved"] = solved
    final = raw
    verdict = None
    if raw is not None:
        result["raw_path"] = [[float(x) for x in q] for q in raw]
        result["path_length"]["before"] = planners.path_length(raw)
        if planner is not None and planner.last_audit is not None and planner.last_audit.fresh:
            verdict = planner.last_audit                      # audited inside solve, before reporting
            audit_time = planner.last_stats.audit_seconds
        else:   # no planner audit, or A-SBL's re-check through its own checker: the report's is fresh
            verdict = planners.audit(world, raw, args.clearance)
            audit_time = verdict.seconds
        if solved and verdict.valid and args.smooth > 0:
            from ompl_exact.path import PathChecker
            progress.line(f"smoothing ({args.smooth} steps)")
            sm = planners.smooth(raw, PathChecker(world, args.clearance), steps=args.smooth,
                                 rng=np.random.default_rng(args.seed))
            final = sm.path
            result["smoothing"] = {"steps": sm.steps, "shortcuts": sm.shortcuts, "rejected": sm.rejected,
                                   "stopped": sm.stopped, "seconds": sm.seconds,
                                   "length_before": sm.length_before, "length_after": sm.length_after}
            result["times"]["smooth"] = sm.seconds
            verdict = planners.audit(world, final, args.clearance)       # the path we report
            audit_time += verdict.seconds
        elif args.smooth > 0 and raw is not None:
            result["smoothing"] = {"skipped": "the path is not certified; only certified paths are smoothed"}
        result["times"]["audit"] = audit_time
        result["path_length"]["after"] = planners.path_length(final)
        result["path"] = [[float(x) for x in q] for q in final]
        result["audit"] = verdict.as_dict()
    certified = bool(solved and verdict is not None and verdict.valid)
    result["certified"] = certified
    if certified:
        code = EXIT_OK
    elif status_name in ("INVALID_START", "INVALID_GOAL"):
        code = EXIT_INVALID_STATE
    elif solved:
        code = EXIT_NOT_CERTIFIED
    else:
        code = EXIT_NO_SOLUTION
    result["exit_code"] = code
    result["times"]["total"] = time.perf_counter() - t_start

    _print_summary(result, args)
    if args.out is not None:
        try:
            with open(args.out, "w", encoding="utf-8") as fh:
                json.dump(result, fh, indent=1)
                fh.write("\n")
        except OSError as exc:
            raise InvalidArgumentError(f"--out {args.out!r}: cannot write: {exc.strerror or exc}") from exc
    cert = None
    if getattr(args, "certificate", None) is not None:
        if final is None:
            progress.line("no path returned: no certificate written")
        else:
            from ompl_exact.certify import certify

            cert = certify(world, final, args.clearance)
            try:
                Path(args.certificate).write_text(cert.to_json() + "\n", encoding="utf-8")
            except OSError as exc:
                raise InvalidArgumentError(f"--certificate {args.certificate!r}: cannot write: "
                                           f"{exc.strerror or exc}") from exc
            progress.line(f"certificate written to {args.certificate} ({'free' if cert.free else 'colliding'})")
    if args.html is not None:
        configurations = final if final is not None else [np.array(result["settings"]["start"])]
        info = _summary_lines(result)
        try:
            write_view(args.html, world, configurations, f"{scene.name}: {args.planner}", "\n".join(info),
                       certificate=cert)
        except OSError as exc:
            raise InvalidArgumentError(f"--html {args.html!r}: cannot write: {exc.strerror or exc}") from exc
    return code


def _summary_lines(result) -> list[str]:
    s, st = result["settings"], result["stats"]
    lines = [f"scene {result['scene']}, planner {s['planner']} ({s['validator']} checking"
             + (f", resolution {s['resolution']:g}" if s["validator"] == "discrete" else "")
             + f", clearance {s['clearance']:g} m), seed {result['seed']}",
             f"status {result['status']} in {result['times'].get('solve', 0.0):.3f} s"]
    if result["message"]:
        lines.append(f"message: {result['message'].splitlines()[0]}")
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
    L = result["path_length"]
    if L["before"] is not None:
        lines.append(f"path: {len(result['path'])} configurations, length {L['before']:.4g} -> {L['after']:.4g}"
                     + (" (smoothed)" if result["smoothing"] and "steps" in result["smoothing"] else ""))
    if result["audit"] is not None:
        a = result["audit"]
        if a["valid"]:
            lines.append(f"audit: CERTIFIED collision-free by a fresh exact checker ({a['n_segments']} segments, "
                         f"clearance {a['clearance']:g} m)")
        else:
            kind = {True: "touches an obstacle", False: "comes closer than the clearance",
                    None: "collides"}[a["contact"]]
            lines.append(f"audit: REJECTED: segment {a['segment']} {kind}"
                         + (f" ({a['pair'][0]} / {a['pair'][1]})" if a["pair"] else ""))
    lines.append(f"exit code {result['exit_code']}" + (" (certified exact solution)" if result["certified"] else ""))
    return lines


def _print_summary(result, args) -> None:
    print("\n".join(_summary_lines(result)))
