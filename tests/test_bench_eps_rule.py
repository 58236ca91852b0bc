"""The paper's ε rule over an SBL sweep (pure bookkeeping over result documents)."""

from __future__ import annotations

from ompl_exact.bench import eps_rule


def _doc(configs_per_scene: dict) -> dict:
    return {"summary": {sc: {"paper": "Fig. 6(a)", "configs": c} for sc, c in configs_per_scene.items()}}


def _sbl(free: int, mean: float, solved: int = 10, runs: int = 10) -> dict:
    return {"SBL": {"runs": runs, "solved": solved, "collision_free": free, "mean_s": mean}}


def test_rule_picks_the_coarsest_resolution_with_every_path_free():
    sweep = {
        0.01: _doc({"cage": _sbl(7, 0.1)}),
        0.005: _doc({"cage": _sbl(10, 0.3, solved=9)}),   # one unsolved run: not 10/10
        0.002: _doc({"cage": _sbl(10, 0.4)}),
        0.001: _doc({"cage": _sbl(10, 0.9)}),             # finer and also fine: not consulted
    }
    main = _doc({"cage": {"ASBL": {"runs": 10, "solved": 10, "collision_free": 10, "mean_s": 0.2}}})
    r = eps_rule.rule(sweep, main)["cage"]
    assert r["eps"] == 0.002 and r["sbl_s"] == 0.4 and r["asbl_s"] == 0.2
    assert abs(r["sbl_over_asbl"] - 2.0) < 1e-12
    assert [e for e, *_ in r["ladder"]] == [0.01, 0.005, 0.002, 0.001]
    text = eps_rule.write_markdown(eps_rule.rule(sweep, main), "sweep", "main")
    assert "| cage (Fig. 6(a)) | 0.002 |" in text and "1.89" in text     # the paper's 83 / 44


def test_rule_reports_none_when_no_resolution_works():
    sweep = {0.01: _doc({"cage": _sbl(3, 0.1)})}
    main = _doc({"cage": {"ASBL": {"runs": 10, "solved": 10, "collision_free": 10, "mean_s": 0.2}}})
    r = eps_rule.rule(sweep, main)["cage"]
    assert r["eps"] is None and r["sbl_over_asbl"] is None
    assert "| none |" in eps_rule.write_markdown({"cage": r}, "s", "m")
