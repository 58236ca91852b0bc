"""Experiment ``planners`` (paper Table 4, §4.2): SBL(ε) vs A-SBL, and OMPL's planners with the
exact and with the discrete motion validator, through ``ompl.tools.Benchmark``.

Planner configurations (``planners`` parameter; names as they appear in the logs, prefixed
``geometric_`` by OMPL):

* ``ASBL`` — :class:`planners.ASBL` (exact :class:`~ompl_exact.PathChecker`, δ = ``clearance``);
* ``SBL`` — :class:`planners.SBL` at the discrete resolution ε (same code, discrete checker);
* ``P[exact]`` / ``P[discrete]`` for P in RRTConnect, PRM, KPIECE1, BITstar — OMPL's planner on a
  SimpleSetup with :class:`~ompl_exact.ExactMotionValidator` / OMPL's DiscreteMotionValidator at ε.

ε is the resolution a user would need on the scene: taken from ``free-segments.json`` in the
output directory when it is there (Table 3's needed ε, same absolute step in radians), else OMPL's
default 0.01 (``resolution`` parameter: ``"auto"``, ``"rule"`` — the paper's ε rule per scene,
:data:`ompl_exact_bench.planners_compare.RULE_EPS` — or a number, OMPL's fraction of the maximum extent of
the planning space). The report's "time to a certified path" table (:mod:`ompl_exact_bench.planners_compare`)
marks the fastest configuration per scene. Every planner stops at its first solution (path-length objective
with an infinite cost threshold: BITstar and PRM would otherwise use the whole time limit), as SBL
does; ``simplify`` is off (the returned path is the planner's).

One trial = one (scene, planner configuration) with ``n`` runs of ``ompl.tools.Benchmark``, in a
**fresh Python process** (``python -m ompl_exact_bench.planners_table``) seeded with
``ompl.util.RNG.setSeed`` (OMPL's seed can be set once per process only; every configuration of a
scene gets the same seeds, :func:`trial_seeds`), so trials are isolated whatever the executor; a
crash of a planner ends only its trial. After every run the returned path is re-checked by
:func:`planners.audit` (a fresh exact checker without cache): *certified* (free with clearance δ)
and *no contact (exact)* (free at the 10 µm margin). Both are the exact
checker's own proofs, not an independent judge; "closer than δ" and "in contact" are different
verdicts and are reported in separate columns. An OMPL planner with the exact validator gets its
validator's checker built here (A-SBL's settings, cache included), and its path is also
re-checked through that checker (:func:`planners.recheck`, ``recheck_s``), as A-SBL re-checks its
own by default.

The per-trial logs are merged into one standard OMPL benchmark log per scene
(``planners-SCENE.log``: one experiment, all configurations as planners), and
``ompl_benchmark_statistics`` (installed with the ompl wheel) turns them into a Planner Arena
database ``planners.db``; the audit verdicts are added to its ``runs`` table as columns
``exact_audit_certified`` and ``really_collision_free`` (1/0, NULL when no path was returned).
"""

from __future__ import annotations

import json
import math
import os
import re
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ompl_exact.errors import InvalidArgumentError, UnknownNameError

from . import paper, planners_compare, report
from .executors import Task, item_seed
from .experiments import Context, Experiment, load_scene

__all__ = ["EXPERIMENTS", "PlannersTable", "run_trial", "trial_seeds", "CONFIGS", "merge_logs", "build_database",
           "split_log"]

OMPL_PLANNERS = ("RRTConnect", "PRM", "KPIECE1", "BITstar")

#: configuration name -> (planner, validator)
CONFIGS = {"ASBL": ("ASBL", "exact"), "SBL": ("SBL", "discrete")}
for _p in OMPL_PLANNERS:
    CONFIGS[f"{_p}[exact]"] = (_p, "exact")
    CONFIGS[f"{_p}[discrete]"] = (_p, "discrete")


