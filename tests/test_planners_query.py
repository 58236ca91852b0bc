"""planners.query, the library side of ``ompl-exact plan``: its settings refuse bad values with
typed errors naming the value (the end-to-end runs are in test_plan_cli.py)."""

from __future__ import annotations

import math

import pytest

from ompl_exact.errors import InvalidArgumentError, UnknownNameError
from planners.query import PLANNERS, QuerySettings, run_query


def test_defaults_resolve_the_validator():
    assert QuerySettings().validator == "exact"
    assert QuerySettings(planner="sbl").validator == "discrete"
    assert QuerySettings(planner="rrtconnect", validator="discrete").validator == "discrete"
    assert QuerySettings(start=[0, 1]).start == (0.0, 1.0)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"planner": "nope"}, UnknownNameError, "unknown planner 'nope'; valid choices: .*asbl"),
    ({"validator": "fuzzy"}, UnknownNameError, "valid choices: discrete, exact"),
    ({"planner": "asbl", "validator": "discrete"}, InvalidArgumentError, "asbl always checks exactly"),
    ({"planner": "sbl", "validator": "exact"}, InvalidArgumentError, "sbl always checks discretely"),
    ({"resolution": 0.0}, InvalidArgumentError, "resolution must be in \\(0, 1\\]"),
    ({"resolution": math.nan}, InvalidArgumentError, "resolution"),
    ({"clearance": -1e-3}, InvalidArgumentError, "clearance must be in \\[0, 1\\] metres, got -0.001"),
    ({"time_limit": 0}, InvalidArgumentError, "time_limit must be a positive number of seconds, got 0"),
    ({"time_limit": True}, InvalidArgumentError, "time_limit"),
    ({"seed": -1}, InvalidArgumentError, "seed must be an integer in \\[0, "),
    ({"smooth_steps": 1.5}, InvalidArgumentError, "smooth_steps must be an integer"),
    ({"start": [0.0, math.inf]}, InvalidArgumentError, "start must be a non-empty sequence of finite numbers"),
    ({"goal": "abc"}, InvalidArgumentError, "goal must be a sequence of numbers"),
])
def test_bad_settings_raise_typed_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        QuerySettings(**kwargs)


def test_every_ompl_planner_name_is_an_ompl_class():
    from ompl import geometric as og

    for name, cls in PLANNERS.items():
        assert cls is None or hasattr(og, cls), name


def test_a_start_of_the_wrong_length_is_refused():
    import scenes

    scene = scenes.load("cage")
    with pytest.raises(InvalidArgumentError, match="start has 2 numbers; scene 'cage' has 6 joints"):
        run_query(scene, QuerySettings(start=(0.0, 0.0), time_limit=1.0))
    with pytest.raises(InvalidArgumentError, match="settings must be a QuerySettings"):
        run_query(scene, {"planner": "asbl"})
