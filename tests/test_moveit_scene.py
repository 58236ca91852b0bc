"""MoveIt's ``.scene`` text format (scenes.moveit): both format versions, every shape, errors
naming the file and the line, a world written and read back with the same geometry, the file
from ``scenes.load`` / a TOML scene / the CLI, and a fuzz (mutated files raise typed errors only)."""

from __future__ import annotations

import json
import math

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
import scenes
from ompl_exact.cli import main
from ompl_exact.errors import InvalidArgumentError, InvalidGeometryError, ModelFileError, OmplExactError
from scenes import moveit
from scenes.errors import SceneFileError

#: A newer-format file (object poses, subframes) with every shape kind.
NEW = """cell
* table
0.6 0 0.2
0 0 0 1
1
box
0.4 0.8 0.04
0 0 0
0 0 0 1
0.5 0.5 0.5 1
0
* posts with space
0.5 0.45 0.3
0 0 0.7071067811865476 0.7071067811865476
2
cylinder
0.02 0.6
0 0 0
0 0 0 1
0 0 0 0
sphere
0.05
0.1 0 0.35
0 0 0 1
1 0 0 1
1
tip 0 0 0.4 0 0 0 1
* funnel
-0.4 0.3 0.3
0.7071067811865476 0 0 0.7071067811865476
1
cone
0.05 0.1
0 0 0
0 0 0 1
0 0 0 0
0
* wedge
-0.5 -0.4 0.2
0 0 0 1
1
mesh
4 4
0 0 0
0.1 0 0
0 0.1 0
0 0 0.1
0 2 1
0 1 3
0 3 2
1 2 3
0 0 0
0 0 0 1
0 0 0 0
0
* floor
0 0 0
0 0 0 1
1
plane
0 0 1 0.05
0 0 0
0 0 0 1
0 0 0 0
0
.
"""

#: The older format: no object pose, no subframes; shape poses in the world.
OLD = """old cell
* box1
1
box
0.1 0.2 0.3
0.6 0.2 0.4
0 0 0 1
0 0 0 0
.
"""


def test_new_format_every_shape():
    sc = moveit.parse_scene(NEW, "cell.scene")
    assert sc.name == "cell" and sc.new_format
    assert [o.id for o in sc.objects] == ["table", "posts with space", "funnel", "wedge", "floor"]
    posts = sc.objects[1]
    assert [s.kind for s in posts.shapes] == ["cylinder", "sphere"] and list(posts.subframes) == ["tip"]
    w = oe.CollisionWorld.from_robot("ur5")
    names = moveit.add_to_world(w, sc)
    assert names == ["table", "posts with space/0", "posts with space/1", "funnel", "wedge", "floor"]
    M = w.placements(np.zeros(6))
    idx = {b.name: b.index for b in w.bodies}
    # The sphere: object pose (yaw 90°) · shape pose (0.1, 0, 0.35).
    assert np.allclose(M[idx["posts with space/1"]].translation, [0.5, 0.55, 0.65])
    assert w.halfspaces["floor"].normal == (0.0, 0.0, 1.0) and w.halfspaces["floor"].offset == pytest.approx(-0.05)
    g = w.collision_model.geometryObjects[idx["wedge"]].geometry
    assert isinstance(g, coal.BVHModelOBBRSS) and g.num_tris == 4


def test_old_format():
    sc = moveit.parse_scene(OLD, "old.scene")
    assert not sc.new_format and sc.name == "old cell"
    w = oe.CollisionWorld.from_robot("ur5")
    moveit.add_to_world(w, sc, prefix="m/")
    b = w.body("m/box1")
    assert np.allclose(w.placements(np.zeros(6))[b.index].translation, [0.6, 0.2, 0.4])