# ---------------------------------------------------------------------------- in the child process
def _child(spec: dict) -> dict:
    """One trial: ``spec['runs']`` Benchmark runs of one configuration (executed in a fresh process)."""
    from ompl import base as ob  # noqa: PLC0415
    from ompl import geometric as og  # noqa: PLC0415
    from ompl import tools as ot  # noqa: PLC0415
    from ompl import util as ou  # noqa: PLC0415

    import planners  # noqa: PLC0415
    import scenes  # noqa: PLC0415
    from ompl_exact.path import PathChecker  # noqa: PLC0415
    from ompl_exact.validator import ExactMotionValidator  # noqa: PLC0415

    ou.setLogLevel(ou.LOG_ERROR)
    ou.RNG.setSeed(int(spec["ompl_seed"]))
    scene = scenes.load(spec["scene"])
    world = scene.world
    kind, validator = CONFIGS[spec["config"]]
    clearance = float(spec["clearance"])
    ss = scene.make_setup(validator, resolution=float(spec["setup_resolution"]), clearance=clearance)
    si = ss.getSpaceInformation()
    obj = ob.PathLengthOptimizationObjective(si)
    obj.setCostThreshold(ob.Cost(math.inf))   # any solution satisfies: stop at the first one
    ss.setOptimizationObjective(obj)
    cfg = planners.ASBLConfig(seed=int(spec["planner_seed"]), clearance=clearance)
    exact_checker = None        # the exact checker of an OMPL planner's validator (for recheck)
    if kind == "ASBL":
        planner = planners.ASBL(si, checker=PathChecker(world, clearance, cache_size=cfg.cache_size), config=cfg)
    elif kind == "SBL":
        planner = planners.SBL(si, float(spec["resolution"]), config=cfg, world=world)
    else:
        planner = getattr(og, kind)(si)
        if validator == "exact":    # the same checker settings as A-SBL's, kept here for recheck
            exact_checker = PathChecker(world, clearance, cache_size=cfg.cache_size)
            motion_validator = ExactMotionValidator(si, exact_checker)
            si.setMotionValidator(motion_validator)
    planner.setName(spec["config"])
    bench = ot.Benchmark(ss, spec["scene"])
    bench.addExperimentParameter("discrete_resolution", "REAL", repr(float(spec["setup_resolution"])))
    bench.addExperimentParameter("discrete_step_rad", "REAL", repr(float(spec["eps_rad"])))
    bench.addExperimentParameter("clearance", "REAL", repr(clearance))
    backend = PathChecker(world, clearance, cache_size=0).backend      # what "exact" runs on here
    bench.addExperimentParameter("exact_backend", "TEXT", backend)
    bench.addPlanner(planner)
    runs: list[dict] = []
    n = world.nq

    def post(p, run) -> None:
        props = run.to_dict() if hasattr(run, "to_dict") else {}
        entry = {"status": props.get("status ENUM"), "time_s": _float(props.get("time REAL")),
                 "solved": props.get("solved BOOLEAN") == "1", "path_vertices": 0, "certified": None,
                 "collision_free": None, "audit_s": None, "pair": None}
        pdef = p.getProblemDefinition()
        if pdef is not None and pdef.hasExactSolution():
            path = pdef.getSolutionPath()
            qs = [np.array(path.getState(i)[0:n], dtype=float) for i in range(path.getStateCount())]
            if exact_checker is not None:
                entry["recheck_s"] = planners.recheck(exact_checker, qs).seconds
            a = planners.audit(world, qs, clearance=clearance)
            entry.update(path_vertices=len(qs), certified=bool(a.valid),
                         collision_free=bool(a.valid or a.contact is False), audit_s=a.seconds,
                         pair=list(a.pair) if a.pair else None, length=float(path.length()))
        runs.append(entry)

    bench.setPostRunEvent(post)
    req = ot.Request(float(spec["time_limit"]), float(spec["max_memory"]), int(spec["runs"]))
    req.displayProgress = False
    req.saveConsoleOutput = False
    req.simplify = False
    t0 = time.perf_counter()
    bench.benchmark(req)
    elapsed = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "run.log"
        bench.saveResultsToFile(str(log))
        text = log.read_text()
    # Drop the references held by Python objects before the interpreter exits (clean nanobind exit).
    bench.setPostRunEvent(lambda p, r: None)
    del bench, planner, ss, si, obj
    return {"runs": runs, "log": text, "seconds": elapsed, "backend": backend}


