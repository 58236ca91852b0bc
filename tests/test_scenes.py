"""Built-in scenes: each loads, is a real planning problem, has the paper's sizes, is
deterministic, round-trips through a scene file; goals work as OMPL goals; the CLI lists them."""

from __future__ import annotations

import argparse
import functools
import gc
import hashlib
import io

import coal
import numpy as np
import pytest
from ompl import geometric as og
from ompl import util as ou

import scenes
from ompl_exact import SegmentChecker
from ompl_exact.cli import scenes as cli
from ompl_exact.errors import InvalidArgumentError, UnknownNameError
from ompl_exact.linkage import prism
from scenes import meshes
from scenes.spec import clear_cache

ou.setLogLevel(ou.LogLevel.LOG_WARN)

ARM_SCENES = ["cage", "cage-gun", "thin-rod", "machine-tool", "workshop", "car-body"]
LINKAGE_SCENES = ["tori", "lattice", "lattice-9"]
SENSOR_SCENES = ["table-scan"]   # worlds from sensors: a simulated depth scan (scenes.scan)
DOF = {"cage": 6, "cage-gun": 6, "thin-rod": 6, "machine-tool": 6, "workshop": 6, "car-body": 36,
       "tori": 40, "lattice": 20, "lattice-9": 180, "table-scan": 6}


@functools.cache
def scene(name: str) -> scenes.Scene:
    return scenes.load(name)


def within(value: float, target: float, rel: float = 0.2) -> bool:
    return abs(value - target) <= rel * target


def mesh_digest(world) -> dict[str, str]:
    """sha256 of vertex and triangle bytes of every mesh body."""
    out = {}
    for go in world.collision_model.geometryObjects:
        g = go.geometry
        if not hasattr(g, "num_tris"):
            continue
        V = np.array(g.vertices(), dtype=np.float64)
        T = np.array([[t[0], t[1], t[2]] for t in (g.tri_indices(i) for i in range(g.num_tris))], dtype=np.int64)
        out[go.name] = hashlib.sha256(V.tobytes() + T.tobytes()).hexdigest()
    return out


# ----------------------------------------------------------------------------- registry
def test_names_and_unknown_name():
    assert scenes.names() == ARM_SCENES[:3] + ARM_SCENES[3:] + LINKAGE_SCENES + SENSOR_SCENES
    with pytest.raises(UnknownNameError) as e:
        scenes.load("cagee")
    assert "cage-gun" in str(e.value) and "lattice-9" in str(e.value)


def test_unknown_option_lists_valid_ones():
    with pytest.raises(UnknownNameError) as e:
        scenes.load("cage", wire=0.002)
    assert "wire_radius" in str(e.value) and "start" in str(e.value)
    assert set(scenes.options("cage")) >= {"wire_radius", "spacing", "size", "start", "goal"}


def test_option_that_breaks_the_problem_is_a_typed_error():
    with pytest.raises(InvalidArgumentError) as e:
        scenes.load("cage", wire_radius=0.045)     # fat wires: the default start collides
    assert "start" in str(e.value) or "goal" in str(e.value)


def test_options_change_geometry():
    thin = scenes.load("cage", wire_radius=0.002)
    assert thin.world.obstacle_triangles == scene("cage").world.obstacle_triangles
    g = [go for go in thin.world.collision_model.geometryObjects if go.name == "cage"][0].geometry
    V = np.array(g.vertices())
    # The first wire is a vertical post: its vertices lie at the wire radius from its axis.
    geometry = thin.spec["obstacles"][1]["geometry"]
    post = meshes.cage_wire_axes(geometry["size"], geometry["spacing"])[0]
    seg = 2 * geometry["segments"]
    r = np.linalg.norm(V[:seg, :2] - post[0][:2], axis=1)
    assert np.allclose(r, 0.002)


