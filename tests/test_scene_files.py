"""Scene files: the TOML writer, a file using every feature, malformed files giving typed errors
that name the file and the key, and a fuzz test (mutated files: only typed errors, no hang)."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

import scenes
from ompl_exact.errors import ModelFileError
from scenes.errors import SceneFileError
from scenes.files import dumps

BOX_OBJ = "\n".join(
    [f"v {x} {y} {z}" for z in (-0.05, 0.05) for (x, y) in ((-0.05, -0.05), (0.05, -0.05), (0.05, 0.05), (-0.05, 0.05))]
    + [f"f {a} {b} {c}" for a, b, c in ((1, 3, 2), (1, 4, 3), (5, 6, 7), (5, 7, 8), (1, 2, 6), (1, 6, 5),
                                          (2, 3, 7), (2, 7, 6), (3, 4, 8), (3, 8, 7), (4, 1, 5), (4, 5, 8))]) + "\n"

UP = "[0.0, -1.5707963267948966, 0.0, -1.5707963267948966, 0.0, 0.0]"

ARM_FILE = f"""
# a user cell: every feature of the format
format = 1
name = "cell"
description = "UR5 with a rod among primitives"
start = {UP}
goal = [1.2, -1.5707963267948966, 0.4, -1.5707963267948966, 0.0, 0.0]
disable = [["r/rod", "r/wrist_2_link_0"]]

[bounds]
lower = [-3.2, -3.2, -3.1, -3.2, -3.2, -3.2]
upper = [3.2, 3.2, 3.1, 3.2, 3.2, 3.2]

[[robots]]
robot = "ur5"
prefix = "r/"
base = {{ xyz = [0.0, 0.0, 0.0], rpy = [0.0, 0.0, 0.3] }}

[[robots.tools]]
name = "rod"
link = "tool0"
placement = {{ xyz = [0.0, 0.0, 0.01] }}
geometry = {{ builtin = "thin_rod", length = 0.3, radius = 0.005 }}

[[obstacles]]
name = "table"
geometry = {{ box = [0.4, 0.8, 0.04] }}
placement = [1.3, 0.0, 0.5]

[[obstacles]]
name = "ball"
geometry = {{ sphere = 0.1 }}
placement = {{ xyz = [-1.2, 0.3, 0.4], quat = [0.0, 0.0, 0.0, 1.0] }}

[[obstacles]]
name = "post"
geometry = {{ cylinder = [0.03, 1.5] }}
placement = {{ matrix = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, -1.2], [0.0, 0.0, 1.0, 0.75], [0.0, 0.0, 0.0, 1.0]] }}

[[obstacles]]
name = "bar"
geometry = {{ capsule = [0.02, 1.0] }}
placement = {{ xyz = [0.0, 1.3, 1.0], rotation = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]] }}

[[obstacles]]
name = "part"
geometry = {{ mesh = "box.obj", scale = 2.0 }}
placement = [0.0, -1.3, 0.2]