@pytest.mark.parametrize("text, line, words", [
    ("", 1, "empty"),
    ("s\n* a\n1\nbox\n0.1 0.2\n", 5, "file ends"),
    ("s\n* a\n1\nbox\n0.1 x 0.3\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n", 5, "expected a number"),
    ("s\n* a\n1\nbox\n0.1 -0.2 0.3\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n", 4, "> 0"),
    ("s\n* a\n1\ntorus\n0.1\n", 4, "unknown shape type 'torus'"),
    ("s\n* a\n1\nsphere\n0.1\n0 0 0\n0 0 0 2\n0 0 0 0\n.\n", 7, "unit quaternion"),
    ("s\n* a\n1\nsphere\n0.1\n0 0 0\n0 0 0 1\n0 0 0\n", 8, "file ends"),
    ("s\n* a\n1\nsphere\nnan\n", 5, "finite"),
    ("s\n* a\n1\nmesh\n3 1\n0 0 0\n1 0 0\n0 1 0\n0 1 5\n", 9, "out of range"),
    ("s\n* a\n-1\n", 3, "whole number"),
    ("s\n+ a\n", 2, "unknown marker"),
    ("s\n*\n", 2, "object id missing"),
    ("s\n* a\n0\n* a\n0\n.\n", 4, "appears twice"),
    ("s\n* a\n1 2 3\n0 0 0 1\n1\nplane\n0 0 0 1\n0 0 0\n0 0 0 1\n0 0 0 0\n0\n.\n", 6, "normal"),
])
def test_malformed_files_name_the_line(text, line, words):
    with pytest.raises(SceneFileError) as e:
        moveit.parse_scene(text, "bad.scene")
    assert f"bad.scene:{line}:" in str(e.value) and words in str(e.value), str(e.value)


def test_missing_file_and_world_refusals(tmp_path):
    with pytest.raises(ModelFileError, match="not found"):
        moveit.read_scene(tmp_path / "none.scene")
    w = oe.CollisionWorld.from_robot("ur5")
    sc = moveit.parse_scene("s\n* base_link_0\n1\nsphere\n0.1\n3 0 0\n0 0 0 1\n0 0 0 0\n.\n", "dup.scene")
    with pytest.raises(SceneFileError, match=r"dup\.scene:4: .*already exists"):
        moveit.add_to_world(w, sc)


def _geometry_signature(world, name):
    go = world.collision_model.geometryObjects[world.body(name).index]
    g = go.geometry
    M = np.asarray(go.placement.homogeneous)
    if isinstance(g, coal.BVHModelBase):
        return ("mesh", np.array(g.vertices()).round(12).tolist(), M.round(12).tolist())
    params = {coal.Box: lambda: np.asarray(g.halfSide).tolist(), coal.Sphere: lambda: [g.radius],
              coal.Cylinder: lambda: [g.radius, g.halfLength], coal.Cone: lambda: [g.radius, g.halfLength]}
    return (type(g).__name__, params[type(g)](), M.round(12).tolist())


def test_round_trip_same_geometry(tmp_path):
    w = oe.CollisionWorld.from_robot("ur5")
    R = pin.utils.rotate("z", 0.7) @ pin.utils.rotate("x", -0.4)
    w.add_obstacle("box", coal.Box(0.1, 0.2, 0.3), (R, np.array([0.5, -0.2, 0.3])))
    w.add_obstacle("ball", coal.Sphere(0.04), [0.4, 0.4, 0.5])
    w.add_obstacle("post", coal.Cylinder(0.02, 0.8), [-0.5, 0.3, 0.4])
    w.add_obstacle("cone", coal.Cone(0.05, 0.2), (R.T, np.array([-0.3, -0.5, 0.2])))
    V = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], dtype=float)
    w.add_obstacle("tet", oe.mesh(V, [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]), [0.1, -0.6, 0.2])
    w.add_point_cloud("cloud", np.random.default_rng(0).uniform([0.3, 0.3, 0.0], [0.5, 0.5, 0.1], (50, 3)), 0.02)
    w.add_halfspace("floor", [0, 0, 1], -0.05)
    path = moveit.write_scene(tmp_path / "cell.scene", w, "cell")
    back = oe.CollisionWorld.from_robot("ur5")
    moveit.add_to_world(back, moveit.read_scene(path))
    obstacles = [b.name for b in w.bodies if b.owner is None]
    assert obstacles == [b.name for b in back.bodies if b.owner is None]
    for name in obstacles:
        if name == "floor":
            assert back.halfspaces["floor"] == w.halfspaces["floor"]
            continue
        assert _geometry_signature(back, name) == _geometry_signature(w, name), name
    # And the distances to the robot agree at a configuration.
    q = np.array([0.3, -1.2, 1.0, 0.2, 0.5, 0.0])
    assert np.allclose(back.pair_distances(q), w.pair_distances(q), atol=1e-9)
    capsule = oe.CollisionWorld.from_robot("ur5").add_obstacle("cap", coal.Capsule(0.1, 0.2))
    with pytest.raises(InvalidGeometryError, match="Capsule"):
        moveit.dumps_scene(capsule)