# ----------------------------------------------------------------------------- each scene
@pytest.mark.parametrize("name", scenes.names())
def test_scene_loads_with_a_valid_problem(name):
    s = scene(name)
    w = s.world
    f = s.figures
    assert f["dof"] == DOF[name] == w.nq == s.start.shape[0]
    assert f["bodies"] == len(w.bodies) and f["pairs"] == len(w.pairs) > 0
    assert s.description and s.paper
    assert np.all(s.lower >= w.lower) and np.all(s.upper <= w.upper)
    assert np.all(s.start >= s.lower) and np.all(s.start <= s.upper)
    assert w.is_valid(s.start)
    if name in ARM_SCENES + SENSOR_SCENES:
        assert "UR" in s.description and ("stand" in s.description or name in SENSOR_SCENES)
        assert s.goal is not None and s.goal_region is None
        assert w.is_valid(s.goal)
        assert w.is_valid(s.start, 0.005) and w.is_valid(s.goal, 0.005)
        assert s.in_goal(s.goal) and not s.in_goal(s.start)
    else:
        g = s.goal_region
        assert s.goal is None and g is not None
        assert w.is_valid(g.seed) and s.in_goal(g.seed)
        assert not s.in_goal(s.start)
        assert g.distance(w, s.start) > 1.0 and g.distance(w, g.seed) == 0.0


@pytest.mark.parametrize("name", ARM_SCENES + SENSOR_SCENES)
def test_straight_segment_collides(name):
    s = scene(name)
    r = SegmentChecker(s.world, 1e-3).check(s.start, s.goal)
    assert r.free is False
    assert 0.0 < r.t < 1.0


def test_thin_rod_collision_is_the_rod():
    s = scene("thin-rod")
    r = SegmentChecker(s.world, 1e-3).check(s.start, s.goal)
    assert "rod" in r.pair
    bare = scenes.builtin_spec("thin-rod")
    bare["robots"][0].pop("tools")
    from scenes.spec import build
    arm_only = build(bare, "thin-rod without rod")
    assert SegmentChecker(arm_only.world, 1e-3).check(s.start, s.goal).free


def test_triangle_counts_match_the_paper():
    tri = {n: scene(n).figures["obstacle_triangles"] for n in ("machine-tool", "workshop", "car-body")}
    assert within(tri["machine-tool"], 34_000)
    assert within(tri["workshop"], 75_000)
    assert within(tri["car-body"], 20_000)
    tori = scene("tori").world
    toruses = [b for b in tori.bodies if b.name.startswith("torus")]
    assert len(toruses) == 3 and all(within(b.triangles, 6_300) for b in toruses)
    # The linkage scenes' links are the paper's 16-triangle prisms (320 per 20-link chain), held
    # as the convex solids they bound (10 vertices each; ompl_exact.linkage).
    assert prism(0.07, 0.005).num_tris * 20 == 320
    for name, chains in (("tori", 2), ("lattice", 1), ("lattice-9", 9)):
        links = [go.geometry for go in scene(name).world.collision_model.geometryObjects if go.parentJoint > 0]
        assert len(links) == 20 * chains
        assert all(isinstance(g, coal.ConvexBase) and g.num_points == 10 for g in links)


def test_cage_with_separate_wires_like_the_paper():
    s = scenes.load("cage", separate_wires=True)
    wires = [b for b in s.world.bodies if b.name.startswith("wire")]
    assert len(wires) > 50
    assert sum(b.triangles for b in wires) == scene("cage").world.body("cage").triangles
    assert s.world.is_valid(s.start) and s.world.is_valid(s.goal)


def test_cage_wires_are_thin_and_one_bvh():
    s = scene("cage")
    cage = [b for b in s.world.bodies if b.name == "cage"]
    assert len(cage) == 1 and cage[0].triangles > 1000
    assert s.spec["obstacles"][1]["geometry"]["wire_radius"] <= 0.003
    assert [f.name for f in s.world.model.frames].count("tool0") == 1
    gun = scene("cage-gun").world.body("gun")
    assert gun.link == "tool0" and gun.triangles > 500


def test_car_body_has_six_arms_and_arm_arm_pairs():
    w = scene("car-body").world
    assert w.robot_prefixes == [f"r{k}/" for k in range(1, 7)]
    arm_arm = [p for p in w.pairs if p[0].split("/")[0] != p[1].split("/")[0] and "car" not in p and "floor" not in p]
    assert len(arm_arm) >= 15 * 49