def _float(x) -> float | None:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _repo_root() -> str:
    return str(Path(__file__).resolve().parents[2])


def trial_seeds(seed: int, experiment: str, scene: str) -> tuple[int, int]:
    """(OMPL seed, SBL planners' seed) of every configuration's trial on ``scene``.

    The same for every configuration, and independent of its place in the list: each planner's
    runs start from the same seeds, so a planner's figures do not depend on the list it was run in
    and two planners of one run answer the same queries (seeds derived from a configuration's
    index would make the comparison one of queries as much as of planners)."""
    ss = item_seed(seed, experiment, scene, 0, "planner runs")
    s1, s2 = (int(x) for x in ss.generate_state(2, dtype=np.uint32))
    return 1 + s1 % (2**31 - 2), s2


def run_trial(task: Task) -> dict:
    """Run one (scene, configuration) trial in a fresh process; records are the runs."""
    p = task.params
    config = p["planners"][task.index]
    eps = p["resolutions"][task.scene]
    ompl_seed, planner_seed = trial_seeds(task.seed, task.experiment, task.scene)
    spec = {"scene": task.scene, "config": config, "runs": task.items[1] - task.items[0],
            "time_limit": p["time_limit"], "max_memory": p["max_memory"], "clearance": p["clearance"],
            "resolution": eps["resolution"], "setup_resolution": eps["setup_resolution"], "eps_rad": eps["rad"],
            "ompl_seed": ompl_seed, "planner_seed": planner_seed}
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([_repo_root(), *([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])])
    limit = spec["runs"] * (float(p["time_limit"]) + 60.0) + 120.0
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        inp, outp = Path(tmp) / "spec.json", Path(tmp) / "result.json"
        inp.write_text(json.dumps(spec))
        try:
            proc = subprocess.run([sys.executable, "-m", "ompl_exact_bench.planners_table", str(inp), str(outp)],
                                  env=env, capture_output=True, text=True, timeout=limit)
            code, err = proc.returncode, proc.stderr
        except subprocess.TimeoutExpired as exc:
            code, err = "timeout", (exc.stderr or b"").decode() if isinstance(exc.stderr, bytes) else (exc.stderr or "")
        result = json.loads(outp.read_text()) if outp.exists() else None
    wall = time.perf_counter() - t0
    if result is None:
        tail = "\n".join(ln for ln in (err or "").splitlines() if "leaked" not in ln)[-2000:]
        return {"records": [{"item": i, "data": {"config": config, "run": i},
                             "timing": {"crashed": True, "solved": False, "time_s": None, "certified": None,
                                        "collision_free": None}}
                            for i in range(*task.items)],
                "attachments": {"log": None, "error": f"child process ended with {code}: {tail}", "wall_s": wall}}
    recs = []
    for i, run in zip(range(*task.items), result["runs"]):
        recs.append({"item": i, "data": {"config": config, "run": i, "ompl_seed": spec["ompl_seed"],
                                         "planner_seed": spec["planner_seed"]},
                     "timing": dict(run, crashed=False)})
    return {"records": recs, "attachments": {"log": result["log"], "error": None, "wall_s": wall,
                                             "bench_s": result["seconds"], "backend": result.get("backend")}}


