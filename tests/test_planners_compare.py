"""Tests of ompl_exact_bench.planners_compare: time to a certified path and the fastest planner per scene.

The table is computed from ``ompl-exact bench planners`` result documents; here from small
hand-written documents with the same layout (the end-to-end run is in test_bench_experiments).
"""

from __future__ import annotations

import pytest

from ompl_exact_bench import planners_compare as pc


def run(solved=True, certified=True, time_s=1.0, audit_s=0.5, **extra):
    return {"solved": solved, "certified": certified if solved else None, "time_s": time_s if solved else None,
            "audit_s": audit_s if solved else None, **extra}


def doc(runs_by_config: dict, limit: float = 10.0) -> dict:
    configs = list(runs_by_config)
    return {"params": {"time_limit": limit, "planners": configs, "clearance": 1e-3,
                       "resolutions": {"cage": {"resolution": 0.002, "origin": "paper's ε rule"}}},
            "scenes": ["cage"],
            "phases": {"main": [{"scene": "cage", "index": k,
                                 "records": [{"item": i, "timing": r} for i, r in enumerate(runs_by_config[c])]}
                                for k, c in enumerate(configs)]}}


def test_certified_time_adds_the_audit_for_ompl_planners_only():
    assert pc.certified_time("ASBL", run(time_s=1.0, audit_s=0.5), 10.0) == 1.0       # audit inside solve
    assert pc.certified_time("SBL", run(time_s=1.0, audit_s=0.5), 10.0) == 1.0
    assert pc.certified_time("RRTConnect[exact]", run(time_s=1.0, audit_s=0.5), 10.0) == 1.5
    assert pc.certified_time("RRTConnect[exact]", run(certified=False), 10.0) == 10.0  # uncertified = limit
    assert pc.certified_time("ASBL", run(solved=False), 10.0) == 10.0
    assert pc.certified_time("PRM[exact]", run(time_s=9.9, audit_s=0.5), 10.0) == 10.0  # capped at the limit
    # an exact validator's path is re-checked through its own checker (as A-SBL's): that time counts
    assert pc.certified_time("RRTConnect[exact]", run(time_s=1.0, audit_s=0.5, recheck_s=0.01), 10.0) == 1.01
    assert pc.certified_time("RRTConnect[exact]", run(time_s=1.0, audit_s=0.5, recheck_s=0.0), 10.0) == 1.0


def test_fastest_is_lowest_mean_time_to_a_certified_path():
    d = doc({"ASBL": [run(time_s=2.0), run(time_s=2.0)],
             "SBL": [run(time_s=0.5, certified=False), run(time_s=0.5)],          # fast but one uncertified
             "RRTConnect[exact]": [run(time_s=1.0, audit_s=0.8), run(time_s=1.0, audit_s=0.8)]})
    s = pc.summarize(d)["cage"]
    assert s["configs"]["SBL"]["certified"] == 1
    assert s["configs"]["SBL"]["mean_s"] == pytest.approx((10.0 + 0.5) / 2)
    assert s["configs"]["RRTConnect[exact]"]["mean_s"] == pytest.approx(1.8)
    assert s["fastest"] == "RRTConnect[exact]"
    assert s["asbl_vs_sbl"] == pytest.approx(5.25 / 2.0)
    lines = "\n".join(pc.markdown(d, {"cage": s}))
    assert "1.8 / 1.8 (2/2) ★" in lines and lines.count("★") == 2      # the legend and the one cell
    assert pc.headline({"cage": s}) == "fastest to a certified path: cage RRTConnect[exact]"


def test_no_certified_run_means_no_fastest():
    s = pc.summarize(doc({"SBL": [run(certified=False)]}))["cage"]
    assert s["fastest"] is None and s["configs"]["SBL"]["certified"] == 0


def test_rule_eps_covers_the_table_4_scenes():
    from ompl_exact_bench import paper

    assert set(pc.RULE_EPS) == {paper.SCENE_OF[k] for k in paper.TABLE4}
    assert all(0 < e <= 0.01 for e in pc.RULE_EPS.values())
