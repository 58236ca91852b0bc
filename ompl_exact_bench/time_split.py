"""Where a planning query spends its time: A-SBL vs SBL, split by the planners' own counters.

Amdahl's bound for the paper's claim (§4.2, Table 4): the checker can only speed up the part of
a query spent checking edges. Per scene and seed, one A-SBL and one SBL query (SBL at resolution
ε, both with the same δ, seed and time limit) are run and ``planner.last_stats`` is read:

* ``seconds`` — the whole ``solve`` call [s];
* ``checker_seconds`` — inside path (edge) tests [s];
* ``milestone_seconds`` — static validity of new milestones [s];
* ``audit_seconds`` — the re-check of the returned path [s] (A-SBL: through its own exact
  checker, ``ASBLConfig.audit = "reuse"``; SBL: a fresh exact checker);
* the rest — tree bookkeeping, sampling, nearest neighbours.

If A-SBL's non-edge work matched SBL's, even free edge checks could make A-SBL at most
``seconds / (seconds − checker_seconds)`` (SBL's) times faster than SBL.

The *ceiling* of SBL/A-SBL looks from the other side. Whatever order or filter A-SBL's path tests
use, A-SBL must still check its milestones and prove every edge of the path it returns with its
exact checker (that proof is what makes the path certified). After each A-SBL query the returned
path is proven again by a fresh exact checker with A-SBL's settings (``proof_seconds``, not part
of the query). An A-SBL whose failing path tests, bookkeeping and sampling cost nothing, and whose
trees grew as they did, would take ``milestone_seconds + proof_seconds``; the ceiling is SBL's
median query time divided by the median of that sum. It is generous to A-SBL (the rest of its
query counted as free). It is a figure of today's costs.

The *limit* holds for any speed of the three parts both planners share: the static check (SBL's
milestones and the samples of its discrete edge checks; A-SBL's milestones), the exact checker
(SBL's audit; the proof of A-SBL's path) and the bookkeeping. A-SBL's side counts only what it
cannot avoid (its failing path tests count as free). Whatever factor each part is sped up by (the
same in both planners), a ratio of two sums is never above the largest ratio of their terms
(mediant inequality), so, with the trees growing as they do, SBL/A-SBL stays at most

    max((SBL milestones + discrete edge checks) / A-SBL milestones,
        SBL's audit / A-SBL's proof,  SBL's rest / A-SBL's rest)

(medians of each part). The last two are near 1: the same exact checker proves paths of the same
queries, and the bookkeeping is the same code.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from . import report

__all__ = ["measure", "format_markdown"]

_FIELDS = ("seconds", "checker_seconds", "milestone_seconds", "audit_seconds", "milestones", "pair_queries",
           "proof_seconds")


def _query(scene, kind: str, resolution: float, clearance: float, seed: int, time_limit: float) -> dict:
    import planners  # noqa: PLC0415

    ss = scene.make_setup("exact", clearance=clearance)
    si = ss.getSpaceInformation()
    cfg = planners.ASBLConfig(seed=seed, clearance=clearance)
    planner = (planners.ASBL(si, config=cfg) if kind == "ASBL"
               else planners.SBL(si, resolution, config=cfg, world=scene.world))
    ss.setPlanner(planner)
    ss.solve(time_limit)
    s = planner.last_stats
    solved = s.path_vertices > 0
    # A fresh exact proof of the returned path, after the query (module docstring: the ceiling).
    # SBL's audit_seconds is already that for its path.
    proof = s.audit_seconds
    if kind == "ASBL" and solved:
        proof = planners.audit(scene.world, planner.last_path, **planners.audit_settings(planner.checker)).seconds
    return {"seconds": s.seconds, "checker_seconds": s.checker_seconds,
            "milestone_seconds": s.milestone_seconds, "audit_seconds": s.audit_seconds,
            "milestones": s.milestones_start + s.milestones_goal, "pair_queries": s.pair_queries,
            "proof_seconds": proof, "solved": solved}


def measure(scene_names, resolution: float = 0.002, clearance: float = 1e-3, seeds=range(5),
            time_limit: float = 60.0, progress=None) -> dict:
    """Medians over ``seeds`` of each counter, per scene and planner.

    Args:
        scene_names: built-in scene names (or scene files).
        resolution: SBL's ε, OMPL's fraction of the maximum extent, or ``{scene: ε}`` (e.g.
            :data:`ompl_exact_bench.planners_compare.RULE_EPS`, the paper's ε rule).
        clearance: δ [m] for both planners.
        seeds: planner seeds (one query each per planner).
        time_limit: per query [s].
        progress: optional callable(str) for a line per query.

    Returns:
        {scene: {"ASBL": {field: median}, "SBL": {...}, "bound": max A-SBL speed-up with free edge
        checks, "ceiling": max SBL/A-SBL of an A-SBL that pays only its milestones and the proof
        of its returned path, "limit": the most any speed of the shared parts allows (module
        docstring)}}.
    """
    import scenes  # noqa: PLC0415

    out = {}
    for name in scene_names:
        scene = scenes.load(name)
        eps = float(resolution[name]) if isinstance(resolution, Mapping) else float(resolution)
        row = {"eps": eps}
        for kind in ("ASBL", "SBL"):
            runs = []
            for seed in seeds:
                runs.append(_query(scene, kind, eps, clearance, int(seed), time_limit))
                if progress:
                    progress(f"{name} {kind} seed {seed}: {runs[-1]['seconds']:.3f} s")
            row[kind] = {f: float(np.median([r[f] for r in runs])) for f in _FIELDS}
            row[kind]["mean_seconds"] = float(np.mean([r["seconds"] for r in runs]))
            # the rest of the query: sampling, tree bookkeeping, nearest neighbours, transfers
            row[kind]["other_seconds"] = float(np.median([r["seconds"] - r["checker_seconds"] - r["milestone_seconds"]
                                                          - r["audit_seconds"] for r in runs]))
            row[kind]["solved"] = f"{sum(r['solved'] for r in runs)}/{len(runs)}"
            row[kind]["floor_seconds"] = float(np.median([r["milestone_seconds"] + r["proof_seconds"] for r in runs]))
            row[kind]["static_seconds"] = float(np.median([r["milestone_seconds"] + r["checker_seconds"]
                                                           for r in runs]))
        sbl = row["SBL"]
        row["bound"] = report.ratio(sbl["seconds"], sbl["seconds"] - sbl["checker_seconds"])
        row["sbl_over_asbl"] = report.ratio(sbl["seconds"], row["ASBL"]["seconds"])
        row["ceiling"] = report.ratio(sbl["seconds"], row["ASBL"]["floor_seconds"])
        asbl = row["ASBL"]
        parts = [report.ratio(sbl["static_seconds"], asbl["milestone_seconds"]),
                 report.ratio(sbl["audit_seconds"], asbl["proof_seconds"]),
                 report.ratio(sbl["other_seconds"], asbl["other_seconds"])]
        # A part A-SBL never paid (median 0 s) bounds nothing: no limit then (None, printed "–").
        row["limit"] = None if None in parts else max(parts)
        out[name] = row
    return out


def format_markdown(result: dict, resolution, clearance: float, n_seeds: int) -> str:
    """The split as a Markdown table (``resolution``: as given to :func:`measure`)."""
    rows = []
    for name, r in result.items():
        for kind in ("ASBL", "SBL"):
            x = r[kind]
            rows.append([name, kind, x["solved"],
                         x["seconds"], x.get("mean_seconds"), x["checker_seconds"],
                         report.fmt(report.ratio(x["checker_seconds"], x["seconds"]), pct=True),
                         x["milestone_seconds"], x["audit_seconds"],
                         report.fmt(report.ratio(x["audit_seconds"], x["seconds"]), pct=True),
                         x.get("other_seconds"), x["milestones"], x["pair_queries"],
                         x.get("proof_seconds") if kind == "ASBL" else None,
                         r.get("sbl_over_asbl") if kind == "SBL" else None, r["bound"] if kind == "SBL" else None,
                         r.get("ceiling") if kind == "SBL" else None, r.get("limit") if kind == "SBL" else None,
                         f"{r.get('eps', resolution):g}" if kind == "SBL" else "–"])
    eps = ("per scene (column SBL ε)" if isinstance(resolution, Mapping) else f"ε = {resolution:g}")
    return "\n".join([
        "# Where a planning query spends its time (A-SBL vs SBL)", "",
        f"Medians over {n_seeds} seeds per planner and scene (query s also as mean); SBL at {eps}, both with "
        f"δ = {clearance:g} m. Times in s from the planners' counters; \"other\" = the rest of the query "
        "(sampling, trees, nearest neighbours). \"bound\" = SBL time / (SBL time − its edge-check time): the most "
        "any edge checker could speed SBL up (Amdahl). \"proof s\" = a fresh exact checker proving A-SBL's returned "
        "path after the query (A-SBL's settings). \"ceiling\" = SBL query / (A-SBL milestones + proof), medians: "
        "the most SBL/A-SBL an A-SBL could reach whose failing path tests and bookkeeping cost nothing; \"limit\" = "
        "the largest of (SBL milestones + edge checks) / A-SBL milestones, SBL audit / A-SBL proof and SBL other / "
        "A-SBL other: the most SBL/A-SBL any speed of the parts both planners share allows "
        "(ompl_exact_bench.time_split).", "",
        report.md_table(["scene", "planner", "solved", "query s", "query s (mean)", "edge checks s", "edge share",
                         "milestones s", "audit s", "audit share", "other s", "milestones", "pair queries",
                         "proof s", "SBL/A-SBL", "bound", "ceiling", "limit", "SBL ε"], rows)]) + "\n"