# ---------------------------------------------------------------------------- logs and database
def split_log(text: str) -> tuple[list[str], list[list[str]]]:
    """(header lines up to the planner count, [planner block lines]) of an OMPL benchmark log."""
    lines = text.splitlines()
    k = next(i for i, ln in enumerate(lines) if re.fullmatch(r"\d+ planners", ln.strip()))
    header, count = lines[:k], int(lines[k].split()[0])
    blocks, i = [], k + 1
    for _ in range(count):
        start = i
        i += 1                                                  # planner name
        i += 1 + int(lines[i].split()[0])                       # common properties
        i += 1 + int(lines[i].split()[0])                       # run properties
        i += 1 + int(lines[i].split()[0])                       # runs
        if lines[i].strip() != ".":                             # progress properties, their runs
            i += 1 + int(lines[i].split()[0])
            i += 1 + int(lines[i].split()[0])
        if lines[i].strip() != ".":
            raise ValueError(f"malformed benchmark log near line {i + 1}: {lines[i]!r}")
        i += 1
        blocks.append(lines[start:i])
    return header, blocks


def merge_logs(texts: list[str]) -> str:
    """One log with the planners of every fragment (header of the first, total time summed)."""
    header, blocks, total = None, [], 0.0
    for t in texts:
        h, b = split_log(t)
        for line in h:
            if line.endswith("seconds spent to collect the data"):
                total += float(line.split()[0])
        header = header or h
        blocks += b
    if header is None:
        raise ValueError("no benchmark log to merge")
    out = [f"{total:g} seconds spent to collect the data" if ln.endswith("seconds spent to collect the data") else ln
           for ln in header]
    out.append(f"{len(blocks)} planners")
    for b in blocks:
        out += b
    return "\n".join(out) + "\n"


def build_database(logs: list[Path], db: Path, audits: dict) -> Path:
    """``ompl_benchmark_statistics -d db logs...``, then the audit columns (module docstring).

    ``audits``: {(experiment name, planner name as logged): [(certified, collision_free), ...]} in
    run order.
    """
    if db.exists():
        db.unlink()
    exe = Path(sys.executable).with_name("ompl_benchmark_statistics")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "ompl.ompl_benchmark_statistics"]
    proc = subprocess.run([*cmd, "-d", str(db), *map(str, logs)], capture_output=True, text=True)
    if proc.returncode != 0 or not db.exists():
        raise RuntimeError(f"ompl_benchmark_statistics failed ({proc.returncode}): {proc.stderr[-2000:]}")
    con = sqlite3.connect(db)
    try:
        cols = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
        for c in ("exact_audit_certified", "really_collision_free"):
            if c not in cols:
                con.execute(f"ALTER TABLE runs ADD {c} BOOLEAN")
        for (exp, planner), verdicts in audits.items():
            ids = [r[0] for r in con.execute(
                "SELECT runs.id FROM runs JOIN experiments ON runs.experimentid = experiments.id "
                "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
                "WHERE experiments.name = ? AND plannerConfigs.name = ? ORDER BY runs.id", (exp, planner))]
            for rid, (cert, free) in zip(ids, verdicts):
                con.execute("UPDATE runs SET exact_audit_certified = ?, really_collision_free = ? WHERE id = ?",
                            (None if cert is None else int(cert), None if free is None else int(free), rid))
        con.commit()
    finally:
        con.close()
    return db


