"""Table 5's paths regenerated for the independent judge are the experiment's own paths, and the
judge's verdict on them is reported (ompl_exact_bench.judge_smoothing, scripts/judge_smoothed_paths.py)."""

from __future__ import annotations

import pytest

from ompl_exact.errors import InvalidArgumentError, UnknownNameError
from ompl_exact_bench import judge_smoothing
from ompl_exact_bench.executors import Task
from ompl_exact_bench.experiments import make_context
from ompl_exact_bench.smoothing import run_trial

# A short walk and a short smoothing on lattice (the experiment's --tiny sizes): seconds, not minutes.
PARAMS = {"max_segments": 200, "smooth_steps": 20}


def test_judged_paths_are_the_experiments_runs():
    walk, smoothed = judge_smoothing.judge_table5("lattice", 1, walks=True, params=PARAMS, segments=(0, 12))
    ctx = make_context("smoothing", scenes=["lattice"], n=1, params=PARAMS)
    (record,) = run_trial(Task("smoothing", "lattice", 0, (0, 1), ctx.seed, ctx.params))
    data = record["data"]
    # The same walk and the same shortcuts as the benchmark's trial, so the verdict is about its paths.
    assert walk.walk_segments == smoothed.walk_segments == data["walk_segments"]
    assert smoothed.sigma == data["sigma"]
    assert walk.total == data["walk_vertices"] - 1
    assert smoothed.total == data["smoothed_vertices"] - 1
    # Paths the exact checker certified: the judge finds no contact on the judged slice.
    for r in (walk, smoothed):
        assert r.segments == (0, min(12, r.total)) and r.samples > 0
        assert not r.contact and r.min_distance > 0
    text = judge_smoothing.markdown([walk, smoothed])
    assert "| lattice | 0 | walk |" in text and "| lattice | 0 | smoothed |" in text


@pytest.mark.parametrize("kwargs, error, match", [
    ({"scene": "cage"}, UnknownNameError, "cage"),
    ({"scene": "lattice", "runs": 0}, InvalidArgumentError, "runs"),
    ({"scene": "lattice", "segments": (5, 5)}, InvalidArgumentError, "segments"),
    ({"scene": "lattice", "params": {"no_such": 1}}, UnknownNameError, "no_such"),
])
def test_bad_arguments_raise_typed_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        judge_smoothing.judge_table5(**kwargs)