[[obstacles]]
name = "grid"
geometry = {{ builtin = "lattice", width = 0.5, height = 0.5, holes = [2, 2], bar_width = 0.05 }}
placement = {{ xyz = [1.2, 1.2, 1.2] }}
"""

LINKAGE_FILE = """
name = "chain"
start = [0.0, 0.0, 0.0, 0.0]
[goal_region]
below_z = -0.005
seed = [3.141592653589793, 0.0, 0.0, 0.0]
spread = 0.2
[[linkages]]
name = "l"
links = 4
length = 0.1
radius = 0.01
axes = "zy"
limits = [-3.141592653589793, 3.141592653589793]
shape = "capsule"
base = { xyz = [0.0, 0.0, -0.15], rpy = [0.0, -1.5707963267948966, 0.0] }
[[obstacles]]
name = "plate"
geometry = { builtin = "lattice", width = 0.6, height = 0.6, holes = [1, 1], bar_width = 0.2, thickness = 0.01 }
"""


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "box.obj").write_text(BOX_OBJ)
    return tmp_path


def write(folder, text: str, name: str = "scene.toml"):
    p = folder / name
    p.write_text(text)
    return p


# ----------------------------------------------------------------------------- writer
def test_writer_round_trips_through_tomllib():
    doc = {
        "name": 'we"ird \\ name \n tab\t ünï \x01 \x7f',
        "x": -0.0, "tiny": 5e-324, "big": 1.7976931348623157e308, "third": 1 / 3, "n": -7, "flag": True,
        "inf": math.inf,
        "start": [float(x) for x in np.random.default_rng(0).uniform(-3, 3, 180)],
        "nested": [[1, 2], [3.5]], "empty": [],
        "bounds": {"lower": [0.0, 1.0], "weird key": "v", "inline": {"a": [1, 2], "b": {"c": "d"}}},
        "robots": [{"robot": "ur5", "tools": [{"name": "t", "geometry": {"box": [1.0, 2.0, 3.0]}}]},
                   {"robot": "ur10", "base": {"xyz": [0.0, 0.0, 1.0]}}],
    }
    back = tomllib.loads(dumps(doc))
    assert back == doc
    assert math.copysign(1.0, back["x"]) == -1.0


# ----------------------------------------------------------------------------- valid files
def test_file_with_every_feature(folder):
    s = scenes.load(write(folder, ARM_FILE))
    w = s.world
    assert s.name == "cell" and w.nq == 6
    assert {"r/rod", "table", "ball", "post", "bar", "part", "grid"} <= set(w.body_names)
    assert w.body("part").triangles == 12 and w.body("r/rod").link == "r/tool0"
    assert ("r/rod", "r/wrist_2_link_0") not in w.pairs and ("r/wrist_2_link_0", "r/rod") not in w.pairs
    assert s.lower[2] == -3.1 and s.upper[0] == 3.2
    P = dict(zip(w.body_names, w.placements(s.start)))
    assert np.allclose(P["post"].translation, [0.0, -1.2, 0.75])
    assert np.allclose(np.abs(P["bar"].rotation @ [0, 0, 1]), [0, 1, 0])       # capsule axis along y
    # export writes the mesh path absolute; the export loads back identical
    out = scenes.export(s, folder / "sub.toml")
    back = scenes.load(out)
    assert back.world.body_names == w.body_names and back.spec == s.spec
    assert str(folder / "box.obj") in out.read_text()


def test_linkage_file_with_goal_region(folder):
    s = scenes.load(write(folder, LINKAGE_FILE))
    assert s.world.nq == 4 and s.goal is None
    assert s.goal_region.bodies == ("l1", "l2", "l3", "l4")
    assert not s.in_goal(s.start) and s.in_goal(s.goal_region.seed)


def test_robot_from_urdf_and_srdf(folder):
    from ompl_exact.robots import robot_files, robot_spec

    urdf, srdf, share = robot_files(robot_spec("ur5"))
    text = ARM_FILE.replace('robot = "ur5"', f'urdf = "{urdf}"\nsrdf = "{srdf}"\npackage_dirs = ["{share}"]')
    s = scenes.load(write(folder, text))
    ref = scenes.load(write(folder, ARM_FILE, "ref.toml"))
    assert s.world.body_names == ref.world.body_names and s.world.pairs == ref.world.pairs
    assert scenes.load(scenes.export(s, folder / "urdf-out.toml")).spec["robots"][0]["urdf"] == str(urdf)


def test_name_defaults_to_the_file_name(folder):
    s = scenes.load(write(folder, LINKAGE_FILE.replace('name = "chain"\n', ""), "my-chain.toml"))
    assert s.name == "my-chain"


# ----------------------------------------------------------------------------- bad files
def replace(old: str, new: str):
    def f(text: str) -> str:
        assert old in text, old
        return text.replace(old, new, 1)
    return f


BAD = [
    ("syntax", replace("[bounds]", "[bounds"), SceneFileError, ["line"]),
    ("not utf8", lambda t: t.encode() + b"\xff\xfe", SceneFileError, ["UTF-8"]),
    ("missing start", replace(f"start = {UP}\n", ""), SceneFileError, ["start", "missing"]),
    ("start wrong type", replace(f"start = {UP}", 'start = "up"'), SceneFileError, ["start", "array of 6 numbers"]),
    ("start wrong length", replace(f"start = {UP}", "start = [0.0, 1.0]"), SceneFileError, ["start", "6"]),
    ("start out of bounds", replace(f"start = {UP}", "start = [3.3, 0.0, 0.0, 0.0, 0.0, 0.0]"), SceneFileError,
     ["start[0]", "outside"]),
    ("start in collision", replace("placement = [1.3, 0.0, 0.5]", "placement = [0.0, 0.0, 0.5]"), SceneFileError,
     ["start", "collision-free", "table"]),
    ("goal in collision", replace("goal = [1.2,", "goal = [0.0, -1.57, 3.1, 0.0, 0.0, 0.0] #"), SceneFileError,
     ["goal", "collision-free", "r/forearm_link_0"]),
    ("no goal", replace("goal = [1.2,", "# goal = [1.2,"), SceneFileError, ["goal", "exactly one"]),
    ("unknown primitive", replace("{ sphere = 0.1 }", "{ cone = 0.1 }"), SceneFileError,
     ["obstacles[1].geometry", "box, sphere"]),
    ("two shapes", replace("{ sphere = 0.1 }", "{ sphere = 0.1, box = [1, 1, 1] }"), SceneFileError,
     ["exactly one shape"]),
    ("negative size", replace("box = [0.4, 0.8, 0.04]", "box = [0.4, -0.8, 0.04]"), SceneFileError,
     ["obstacles[0].geometry.box", "> 0"]),
    ("bad placement length", replace("placement = [1.3, 0.0, 0.5]", "placement = [1.3, 0.0]"), SceneFileError,
     ["obstacles[0].placement", "3 numbers"]),
    ("bad rotation", replace("[0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]", "[0.0, 0.0, -2.0], [0.0, 1.0, 0.0]]"),
     SceneFileError, ["obstacles[3].placement", "rotation"]),
    ("bad quaternion", replace("quat = [0.0, 0.0, 0.0, 1.0]", "quat = [0.0, 0.0, 0.0, 2.0]"), SceneFileError,
     ["obstacles[1].placement.quat", "unit quaternion"]),
    ("unknown placement key", replace("{ xyz = [0.0, 1.3, 1.0],", "{ xzy = [0.0, 1.3, 1.0],"), SceneFileError,
     ["obstacles[3].placement.xzy", "unknown key"]),
    ("missing mesh", replace('mesh = "box.obj"', 'mesh = "nothere.obj"'), ModelFileError,
     ["obstacles[4].geometry.mesh", "nothere.obj"]),
    ("broken mesh", replace('mesh = "box.obj"', 'mesh = "scene.toml"'), ModelFileError,
     ["obstacles[4].geometry.mesh"]),
    ("unknown robot", replace('robot = "ur5"', 'robot = "irb2400"'), SceneFileError, ["robots[0].robot", "ur10"]),
    ("missing urdf", replace('robot = "ur5"', 'urdf = "arm.urdf"'), ModelFileError, ["robots[0].urdf", "arm.urdf"]),
    ("unknown link", replace('link = "tool0"', 'link = "flange"'), SceneFileError,
     ["robots[0].tools[0]", "flange"]),
    ("unknown builtin", replace('builtin = "lattice"', 'builtin = "latice"'), SceneFileError,
     ["obstacles[5].geometry.builtin", "lattice_stack"]),
    ("unknown builtin arg", replace("holes = [2, 2]", "holez = [2, 2]"), SceneFileError,
     ["obstacles[5].geometry.holez", "bar_width"]),
    ("builtin rejects", replace("bar_width = 0.05", "bar_width = 0.4"), SceneFileError,
     ["obstacles[5].geometry", "lattice"]),
    ("cage spacing zero", replace('builtin = "lattice", width = 0.5, height = 0.5, holes = [2, 2], bar_width = 0.05',
                                  'builtin = "cage", spacing = 0.0'), SceneFileError,
     ["obstacles[5].geometry.spacing", "> 0 m"]),
    ("huge tessellation", replace("radius = 0.005 }", "radius = 0.005, segments = 100000 }"), SceneFileError,
     ["segments", "256"]),
    ("duplicate name", replace('name = "ball"', 'name = "table"'), SceneFileError, ["obstacles[1]", "table"]),
    ("unknown top key", lambda t: "colour = 3\n" + t, SceneFileError, ["colour", "valid keys"]),
    ("bounds inverted", replace("lower = [-3.2,", "lower = [3.2,"), SceneFileError, ["bounds", "joint 0"]),
    ("unknown disabled body", replace('["r/rod", "r/wrist_2_link_0"]', '["r/rod", "nobody"]'), SceneFileError,
     ["disable[0]", "nobody"]),
    ("no robots", lambda t: t.split("[[robots]]")[0].replace("[bounds]", "[bounds]"), SceneFileError,
     ["robots"]),
    ("newer format", replace("format = 1", "format = 99"), SceneFileError, ["format", "newer"]),
]


@pytest.mark.parametrize("label,mutate,exc,words", BAD, ids=[b[0] for b in BAD])
def test_bad_files_give_typed_errors(folder, label, mutate, exc, words):
    text = mutate(ARM_FILE)
    p = folder / "scene.toml"
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    with pytest.raises(exc) as e:
        scenes.load(p)
    msg = str(e.value)
    assert str(p) in msg or label in ("missing urdf",) and "arm.urdf" in msg
    for w in words:
        assert w in msg, (w, msg)


@pytest.mark.parametrize("label,mutate,words", [
    ("seed outside region", replace("seed = [3.141592653589793,", "seed = [0.0,"), ["goal_region.seed"]),
    ("region and goal", lambda t: "goal = [0.0, 0.0, 0.0, 0.0]\n" + t, ["exactly one"]),
    ("unknown region body", replace("spread = 0.2", 'spread = 0.2\nbodies = ["l9"]'), ["goal_region.bodies", "l1"]),
    ("robot without prefix next to a linkage", lambda t: t + '\n[[robots]]\nrobot = "ur5"\n',
     ["robots[0].prefix", "prefix"]),
    ("too many links", replace("links = 4", "links = 5000"), ["links", "1000"]),
    ("bad axes", replace('axes = "zy"', 'axes = "zw"'), ["linkages[0].axes"]),
])
def test_bad_linkage_files(folder, label, mutate, words):
    p = write(folder, mutate(LINKAGE_FILE))
    with pytest.raises(SceneFileError) as e:
        scenes.load(p)
    for w in [str(p), *words]:
        assert w in str(e.value), (w, str(e.value))


def test_missing_file_and_options_on_files(folder):
    with pytest.raises(ModelFileError):
        scenes.load(folder / "missing.toml")
    with pytest.raises(ValueError):
        scenes.load(write(folder, LINKAGE_FILE), wire_radius=1.0)


# ----------------------------------------------------------------------------- fuzz
_POOL = [0, -1, 1, 2, 3.5, -1e9, 1e300, "x", "", True, [], [1, 2], [0.1, 0.2, 0.3], {}, {"a": 1}, [[1]],
         [{"b": 2}], "ur5", "box"]


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


def _structural(doc, rng):
    import copy

    doc = copy.deepcopy(doc)
    paths = [p for p in _paths(doc) if p]
    path = paths[rng.integers(len(paths))]
    parent = doc
    for k in path[:-1]:
        parent = parent[k]
    if rng.random() < 0.35:
        del parent[path[-1]]
    else:
        parent[path[-1]] = copy.deepcopy(_POOL[rng.integers(len(_POOL))])
    return dumps(doc).encode()


_TOKENS = ["true", '"s"', "[]", "{}", "-1", "1e400", "[[0]]"]


def _textual(text: str, rng) -> bytes:
    lines = text.splitlines(keepends=True)
    kind = rng.integers(6)
    if kind == 0:                                   # drop a line
        del lines[rng.integers(len(lines))]
    elif kind == 1:                                 # duplicate a line
        i = rng.integers(len(lines))
        lines.insert(i, lines[i])
    elif kind == 2:                                 # truncate
        return text.encode()[: rng.integers(len(text))]
    elif kind == 3:                                 # random bytes
        b = bytearray(text.encode())
        for _ in range(rng.integers(1, 8)):
            b[rng.integers(len(b))] = int(rng.integers(256))
        return bytes(b)
    elif kind == 4:                                 # swap two lines
        i, j = rng.integers(len(lines), size=2)
        lines[i], lines[j] = lines[j], lines[i]
    else:                                           # change a value's type
        i = rng.integers(len(lines))
        if " = " in lines[i]:
            key = lines[i].split(" = ")[0]
            lines[i] = f"{key} = {_TOKENS[rng.integers(len(_TOKENS))]}\n"
    return "".join(lines).encode()


@pytest.mark.slow
def test_fuzz_mutated_files_only_raise_typed_errors(folder):
    rng = np.random.default_rng(12345)
    bases = [ARM_FILE, LINKAGE_FILE]
    docs = [tomllib.loads(b) for b in bases]
    counts = {"ok": 0, "SceneFileError": 0, "ModelFileError": 0}
    p = folder / "fuzz.toml"
    for k in range(400):
        i = k % 2
        data = _structural(docs[i], rng) if k % 4 < 2 else _textual(bases[i], rng)
        p.write_bytes(data)
        try:
            scenes.load(p)
            counts["ok"] += 1
        except (SceneFileError, ModelFileError) as exc:
            counts[type(exc).__name__] += 1
            assert str(p) in str(exc)
    assert counts["SceneFileError"] > 50 and counts["ok"] > 5, counts
