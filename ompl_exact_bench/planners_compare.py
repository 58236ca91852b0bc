"""Planner comparison where a user decides: time to a *certified* path, per scene, fastest marked.

Part of ``ompl-exact bench planners`` (:mod:`ompl_exact_bench.planners_table` runs the planners; this module
turns its runs into the comparison table). A user who needs a path proven collision-free pays:

* A-SBL and SBL: the ``solve`` time, which already contains their audit of the returned path
  (A-SBL: :func:`planners.recheck` through its own exact checker, the default
  ``ASBLConfig.audit``; it never returns a path that fails it. SBL: :func:`planners.audit`, a
  fresh exact checker, since its discrete checker proves nothing);
* an OMPL planner (RRTConnect, PRM, KPIECE1, BITstar) on a SimpleSetup: its planning time plus,
  done after the run, the same re-check as A-SBL's through its exact validator's checker
  (``recheck_s``), or with a discrete validator the fresh audit (``audit_s``) as SBL's.

Whether a run is certified is decided by the fresh audit for every configuration (independent
of every planner's checker cache).

A run counts as *certified* only when the audit proves the path free with clearance δ; an
unsolved or uncertified run counts as the time limit (so a fast planner whose paths fail the
audit is not the fastest). Per configuration: certified runs k/n, mean and median of that time
[s]; the fastest configuration of a scene (lowest mean) is marked ★.

SBL at the paper's ε rule: ``--param resolution=rule`` makes SBL (and the discrete validators)
use :data:`RULE_EPS`, the coarsest ε at which a fresh exact checker re-check accepted 10/10 of
SBL's paths per scene (:mod:`ompl_exact_bench.eps_rule`; the sweep: results/eps-rule.md).
"""

from __future__ import annotations

import math

import numpy as np

from . import report

__all__ = ["RULE_EPS", "certified_time", "scene_runs", "summarize", "markdown", "headline"]

#: The paper's ε rule per scene (OMPL's fraction of the maximum extent), from a sweep over
#: 0.01 / 0.005 / 0.002 / 0.001 / 0.0005 / 0.0002 (results/eps-rule.md).
RULE_EPS = {"cage": 0.002, "cage-gun": 0.0005, "machine-tool": 0.01, "workshop": 0.002, "car-body": 0.002}

_SELF_AUDITED = ("ASBL", "SBL")        # their solve() time includes the audit


def certified_time(config: str, run: dict, limit: float) -> float:
    """Seconds to a certified path for one run record, or ``limit`` when there is none."""
    if not run.get("solved") or not run.get("certified") or run.get("time_s") is None:
        return float(limit)
    t = float(run["time_s"])
    if config not in _SELF_AUDITED:
        extra = run.get("recheck_s") if run.get("recheck_s") is not None else run.get("audit_s")
        t += float(extra or 0.0)
    return min(t, float(limit)) if math.isfinite(t) else float(limit)


def scene_runs(doc: dict, scene: str):
    """``(config, phase record, per-run timing dicts)`` of every planner configuration on ``scene``
    in a ``planners`` result document."""
    for r in doc["phases"]["main"]:
        if r["scene"] == scene:
            yield doc["params"]["planners"][r["index"]], r, [rec["timing"] for rec in r["records"]]


def summarize(doc: dict) -> dict:
    """{scene: {"configs": {config: {"certified", "runs", "mean_s", "median_s", "audit_mean_s"}},
    "fastest": config, "asbl_vs_sbl": SBL mean / A-SBL mean}} from a ``planners`` result document."""
    limit = float(doc["params"]["time_limit"])
    out = {}
    for scene in doc["scenes"]:
        rows = {}
        for config, _, runs in scene_runs(doc, scene):
            times = [certified_time(config, x, limit) for x in runs]
            audits = [float(x["audit_s"]) for x in runs if x.get("audit_s") is not None]
            rows[config] = {"runs": len(runs), "certified": sum(bool(x.get("solved") and x.get("certified"))
                                                                for x in runs),
                            "mean_s": float(np.mean(times)) if times else None,
                            "median_s": float(np.median(times)) if times else None,
                            "audit_mean_s": float(np.mean(audits)) if audits else None}
        ranked = [c for c in rows if rows[c]["mean_s"] is not None and rows[c]["certified"] > 0]
        fastest = min(ranked, key=lambda c: rows[c]["mean_s"]) if ranked else None
        sbl, asbl = rows.get("SBL", {}).get("mean_s"), rows.get("ASBL", {}).get("mean_s")
        out[scene] = {"configs": rows, "fastest": fastest, "asbl_vs_sbl": report.ratio(sbl, asbl)}
    return out


def markdown(doc: dict, summary: dict) -> list[str]:
    """The comparison as Markdown lines (one row per scene, one column group per configuration)."""
    configs = list(doc["params"]["planners"])
    limit = float(doc["params"]["time_limit"])
    heads = ["scene", *[f"{c} mean / median s (certified)" for c in configs], "fastest", "SBL/A-SBL"]
    rows = []
    for scene, s in summary.items():
        cells = []
        for c in configs:
            x = s["configs"].get(c)
            if x is None:
                cells.append("–")
                continue
            star = " ★" if c == s["fastest"] else ""
            cells.append(f"{report.fmt(x['mean_s'])} / {report.fmt(x['median_s'])} "
                         f"({x['certified']}/{x['runs']}){star}")
        rows.append([scene, *cells, s["fastest"] or "–", s["asbl_vs_sbl"]])
    res = doc["params"].get("resolutions") or {}
    eps = ", ".join(f"{sc} {r['resolution']:g} ({r['origin']})" for sc, r in res.items())
    return ["## Time to a certified path (the planner a user should pick)", "",
            f"Seconds until a path proven collision-free (δ = {doc['params']['clearance']:g} m) is in hand: "
            "A-SBL/SBL solve time (their audit included: A-SBL re-checks through its own exact checker, "
            "SBL with a fresh one), OMPL planners' time plus the same re-check of their path (exact validator: "
            "through its checker; discrete validator: a fresh exact checker). "
            f"Unsolved or uncertified runs count as the {limit:g} s limit. ★ = lowest mean. SBL and the "
            f"discrete validators at ε = {eps or '–'}.", "",
            report.md_table(heads, rows), ""]


def headline(summary: dict) -> str:
    return "fastest to a certified path: " + ", ".join(
        f"{sc} {s['fastest'] or '–'}" for sc, s in summary.items())
