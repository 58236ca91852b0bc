"""Every numeric constant is stated once per language, and the statements agree.

Python states its constants in ``ompl_exact/constants.py`` (its ``__all__``), the compiled core in
``ompl_exact/_core/core.hpp``, whose bindings export each under its Python name. This test
compares the two sets name for name — a constant added on one side only fails it until it is
added on the other or listed below as one side's own, with why — and the shared ones value for
value; then the coal request settings of the two backends' η queries, and the values
``ompl_exact/verify.py`` restates on purpose (it imports nothing of the checker).
"""

from __future__ import annotations

import importlib

import pytest

from ompl_exact import _compiled, constants
from ompl_exact.distance import make_request

#: Stated by Python only, and why the core has no copy.
PYTHON_ONLY = {
    "LIMIT_TOLERANCE": "the core receives it from Python (build_world's limit_tolerance argument)",
    "ROTATION_TOLERANCE": "placements are checked where they enter the world (ompl_exact.models)",
    "DEFAULT_CLEARANCE": "the core's Config takes margins per pair, computed by ompl_exact.settings",
    "DEFAULT_PROBE_RESOLUTION": "the core's Config takes the probe spacing, computed by ompl_exact.settings",
    "FIRST_COLLISION_TOLERANCE": "passed to the core's last_free by every caller",
}
#: Stated by the core only: how it does its work (broad phases, BVH fronts, caches), no verdict
#: and no Python counterpart.
CORE_ONLY = {"SWEEP_MIN_PAIRS", "DENSE_PAIR_BODIES", "FRONT_MIN_TRIANGLES", "FRONT_NODES", "CACHE_BUDGET"}


@pytest.fixture(scope="module")
def core():
    assert _compiled.available(), _compiled.unavailable_reason()
    return importlib.import_module("ompl_exact._core")


def test_every_constant_is_stated_on_both_sides_or_listed_as_one_sides_own(core):
    python = set(constants.__all__)
    exported = {n for n in dir(core) if n.isupper()}
    assert python == {n for n in dir(constants) if n.isupper()}, "constants.__all__ must list every constant"
    assert not python & CORE_ONLY and not exported & set(PYTHON_ONLY)
    shared = python - set(PYTHON_ONLY)
    assert shared | CORE_ONLY == exported, (
        f"only in Python: {sorted(shared - exported)}; only in the core: {sorted(exported - shared - CORE_ONLY)}")
    for name in sorted(shared):
        py, cc = getattr(constants, name), getattr(core, name)
        assert type(py) is type(cc) and py == cc, (name, py, cc)


def test_the_backends_query_coal_with_the_same_request(core):
    settings = core.request_settings()
    request = make_request(1e-3)
    assert set(settings) == {"gjk_initial_guess", "gjk_variant", "gjk_convergence_criterion",
                             "gjk_convergence_criterion_type", "gjk_tolerance", "gjk_max_iterations",
                             "enable_contact", "num_max_contacts"}
    for name, value in settings.items():
        got = getattr(request, name)
        assert (got if isinstance(value, (bool, float)) else int(got)) == value, (name, got, value)
    assert settings["gjk_tolerance"] == constants.GJK_TOLERANCE
    assert settings["gjk_max_iterations"] == constants.GJK_MAX_ITERATIONS
    # The core's default settings are the Python defaults (the Python face sets them anyway).
    c = core.Config()
    assert (c.break_distance, c.probe_depth, c.gjk_max_iterations) == (
        constants.DEFAULT_BREAK_DISTANCE, constants.DEFAULT_PROBE_DEPTH, constants.GJK_MAX_ITERATIONS)


def test_the_verifier_restates_the_checkers_values():
    verify = importlib.import_module("ompl_exact.verify")  # the module (the package exports the function)
    restated = {  # verify's name: the checker's value
        "MARGIN_FLOOR": constants.MIN_MARGIN,
        "LIMIT_SLACK": constants.LIMIT_TOLERANCE,
        "FIRST_COLLISION_TOLERANCE": constants.FIRST_COLLISION_TOLERANCE,
        "_CHECKER_GJK_TOL": constants.GJK_TOLERANCE,
        "_CHECKER_ROUNDING": constants.ROUNDING_SLACK,
        "_PARALLEL": constants.PARALLEL_TOLERANCE,
    }
    for name, value in restated.items():
        assert getattr(verify, name) == value, name
    assert verify.evaluated_slack(1e-3) == pytest.approx(1.001e-6 + 1e-9 + 1e-12, rel=1e-12)