def test_linkages_can_retract_below_the_plate():
    """Geometry for the random walk: link 1 never reaches the plate, whatever its joint angle, so
    every chain can swing down through its hole; the hanging chains are free (the goal seed)."""
    for name in LINKAGE_SCENES:
        s = scene(name)
        w = s.world
        links = [b for b in w.bodies if not b.is_static]
        assert len(links) == DOF[name]
        first = [b.name for b in links if b.name.endswith("link1")]
        assert len(first) == DOF[name] // 20
        region = scenes.GoalRegionSpec(s.goal_region.below_z, tuple(first), s.goal_region.seed)
        rng = np.random.default_rng(0)
        for _ in range(20):
            q = rng.uniform(s.lower, s.upper)
            assert region.height(w, q) < s.goal_region.below_z - 0.2


# ----------------------------------------------------------------------------- determinism
@pytest.mark.parametrize("builder", ["cage", "torus_obstacle", "lattice_stack", "welding_gun", "machine_tool",
                                     "workshop", "car_body"])
def test_procedural_meshes_are_deterministic(builder):
    a = getattr(meshes, builder)()
    b = getattr(meshes, builder)()
    assert a.vertices.tobytes() == b.vertices.tobytes()
    assert a.triangles.tobytes() == b.triangles.tobytes()


@pytest.mark.slow
def test_loading_is_deterministic_across_cache_clears():
    for name in ("cage", "tori", "car-body"):
        first = mesh_digest(scenes.load(name).world)
        clear_cache()
        second = mesh_digest(scenes.load(name).world)
        assert first == second and first


def test_warm_load_reuses_meshes():
    a = scene("workshop").world.collision_model.geometryObjects
    b = scenes.load("workshop").world.collision_model.geometryObjects
    ga = [go.geometry for go in a if go.name == "workshop"][0]
    gb = [go.geometry for go in b if go.name == "workshop"][0]
    assert ga.num_tris == gb.num_tris
    assert np.array(ga.vertices()).tobytes() == np.array(gb.vertices()).tobytes()


# ----------------------------------------------------------------------------- round trip
def _same_scene(a: scenes.Scene, b: scenes.Scene) -> None:
    assert (a.name, a.description, a.paper) == (b.name, b.description, b.paper)
    assert a.figures == b.figures
    assert a.world.body_names == b.world.body_names
    assert a.world.pairs == b.world.pairs
    assert a.world.joint_names == b.world.joint_names
    for x, y in ((a.start, b.start), (a.lower, b.lower), (a.upper, b.upper)):
        assert x.tobytes() == y.tobytes()
    if a.goal is not None:
        assert a.goal.tobytes() == b.goal.tobytes()
    else:
        ga, gb = a.goal_region, b.goal_region
        assert (ga.below_z, ga.bodies, ga.spread) == (gb.below_z, gb.bodies, gb.spread)
        assert ga.seed.tobytes() == gb.seed.tobytes()
    pa, pb = a.world.placements(a.start), b.world.placements(b.start)
    for ma, mb in zip(pa, pb):
        assert np.array_equal(ma.homogeneous, mb.homogeneous)
    for ga, gb in zip(a.world.collision_model.geometryObjects, b.world.collision_model.geometryObjects):
        assert type(ga.geometry) is type(gb.geometry)
        assert np.array_equal(ga.placement.homogeneous, gb.placement.homogeneous)


@pytest.mark.parametrize("name", scenes.names())
def test_export_loads_back_identical(name, tmp_path):
    s = scene(name)
    path = scenes.export(s, tmp_path / f"{name}.toml")
    back = scenes.load(str(path))
    _same_scene(s, back)
    assert mesh_digest(back.world) == mesh_digest(s.world)
    again = scenes.export(back, tmp_path / "again.toml")
    assert again.read_text() == path.read_text()


# ----------------------------------------------------------------------------- OMPL goals
def test_goal_state_for_arm_scenes():
    s = scene("cage")
    ss = s.make_setup("discrete")
    g = ss.getGoal()
    st = g.getState()
    assert [st[i] for i in range(6)] == list(s.goal)
    b = ss.getStateSpace().getBounds()
    assert b.low[0] == s.lower[0] and b.high[5] == s.upper[5]