# ---------------------------------------------------------------------------- the experiment
class PlannersTable(Experiment):
    def scene_names(self) -> list[str]:
        import scenes  # noqa: PLC0415

        return [s for s in scenes.names() if "goal" in scenes.builtin_spec(s)]

    def default_scenes(self) -> list[str]:
        return [paper.SCENE_OF[k] for k in paper.TABLE4 if paper.SCENE_OF[k] in self.scene_names()]

    def tiny_scenes(self) -> list[str]:
        return ["cage"]

    def check_params(self, p: dict) -> None:
        names = p["planners"]
        if isinstance(names, str):
            names = [s for s in names.replace(",", " ").split() if s]
        if not names:
            raise InvalidArgumentError("planners must name at least one configuration")
        for c in names:
            if c not in CONFIGS:
                raise UnknownNameError("planner configuration", c, CONFIGS)
        p["planners"] = list(dict.fromkeys(names))
        for k in ("time_limit", "max_memory"):
            if not (isinstance(p[k], (int, float)) and math.isfinite(p[k]) and p[k] > 0):
                raise InvalidArgumentError(f"{k} must be a positive number, got {p[k]!r}")
        if not (isinstance(p["clearance"], (int, float)) and 0 <= p["clearance"] <= 1):
            raise InvalidArgumentError(f"clearance must be in [0, 1] m, got {p['clearance']!r}")
        r = p["resolution"]
        if r not in ("auto", "rule") and not (isinstance(r, (int, float)) and 0 < r <= 1):
            raise InvalidArgumentError(f"resolution must be 'auto', 'rule' or in (0, 1], got {r!r}")

    def _resolutions(self, ctx: Context) -> dict:
        """Per scene: ε as fraction of the world's joint-limit extent (SBL's DiscretePathChecker),
        of the planning space's extent (the SimpleSetup's validator), and in rad; and its origin."""
        from_table3 = {}
        path = Path(ctx.out) / "free-segments.json"
        if ctx.params["resolution"] == "auto" and path.exists():
            try:
                doc = report.read_json(path)
                from_table3 = {sc: r["eps_needed"] for sc, r in doc.get("summary", {}).items()}
            except (OSError, ValueError, KeyError):
                from_table3 = {}
        out = {}
        for scene in ctx.scenes:
            s = load_scene(scene)
            world_extent = float(np.linalg.norm(s.world.upper - s.world.lower))
            space_extent = float(np.linalg.norm(np.asarray(s.upper) - np.asarray(s.lower)))
            if ctx.params["resolution"] == "rule" and scene in planners_compare.RULE_EPS:
                frac, origin = planners_compare.RULE_EPS[scene], "paper's ε rule (eps-rule.md)"
            elif ctx.params["resolution"] == "rule":
                frac, origin = 0.01, "OMPL default (no rule ε for this scene)"
            elif ctx.params["resolution"] != "auto":
                frac, origin = float(ctx.params["resolution"]), "parameter"
            elif scene in from_table3:
                frac, origin = float(from_table3[scene]), "Table 3 (free-segments.json)"
            else:
                frac, origin = 0.01, "OMPL default"
            rad = frac * world_extent
            out[scene] = {"resolution": frac, "setup_resolution": min(1.0, rad / space_extent), "rad": rad,
                          "origin": origin}
        return out

    def plan(self, ctx: Context, phase: str, previous) -> list[Task]:
        ctx.params["resolutions"] = self._resolutions(ctx)       # recorded in the result document
        params = dict(ctx.params)
        return [Task(self.name, scene, k, (0, ctx.n), ctx.seed, params, phase)
                for scene in ctx.scenes for k in range(len(params["planners"]))]

    def summarize(self, doc: dict) -> dict:
        limit = float(doc["params"]["time_limit"])
        to_certified = planners_compare.summarize(doc)
        out = {}
        for scene in doc["scenes"]:
            rows = {}
            for config, r, runs in planners_compare.scene_runs(doc, scene):
                solved = [x for x in runs if x.get("solved") and x.get("certified") is not None]
                times = [x["time_s"] if x.get("solved") and x.get("time_s") is not None else limit for x in runs]
                rows[config] = {
                    "runs": len(runs), "solved": len(solved),
                    "mean_s": float(np.mean(times)) if times else None,
                    "mean_solved_s": float(np.mean([x["time_s"] for x in solved])) if solved else None,
                    "certified": sum(bool(x["certified"]) for x in solved),
                    "collision_free": sum(bool(x["collision_free"]) for x in solved),
                    "crashed": sum(bool(x.get("crashed")) for x in runs),
                    "error": (r.get("attachments") or {}).get("error"),
                }
            res = doc["params"]["resolutions"][scene]
            out[scene] = {"paper": load_scene(scene).paper, "resolution": res, "configs": rows,
                          "to_certified": to_certified[scene],
                          "sbl_over_asbl": report.ratio((rows.get("SBL") or {}).get("mean_s"),
                                                        (rows.get("ASBL") or {}).get("mean_s"))}
        return out

    def write(self, doc: dict, out: Path):
        s = doc["summary"]
        limit = doc["params"]["time_limit"]
        files = []
        logs, audits = [], {}
        for scene in doc["scenes"]:
            texts = []
            for r in doc["phases"]["main"]:
                att = r.get("attachments") or {}
                if r["scene"] == scene and att.get("log"):
                    texts.append(att["log"])
                    config = doc["params"]["planners"][r["index"]]
                    audits[(scene, f"geometric_{config}")] = [(rec["timing"].get("certified"),
                                                               rec["timing"].get("collision_free"))
                                                              for rec in r["records"]]
            if texts:
                path = out / f"planners-{scene}.log"
                path.write_text(merge_logs(texts))
                logs.append(path)
        files += logs
        if logs:
            files.append(build_database(logs, out / "planners.db", audits))
        lines = [f"# {self.title}", "",
                 f"{doc['n']} runs per planner configuration and scene, {limit:g} s limit per run (unsolved runs count "
                 f"as {limit:g} s in the mean), seed {doc['seed']}; every planner stops at its first solution. "
                 "ε = discrete resolution of SBL and of the discrete validator (rad per step; origin in the last "
                 "column). Every returned path re-checked by a fresh exact checker.", ""]
        rows = []
        for scene, r in s.items():
            pr = paper.row(paper.TABLE4, r["paper"])
            sbl, asbl = r["configs"].get("SBL", {}), r["configs"].get("ASBL", {})
            rows.append([f"{scene} ({r['paper']})", f"{r['resolution']['rad']:.3g}", sbl.get("mean_s"),
                         f"{sbl.get('solved', 0)}/{sbl.get('runs', 0)}", f"{sbl.get('collision_free', 0)}",
                         asbl.get("mean_s"), f"{asbl.get('solved', 0)}/{asbl.get('runs', 0)}",
                         f"{asbl.get('collision_free', 0)}", r["sbl_over_asbl"],
                         f"{pr['eps']:g}" if pr else "–", pr["sbl"] if pr else None, pr["asbl"] if pr else None,
                         report.ratio(pr["sbl"], pr["asbl"]) if pr else None, r["resolution"]["origin"]])
        lines += [report.md_table(["scene (paper)", "ε [rad]", "SBL s", "SBL solved", "SBL free paths", "A-SBL s",
                                   "A-SBL solved", "A-SBL free paths", "SBL/A-SBL", "paper ε", "paper SBL s",
                                   "paper A-SBL s", "paper SBL/A-SBL", "ε from"], rows), ""]
        if all("to_certified" in r for r in s.values()):
            lines += planners_compare.markdown(doc, {sc: r["to_certified"] for sc, r in s.items()})
        heads = ["scene", "planner", "solved", "mean s", "mean s (solved)", "certified (δ)", "no contact (exact)"]
        rows = []
        for scene, r in s.items():
            for config, c in r["configs"].items():
                rows.append([scene, config, f"{c['solved']}/{c['runs']}", c["mean_s"], c["mean_solved_s"],
                             f"{c['certified']}/{c['solved']}", f"{c['collision_free']}/{c['solved']}"
                             + (" (crashed)" if c["crashed"] else "")])
        lines += ["All configurations (\"no contact (exact)\": a fresh exact checker proves the returned path free "
                  "at the 10 µm margin; \"certified\": it also keeps the clearance δ at the evaluated "
                  "configurations; both are the exact checker's own verdicts, not an independent judge):", "",
                  report.md_table(heads, rows), "",
                  "- exact checker backend: " + (", ".join(sorted({str((r.get("attachments") or {}).get("backend"))
                                                                   for r in doc["phases"]["main"]})) or "–") + ".",
                  f"- OMPL benchmark logs: {', '.join(p.name for p in logs) or '–'}; Planner Arena database: "
                  + ("`planners.db` (columns `exact_audit_certified`, `really_collision_free` added to `runs`)."
                     if logs else "–")]
        errors = [(sc, cfg, c["error"]) for sc, r in s.items() for cfg, c in r["configs"].items() if c.get("error")]
        for sc, cfg, e in errors:
            lines.append(f"- {sc} / {cfg}: trial failed: {e.splitlines()[0] if e else ''}")
        md = out / f"{self.name}.md"
        md.write_text("\n".join(lines) + "\n")
        csv_rows = [{"scene": sc, "config": cfg, **{k: v for k, v in c.items() if k != "error"},
                     "resolution_rad": r["resolution"]["rad"]}
                    for sc, r in s.items() for cfg, c in r["configs"].items()]
        files += [md, report.write_csv(out / f"{self.name}.csv", csv_rows), self._plot(doc, out / f"{self.name}.png")]
        return files

    def _plot(self, doc, path):
        s = doc["summary"]
        configs = doc["params"]["planners"]
        names = list(s)
        fig, (ax1, ax2) = report.figure(1, 2, figsize=(12, 4.2))
        x = np.arange(len(configs))
        w = 0.8 / max(1, len(names))
        for k, sc in enumerate(names):
            ax1.bar(x + (k - (len(names) - 1) / 2) * w, [s[sc]["configs"].get(c, {}).get("mean_s") or np.nan
                                                        for c in configs], w, label=sc)
            frac = [(s[sc]["configs"][c]["collision_free"] / s[sc]["configs"][c]["solved"])
                    if s[sc]["configs"].get(c, {}).get("solved") else np.nan for c in configs]
            xs = x + (k - (len(names) - 1) / 2) * w
            bars = ax2.bar(xs, frac, w, label=sc)
            zero = [xx for xx, f in zip(xs, frac) if f == 0]           # paths returned, none collision-free
            ax2.plot(zero, [0.02] * len(zero), "x", color=bars.patches[0].get_facecolor() if bars.patches else "r",
                     markersize=8, markeredgewidth=2)
        for ax in (ax1, ax2):
            ax.set_xticks(x, configs, rotation=45, ha="right", fontsize=7)
            ax.legend(fontsize=7)
        ax1.set_yscale("log")
        ax1.set_ylabel("mean planning time [s]")
        ax1.set_title("(a) Table 4: time to first solution")
        ax2.set_ylim(0, 1.05)
        ax2.set_ylabel("fraction of returned paths")
        ax2.set_title("(b) returned paths proven contact-free by the exact checker (x: none of them)")
        return report.save_png(fig, path)

    def headline(self, doc: dict) -> list[str]:
        s = doc["summary"]
        out = ["Table 4 (planners): SBL/A-SBL time ratio: " + ", ".join(
            f"{sc} {report.fmt(r['sbl_over_asbl'], 2)}×" for sc, r in s.items())]
        if all("to_certified" in r for r in s.values()):
            out.append(planners_compare.headline({sc: r["to_certified"] for sc, r in s.items()}))
        tot = {}
        for r in s.values():
            for cfg, c in r["configs"].items():
                v = "exact" if CONFIGS[cfg][1] == "exact" else "discrete"
                a = tot.setdefault(v, [0, 0])
                a[0] += c["collision_free"]
                a[1] += c["solved"]
        out.append("returned paths proven contact-free by a fresh exact checker (not an independent judge): "
                   + ", ".join(f"{v} checking {a[0]}/{a[1]}" for v, a in tot.items()))
        return out


EXPERIMENTS = {
    "planners": PlannersTable(
        name="planners",
        title="Table 4 — SBL(ε) vs A-SBL and OMPL planners with exact / discrete validation",
        n_meaning="Benchmark runs per planner configuration and scene",
        default_n=10, tiny_n=2, chunk=1,
        defaults={"planners": list(CONFIGS), "time_limit": 60.0, "max_memory": 4096.0, "clearance": 1e-3,
                  "resolution": "auto"},
        tiny_params={"planners": ["ASBL", "SBL", "RRTConnect[exact]", "RRTConnect[discrete]"], "time_limit": 3.0},
    ),
}


def _main(argv: list[str]) -> int:
    spec = json.loads(Path(argv[0]).read_text())
    result = _child(spec)
    Path(argv[1]).write_text(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))