Q_START = "0.3,-1.2,1.0,0.2,0.5,0.0"
Q_GOAL = "-1.0,-1.4,1.2,0.0,-0.5,0.3"


def _cell(tmp_path):
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("post", coal.Box(0.08, 0.08, 1.0), [0.0, 0.45, 0.5])
    w.add_halfspace("floor", [0, 0, 1], -0.05)
    return moveit.write_scene(tmp_path / "cell.scene", w, "cell")


def test_load_with_robot_start_goal_and_from_toml(tmp_path):
    path = _cell(tmp_path)
    start, goal = [float(x) for x in Q_START.split(",")], [float(x) for x in Q_GOAL.split(",")]
    s = scenes.load(path, robot="ur5", start=start, goal=goal)
    assert s.name == "cell" and {"post", "floor"} <= set(s.world.body_names)
    with pytest.raises(InvalidArgumentError, match="robot, start"):
        scenes.load(path)
    with pytest.raises(OmplExactError):
        scenes.load(path, robot="ur5", start=start[:3], goal=goal)
    toml = tmp_path / "cell.toml"
    toml.write_text(f'start = [{Q_START}]\ngoal = [{Q_GOAL}]\n[[robots]]\nrobot = "ur5"\n'
                    f'[[obstacles]]\nmoveit = "cell.scene"\nprefix = "m/"\n')
    t = scenes.load(toml)
    assert {"m/post", "m/floor"} <= set(t.world.body_names)
    assert np.allclose(t.world.pair_distances(start), s.world.pair_distances(start))


def test_cli_plans_on_a_moveit_scene(tmp_path):
    path = _cell(tmp_path)
    out = tmp_path / "r.json"
    code = main(["plan", "--quiet", "--scene", str(path), "--robot", "ur5", f"--start={Q_START}", f"--goal={Q_GOAL}",
                 "--planner", "rrtconnect", "--time", "20", "--out", str(out)])
    assert code == 0 and json.loads(out.read_text())["certified"] is True
    assert main(["plan", "--quiet", "--scene", str(path), f"--start={Q_START}", f"--goal={Q_GOAL}"]) == 2
    assert main(["plan", "--quiet", "--scene", "cage", "--robot", "ur5"]) == 2


# ----------------------------------------------------------------------------- fuzz
def _mutate(text: str, rng: np.random.Generator) -> str:
    tokens = text.split("\n")
    kind = rng.integers(6)
    i = int(rng.integers(len(tokens)))
    if kind == 0:      # drop a line
        del tokens[i]
    elif kind == 1:    # duplicate a line
        tokens.insert(i, tokens[i])
    elif kind == 2:    # replace a word by junk, a huge or a non-finite number
        words = tokens[i].split(" ")
        words[int(rng.integers(len(words)))] = str(rng.choice(["x", "-1", "1e400", "nan", "99999999999", "*", ".",
                                                               "0", "-0.5", "mesh", "box"]))
        tokens[i] = " ".join(words)
    elif kind == 3:    # truncate the file
        tokens = tokens[:i]
    elif kind == 4:    # swap two lines
        j = int(rng.integers(len(tokens)))
        tokens[i], tokens[j] = tokens[j], tokens[i]
    else:              # random bytes inside a line
        tokens[i] = tokens[i][: len(tokens[i]) // 2] + "".join(chr(int(c)) for c in rng.integers(32, 127, 3))
    return "\n".join(tokens)


def test_fuzz_mutated_files_only_raise_typed_errors(tmp_path):
    rng = np.random.default_rng(26)
    counts = {"ok": 0, "SceneFileError": 0}
    p = tmp_path / "fuzz.scene"
    for k in range(300):
        p.write_text(_mutate(NEW if k % 3 else OLD, rng))
        try:
            w = oe.CollisionWorld.from_robot("ur5")
            moveit.add_to_world(w, moveit.read_scene(p))
            counts["ok"] += 1
        except SceneFileError as exc:
            counts["SceneFileError"] += 1
            assert str(p) in str(exc) and ":" in str(exc)
    assert counts["SceneFileError"] > 100 and counts["ok"] > 10, counts
    assert math.isfinite(counts["ok"])
