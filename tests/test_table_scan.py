"""The depth-scan scene ``table-scan``: a UR5 at a table it knows only from a simulated scan.
It loads, plans from the CLI with A-SBL and RRTConnect on the exact validator, and the returned
path is judged free by the independent judge against the scan's *points*."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import ompl_exact as oe
import scenes
from conftest import mixed_segments, robot_exclusions, robot_oracle
from ompl_exact import SegmentChecker, _compiled
from ompl_exact.cli import main
from ompl_exact.reference import ReferenceKernel
from ompl_exact.settings import CheckerConfig, pair_settings
from oracle import Oracle, assert_free, assert_path_free, assert_witness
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


def test_arm_segments_near_the_scan_are_judged_sound(table):
    """Random and short segments of the UR5 among the scan, both backends: free verdicts judged
    against the points, collision witnesses against the voxels the checker certifies against."""
    w = table.world
    points_oracle = robot_oracle(w, "ur5")
    voxels_oracle = Oracle(w, robot_exclusions("ur5"), clouds="voxels")
    segments = mixed_segments(w, np.random.default_rng(7), 16, (0.05, 0.5))
    for backend in ("python", "compiled"):
        checker = SegmentChecker(w, 0.0, backend=backend)
        counts = {"free": 0, "collision": 0}
        for i, (a, b) in enumerate(segments):
            r = checker.check(a, b)
            if r.free:
                assert_free(points_oracle, a, b, what=f"{backend} segment {i}")
            else:
                assert_witness(voxels_oracle, a, b, r, what=f"{backend} segment {i}: witness")
            counts["free" if r.free else "collision"] += 1
        assert counts["free"] > 2 and counts["collision"] > 2, counts


def test_certificate_of_a_scan_path_verifies(table):
    path = [table.start, np.array([-0.3, -1.6, 1.6, 1.2, 1.0, 0.0]), table.goal]
    cert = oe.certify(table.world, path, 0.001)
    result = oe.verify(table.world, cert)
    assert result.ok, result.reason


@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_eta_of_arm_links_is_below_their_distance_to_the_points(table, backend):
    """η of every link–scan pair, at configurations near the scan, against the judge's distance to
    the points (each a 1 µm tetrahedron around it: at most 1 µm below the exact distance)."""
    w = table.world
    config = CheckerConfig(0.0, break_distance=0.05)
    settings = pair_settings(w, config)
    if backend == "python":
        kernel = ReferenceKernel(w, settings.margins, 0.05)
        etas = lambda q: kernel.etas(kernel.point(q))  # noqa: E731
    else:
        eng = _compiled.CompiledEngine(w, settings, config)._engine
        etas = lambda q: [None if math.isnan(e) else e for e in eng.eta_all(q, w.nq, 0.05)]  # noqa: E731
    judge = oe.Judge(w)
    scan_pairs = [k for k, p in enumerate(judge.names) if "scan" in p]
    index = {p: k for k, p in enumerate(w.pairs)}
    rng = np.random.default_rng(12)
    checked = 0
    for q in [table.start + rng.normal(scale=0.4, size=6) for _ in range(25)]:
        q = np.clip(q, w.lower, w.upper)
        e = etas(q)
        for k in scan_pairs:
            d = judge.pair_distance(k, q)
            eta = e[index[judge.names[k]]]
            if eta is not None:
                checked += 1
                assert eta <= d + 1e-6, (judge.names[k], eta, d)
    assert checked > 50
