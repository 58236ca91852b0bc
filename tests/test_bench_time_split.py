"""The A-SBL/SBL time split reads real planner counters on a real scene."""

from __future__ import annotations

from ompl_exact_bench import time_split


def test_split_on_cage_is_consistent():
    r = time_split.measure(["cage"], resolution=0.005, seeds=[1], time_limit=30.0)["cage"]
    for kind in ("ASBL", "SBL"):
        x = r[kind]
        assert x["solved"] == "1/1"
        parts = x["checker_seconds"] + x["milestone_seconds"] + x["audit_seconds"]
        assert 0 < x["checker_seconds"] and 0 < x["audit_seconds"] and parts <= x["seconds"] * 1.001
    assert r["ASBL"]["pair_queries"] > 0 and r["SBL"]["pair_queries"] == 0   # exact vs discrete edges
    assert r["bound"] >= 1.0
    # The ceiling's floor: A-SBL's milestones plus a fresh proof of its returned path.
    a = r["ASBL"]
    assert a["proof_seconds"] > 0 and a["floor_seconds"] == a["milestone_seconds"] + a["proof_seconds"]
    assert r["ceiling"] == r["SBL"]["seconds"] / a["floor_seconds"]
    b = r["SBL"]
    assert r["limit"] == max(b["static_seconds"] / a["milestone_seconds"], b["audit_seconds"] / a["proof_seconds"],
                             b["other_seconds"] / a["other_seconds"])
    text = time_split.format_markdown({"cage": r}, 0.005, 1e-3, 1)
    assert "| cage | SBL | 1/1 |" in text and "Amdahl" in text and "ceiling" in text
