"""The paper's ε rule over an SBL sweep (pure bookkeeping over result documents)."""

from __future__ import annotations

from ompl_exact_bench import eps_rule


def _doc(configs_per_scene: dict, resolution: float | None = None) -> dict:
    doc = {"summary": {sc: {"paper": "Fig. 6(a)", "configs": c} for sc, c in configs_per_scene.items()}}
    if resolution is not None:
        doc["params"] = {"resolutions": {sc: {"resolution": resolution} for sc in configs_per_scene}}
    return doc


def _sbl(free: int, mean: float, solved: int = 10, runs: int = 10) -> dict:
    return {"SBL": {"runs": runs, "solved": solved, "collision_free": free, "mean_s": mean}}


ASBL = {"ASBL": {"runs": 10, "solved": 10, "collision_free": 10, "mean_s": 0.2}}
SWEEP = {
    0.01: _doc({"cage": _sbl(7, 0.1)}),
    0.005: _doc({"cage": _sbl(10, 0.3, solved=9)}),   # one unsolved run: not 10/10
    0.002: _doc({"cage": _sbl(10, 0.4)}),
    0.001: _doc({"cage": _sbl(10, 0.9)}),             # finer and also fine: not consulted
}


def test_rule_picks_the_coarsest_resolution_and_prefers_a_same_run_pair():
    other = _doc({"cage": ASBL}, 0.01)                                    # A-SBL only, other run
    same = _doc({"cage": {**ASBL, **_sbl(8, 0.5)}}, 0.002)                # both, SBL at the rule ε
    wrong_eps = _doc({"cage": {**ASBL, **_sbl(10, 0.7)}}, 0.005)
    r = eps_rule.rule(SWEEP, [other, wrong_eps, same])["cage"]
    assert r["eps"] == 0.002 and r["same_run"] and r["sbl_free"] == "8/10"   # other seeds there
    assert r["sbl_s"] == 0.5 and r["asbl_s"] == 0.2 and abs(r["sbl_over_asbl"] - 2.5) < 1e-12
    assert [e for e, *_ in r["ladder"]] == [0.01, 0.005, 0.002, 0.001]
    text = eps_rule.write_markdown({"cage": r}, "sweep", "runs")
    assert "| cage (Fig. 6(a)) | 0.002 |" in text and "same run" in text and "1.89" in text  # paper 83 / 44


def test_rule_without_a_same_run_pair_is_flagged():
    r = eps_rule.rule(SWEEP, [_doc({"cage": ASBL}, 0.01)])["cage"]
    assert r["eps"] == 0.002 and not r["same_run"] and r["sbl_s"] == 0.4 and r["sbl_free"] == "10/10"
    assert "separate runs" in eps_rule.write_markdown({"cage": r}, "s", "m")


def test_rule_reports_none_when_no_resolution_works():
    r = eps_rule.rule({0.01: _doc({"cage": _sbl(3, 0.1)})}, [_doc({"cage": ASBL})])["cage"]
    assert r["eps"] is None and r["sbl_over_asbl"] is None
    assert "| none |" in eps_rule.write_markdown({"cage": r}, "s", "m")
