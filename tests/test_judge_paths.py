"""ompl_exact_bench.judge_paths: planners' returned paths judged by ompl_exact.judge (not the certificate)."""

from __future__ import annotations

import pytest

from ompl_exact.errors import UnknownNameError
from ompl_exact_bench import judge_paths


@pytest.mark.slow
def test_asbl_path_on_the_cage_is_judged_contact_free_and_reported():
    results = judge_paths.judge_paths(["cage"], ["ASBL"], [0], time_limit=20.0)
    (r,) = results
    assert r.solved and r.vertices >= 2 and r.contact is False
    assert r.min_distance > 0.0 and r.pair is not None
    text = judge_paths.markdown(results, 7.5e-4)
    assert "| cage | ASBL | 1/1 | 0/1 |" in text


def test_unknown_planner_lists_the_choices():
    with pytest.raises(UnknownNameError, match="RRTConnect\\[exact\\]"):
        judge_paths.judge_paths(["cage"], ["RRT"], [0])