def test_region_goal_overrides_reach_ompl():
    s = scene("lattice")
    ss = s.make_setup("discrete")
    si = ss.getSpaceInformation()
    goal = ss.getGoal()
    assert isinstance(goal, scenes.RegionGoal)
    seed, start = si.allocState(), si.allocState()
    for i in range(s.world.nq):
        seed[i] = float(s.goal_region.seed[i])
        start[i] = float(s.start[i])
    assert goal.isSatisfied(seed) and not goal.isSatisfied(start)
    assert goal.distanceGoal(seed) == 0.0 and goal.distanceGoal(start) > 1.0
    sample = si.allocState()
    for _ in range(5):
        goal.sampleGoal(sample)
        q = np.array([sample[i] for i in range(s.world.nq)])
        assert s.in_goal(q) and s.world.is_valid(q)
    assert goal.maxSampleCount() > 0 and goal.couldSample()


SMALL_REGION = """
name = "small-region"
start = [0.0, 0.0, 0.0]
[goal_region]
below_z = -0.005
seed = [3.141592653589793, 0.0, 0.0]
[[linkages]]
name = "l"
links = 3
length = 0.1
radius = 0.01
axes = "zy"
base = { xyz = [0.0, 0.0, -0.12], rpy = [0.0, -1.5707963267948966, 0.0] }
[[obstacles]]
name = "plate"
geometry = { builtin = "lattice", width = 0.6, height = 0.6, holes = [1, 1], bar_width = 0.2, thickness = 0.01 }
"""


def _solve_region(path, planner):
    s = scenes.load(str(path))
    ss = s.make_setup("exact")
    si = ss.getSpaceInformation()
    ss.setPlanner(planner(si))
    gc.collect()                 # the Python goal must survive without a Python reference
    ss.solve(10.0)
    ok = ss.haveExactSolutionPath()
    last = None
    if ok:
        p = ss.getSolutionPath()
        st = p.getState(p.getStateCount() - 1)
        last = np.array([st[i] for i in range(3)])
    return s, ok, last, ss.getGoal()


@pytest.mark.parametrize("planner", [og.RRTConnect, og.RRT])
def test_planners_reach_a_region_goal(planner, tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL_REGION)
    s, ok, last, goal = _solve_region(path, planner)
    assert ok and s.in_goal(last)
    if planner is og.RRTConnect:
        assert goal.samples > 0


# ----------------------------------------------------------------------------- CLI
def _cli(argv):
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    out, err = io.StringIO(), io.StringIO()
    code = cli.run(parser.parse_args(argv), out, err)
    return code, out.getvalue(), err.getvalue()


def test_cli_details_export_and_errors(tmp_path):
    code, out, _ = _cli(["cage"])
    assert code == 0 and "Fig. 6(a)" in out and "30 collision pairs" in out
    code, out, _ = _cli(["cage", "-o", "wire_radius=0.002", "--export", str(tmp_path / "c.toml")])
    assert code == 0 and (tmp_path / "c.toml").exists()
    assert scenes.load(str(tmp_path / "c.toml")).spec["obstacles"][1]["geometry"]["wire_radius"] == 0.002
    code, _, err = _cli(["nope"])
    assert code == 2 and "valid choices" in err
    code, _, err = _cli(["cage", "-o", "bogus=1"])
    assert code == 2 and "wire_radius" in err
    # Malformed file, a directory, an unwritable export path: all bad input, exit code 2.
    (tmp_path / "bad.toml").write_text("[[robots]]\nrobot = 'ur42'\n")
    code, _, err = _cli([str(tmp_path / "bad.toml")])
    assert code == 2 and "bad.toml" in err and "ur42" in err
    code, _, err = _cli([str(tmp_path)])
    assert code == 2 and "is a directory" in err
    code, _, err = _cli(["cage", "--export", str(tmp_path / "no" / "such" / "dir" / "c.toml")])
    assert code == 2 and "error:" in err and "None" not in err


def test_cli_table(monkeypatch):
    for name in scenes.names():      # fill the cache first: scene() calls scenes.load itself
        scene(name)
    monkeypatch.setattr(scenes, "load", lambda name, **kw: scene(name))
    code, out, _ = _cli([])
    assert code == 0
    for name in scenes.names():
        assert name in out
    assert f"{scene('lattice-9').figures['pairs']}" in out and "19,752" in out
