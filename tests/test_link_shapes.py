"""The linkage scenes' ``link_shape`` option and the link-representation benchmark (ompl_exact_bench.link_shapes)."""

from __future__ import annotations

import coal
import pytest

import scenes
from ompl_exact.errors import InvalidArgumentError
from ompl_exact_bench import link_shapes


def test_link_shape_option_builds_each_representation_and_names_the_valid_ones():
    kinds = {shape: type(scenes.load("lattice", link_shape=shape).world.collision_model.geometryObjects[0].geometry)
             for shape in ("prism", "convex")}
    assert issubclass(kinds["prism"], coal.BVHModelBase) and issubclass(kinds["convex"], coal.ConvexBase)
    with pytest.raises(InvalidArgumentError, match="valid: prism, convex, capsule, box"):
        scenes.load("lattice", link_shape="blob")


@pytest.mark.slow
def test_compare_smooths_one_walk_path_with_both_representations():
    rows = link_shapes.compare("lattice", steps=20, rounds=1)
    assert [r["shape"] for r in rows] == list(link_shapes.SHAPES)
    assert len({r["walk_segments"] for r in rows}) == 1 and rows[0]["walk_segments"] > 0
    assert all(r["pair_queries"] > 0 and r["shortcuts"] + r["rejected"] > 0 for r in rows)
    assert "median" in link_shapes.markdown("lattice", rows)
    with pytest.raises(InvalidArgumentError, match="valid: tori, lattice, lattice-9"):
        link_shapes.compare("cage", steps=1)
