"""The depth-scan scene ``table-scan``: a UR5 at a table it knows only from a simulated scan.
It loads, plans from the CLI with A-SBL and RRTConnect on the exact validator, and the returned
path is judged free by the independent judge against the scan's *points*."""

from __future__ import annotations

import json

import numpy as np
import pytest

import scenes
from conftest import robot_oracle
from ompl_exact.cli import main
from oracle import assert_path_free
from scenes import scan


@pytest.fixture(scope="module")
def table():
    return scenes.load("table-scan")


def test_scan_is_deterministic_and_on_the_objects():
    a, b = scan.table_scan(), scan.table_scan()
    assert np.array_equal(a, b) and len(a) > 5000
    c = scan.table_scan(seed=1)
    assert not np.array_equal(a, c) and a.shape == c.shape  # the noise moves points along their rays
    # Every point lies on the table or an object (within the noise): nothing floats in the air.
    (cx, cy, cz), (sx, sy, sz) = scan.TABLE
    on_table = (np.abs(a[:, 0] - cx) <= sx / 2 + 0.01) & (np.abs(a[:, 1] - cy) <= sy / 2 + 0.01)
    assert on_table.all()
    assert a[:, 2].min() > -0.05 and a[:, 2].max() < 0.31
    # The robot's self-filter left nothing at its base.
    assert not np.any((np.hypot(a[:, 0], a[:, 1]) < scan.SELF_FILTER) & (a[:, 2] < 0.1))
    with pytest.raises(ValueError):
        scan.table_scan(cameras=3)


def test_scene_world_holds_the_cloud(table):
    w = table.world
    cloud = w.point_clouds["scan"]
    assert cloud.resolution == 0.01 and len(cloud.points) == len(scan.table_scan())
    # The points are in their voxels, and the start and goal keep clear of the voxels by 5 mm.
    assert w.is_valid(table.start, 0.005) and w.is_valid(table.goal, 0.005)
    # UR5's wrist pins are smaller than a 1 cm voxel diagonal: listed, as ompl_exact.pointcloud says.
    assert {b for _, b, _, _ in w.cloud_small_parts()} == {"wrist_3_link_0"}


@pytest.mark.parametrize("planner", ["asbl", "rrtconnect"])
def test_plans_from_the_cli_and_the_path_is_judged_free_against_the_points(table, tmp_path, planner):
    out = tmp_path / "result.json"
    code = main(["plan", "--quiet", "--scene", "table-scan", "--planner", planner, "--time", "60",
                 "--out", str(out)])
    data = json.loads(out.read_text())
    assert code == 0 and data["certified"] is True, data["message"]
    path = [np.array(q) for q in data["path"]]
    assert np.allclose(path[0], table.start) and np.allclose(path[-1], table.goal)
    oracle = robot_oracle(table.world, "ur5")  # judges the cloud by its points (ompl_exact.judge)
    assert_path_free(oracle, path, what=f"{planner} path")


def test_the_straight_segment_hits_the_points(table):
    """The judge against the points is not blind: the straight start-goal segment, which the
    checker finds colliding, cuts into the scan's points too."""
    verdict = robot_oracle(table.world, "ur5").check(table.start, table.goal)
    assert verdict.collides and "scan" in verdict.pair
