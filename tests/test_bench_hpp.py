"""The pure-Python parts of the HPP comparison (ompl_exact_bench/hpp/): no HPP venv needed.

URDF generation (obstacles, tools, placements through rpy), STL and segment files, the world
description handed to HPP, the placement comparison, error messages and the report formatter.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from ompl_exact.errors import InvalidArgumentError
from ompl_exact_bench import hpp
from ompl_exact_bench.segments import SegmentSet, cage_world


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    return q if np.linalg.det(q) > 0 else -q


def _placement(el: ET.Element) -> np.ndarray:
    """4x4 placement of a URDF <origin> element."""
    M = np.eye(4)
    M[:3, :3] = hpp.matrix_from_rpy(*(float(x) for x in el.get("rpy").split()))
    M[:3, 3] = [float(x) for x in el.get("xyz").split()]
    return M


def test_rpy_round_trip_including_gimbal_lock():
    rng = np.random.default_rng(0)
    rotations = [_random_rotation(rng) for _ in range(50)]
    rotations += [hpp.matrix_from_rpy(0.3, s * math.pi / 2, -0.7) for s in (1, -1)]   # pitch = ±90°
    for R in rotations:
        assert np.allclose(hpp.matrix_from_rpy(*hpp.rpy_from_matrix(R)), R, atol=1e-12)


def test_obstacles_urdf_has_one_fixed_link_per_obstacle(tmp_path):
    rng = np.random.default_rng(1)
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = _random_rotation(rng), [0.1, -0.2, 0.3]
    stl = hpp.write_stl(tmp_path / "tet.stl", np.eye(3, 3).tolist() + [[0, 0, 0]], [[0, 1, 2], [0, 1, 3]])
    obstacles = [
        {"name": "floor", "placement": np.eye(4), "geometry": {"type": "box", "size": [2.0, 2.0, 0.02]}},
        {"name": "post", "placement": M, "geometry": {"type": "cylinder", "radius": 0.02, "length": 1.0}},
        {"name": "ball", "placement": M, "geometry": {"type": "sphere", "radius": 0.05}},
        {"name": "tet", "placement": np.eye(4), "geometry": {"type": "mesh", "file": str(stl)}},
    ]
    root = ET.fromstring(hpp.obstacles_urdf(obstacles))
    links = root.findall("link")
    assert [link.get("name") for link in links] == ["obstacles_root", "floor", "post", "ball", "tet"]
    assert len(root.findall("link/collision")) == 4
    assert len(root.findall("joint[@type='fixed']")) == 4
    assert root.find("link[@name='floor']/collision/geometry/box").get("size") == "2.0 2.0 0.02"
    cyl = root.find("link[@name='post']/collision/geometry/cylinder")
    assert float(cyl.get("radius")) == 0.02 and float(cyl.get("length")) == 1.0
    assert root.find("link[@name='tet']/collision/geometry/mesh").get("filename") == str(stl)
    assert np.allclose(_placement(root.find("link[@name='post']/collision/origin")), M, atol=1e-12)
    with pytest.raises(InvalidArgumentError, match="valid choices"):
        hpp.obstacles_urdf([{"name": "x", "placement": np.eye(4), "geometry": {"type": "capsule"}}])
    with pytest.raises(InvalidArgumentError, match="twice"):
        hpp.obstacles_urdf([obstacles[0], obstacles[0]])


def test_robot_urdf_with_tools_adds_a_fixed_link():
    urdf = '<robot name="r"><link name="base"/><link name="wrist"/></robot>'
    tool = {"name": "gun", "parent": "wrist", "placement": np.eye(4),
            "geometry": {"type": "box", "size": [0.1, 0.1, 0.1]}}
    root = ET.fromstring(hpp.robot_urdf_with_tools(urdf, [tool]))
    assert [link.get("name") for link in root.findall("link")] == ["base", "wrist", "gun"]
    j = root.find("joint[@name='gun_fixed']")
    assert j.get("type") == "fixed" and j.find("parent").get("link") == "wrist" and j.find("child").get("link") == "gun"
    assert hpp.robot_urdf_with_tools(urdf, []) == urdf
    with pytest.raises(InvalidArgumentError, match="already a link"):
        hpp.robot_urdf_with_tools(urdf, [dict(tool, name="base")])
    with pytest.raises(InvalidArgumentError, match="valid choices: base, wrist"):
        hpp.robot_urdf_with_tools(urdf, [dict(tool, parent="nope")])


def test_stl_and_segment_files_round_trip(tmp_path):
    rng = np.random.default_rng(2)
    V, F = rng.uniform(-1, 1, size=(10, 3)), rng.integers(0, 10, size=(7, 3))
    tri = hpp.read_stl(hpp.write_stl(tmp_path / "m.stl", V, F))
    assert tri.shape == (7, 3, 3) and np.allclose(tri, V[F], atol=1e-7)   # single precision
    with pytest.raises(InvalidArgumentError):
        hpp.write_stl(tmp_path / "bad.stl", V, [[0, 1, 10]])
    segs = SegmentSet(rng.normal(size=(5, 6)), rng.normal(size=(5, 6)), "test set")
    back = hpp.load_segments(hpp.save_segments(tmp_path / "segs.bin", segs))
    assert np.array_equal(back.starts, segs.starts) and np.array_equal(back.ends, segs.ends)
    assert back.kind == "test set"


def test_describe_cage_world_maps_every_body_and_pair(tmp_path):
    world = cage_world("ur5", 0.003)
    job = hpp.describe_world(world, "ur5", tmp_path, n_checks=2)
    d = job.data
    assert job.hpp_names["cage"] == "obstacles/cage_0"
    assert job.hpp_names["wrist_3_link_0"] == "robot/wrist_3_link_0"
    assert len(d["pairs"]) == len(world.pairs)
    assert d["joint_names"][0] == "robot/shoulder_pan_joint" and len(d["joint_names"]) == 6
    assert np.allclose(d["base"], np.eye(4))
    root = ET.fromstring(d["obstacles_urdf"])
    assert len(root.findall("link/collision")) == 1
    mesh = root.find("link[@name='cage']/collision/geometry/mesh").get("filename")
    assert len(hpp.read_stl(mesh)) == world.body("cage").triangles == d["triangles"]["obstacles/cage_0"]
    assert all(len(v) == 2 for v in d["expected_placements"].values())
    assert hpp.joint_pair_groups(world) <= len(world.pairs)


def test_compare_placements():
    M = np.eye(4)
    R = np.eye(4)
    R[:3, :3] = hpp.matrix_from_rpy(0.0, 0.0, 1e-7)
    T = np.eye(4)
    T[0, 3] = 2e-6
    dt, dr = hpp.compare_placements({"a": [M, M]}, {"a": [R, T]})
    assert dt == pytest.approx(2e-6) and dr == pytest.approx(1e-7, rel=1e-6)
    with pytest.raises(hpp.WorldMismatchError, match="only ours"):
        hpp.compare_placements({"a": [M], "b": [M]}, {"a": [M]})


def test_errors_name_the_valid_choices(tmp_path):
    with pytest.raises(InvalidArgumentError, match="valid choices: cage, machine-tool, workshop"):
        hpp.load_scene("nope")
    with pytest.raises(InvalidArgumentError, match=r"python3 -m venv .* hpp-core==9\.0\.2 hpp-python==9\.0\.2"):
        hpp.find_hpp_venv(tmp_path / "missing")
    venv = hpp.HppVenv(tmp_path, tmp_path / "python", tmp_path)
    job = hpp.HppJob({}, {}, [])
    segs = SegmentSet(np.zeros((1, 6)), np.zeros((1, 6)), "")
    with pytest.raises(InvalidArgumentError, match="valid choices: dichotomy, progressive"):
        hpp.run_hpp(venv, job, segs, [("bisection", 0.0)], tmp_path)
    with pytest.raises(InvalidArgumentError, match="Dichotomy needs 0"):
        hpp.run_hpp(venv, job, segs, [("dichotomy", 0.01)], tmp_path)


def _fake_comparison() -> hpp.SceneComparison:
    n = 6
    segs = SegmentSet(np.zeros((n, 6)), np.ones((n, 6)), "fake")
    ref_free = np.array([True, True, True, False, False, False])
    nan = np.full(n, np.nan)
    ours = hpp.CheckerRun("ours δ=0", ref_free, np.array([1, 1, 1, 0.1, 0.1, 0.1]) * 1e-3, nan, True, np.ones(n, int))
    ours1 = hpp.CheckerRun("ours δ=0.001", ref_free, np.array([1, 1, 1, 0.1, 0.1, 0.1]) * 1e-3, nan, True,
                           np.ones(n, int))
    dich = hpp.CheckerRun("HPP Dichotomy(0)", ref_free.copy(), np.array([4, 4, 4, 0.2, 0.2, 0.2]) * 1e-3, nan)
    prog_free = np.array([True, True, True, True, False, False])   # misses segment 3
    prog = hpp.CheckerRun("HPP Progressive(0.01)", prog_free, np.array([2, 2, 2, 1, 1, 1]) * 1e-3, nan, False)
    dis = hpp.Disagreement(3, {"ours δ=0": False, "ours δ=0.001": False, "HPP Dichotomy(0)": False,
                               "HPP Progressive(0.01)": True}, True, -1e-3, {"ours δ=0": 5e-6})
    return hpp.SceneComparison("cage", "fake cage", 0, segs, [ours, ours1, dich, prog], "ours δ=0", 23, 24, 23,
                               [("robot/wrist_2_link_0", "robot/ee_link_0")], (0.0, 1e-9), {"cage": 1480}, [dis], 15, 5)


def test_report_formatter_on_a_fake_result():
    c = _fake_comparison()
    text = hpp.format_report([c], {"command": "PYTHONPATH=. python scripts/bench_vs_hpp.py --n 6",
                                   "date": "2026-01-01", "versions": {}})
    assert "`PYTHONPATH=. python scripts/bench_vs_hpp.py --n 6`" in text and "2026-01-01" in text
    assert "**3 free, 3 colliding**" in text
    assert "ours 23; HPP 23, in 15 joint-pair groups" in text and "placements at 5 random" in text
    assert "robot/wrist_2_link_0–robot/ee_link_0" in text
    # Dichotomy: 4× ours on free segments and 2× on colliding ones, medians and means.
    assert "| HPP Dichotomy(0) | 4 | 4 | 0.2 | 0.2 | 4 | 4 | 2 | 2 |" in text
    assert "| HPP Progressive(0.01) (not exact) |" in text
    assert "| HPP Progressive(0.01) | 5/6 | 1 | 0 | 1 missed collision(s), 0 false alarm(s) |" in text
    assert "| HPP Dichotomy(0) | 6/6 | 0 | 0 | 0 missed collision(s), 0 false alarm(s) |" in text
    assert "**free** ✗" in text                              # Progressive's miss is flagged ...
    assert "coll. (0.005 mm)" in text and "Ours at δ = 0 wrong on 0" in text   # ... ours is not
    assert "HPP Dichotomy(0) vs ours δ=0: free HPP/ours = 4.00 (medians), 4.00 (means): ours faster by both" in text


def test_wrongness_respects_each_checkers_margin():
    near = hpp.Disagreement(0, {"ours δ=0": False, "HPP Dichotomy(0)": True}, False, 4e-6, {"ours δ=0": 4e-6})
    assert not near.collides
    assert hpp._wrongness(near, "ours δ=0", hpp._margin("ours δ=0")) is None       # within 10 µm: semantics
    assert hpp._wrongness(near, "HPP Dichotomy(0)", 0.0) is None
    far = hpp.Disagreement(0, {"ours δ=0": False}, False, 1e-3, {"ours δ=0": 1e-3})
    assert hpp._wrongness(far, "ours δ=0", hpp._margin("ours δ=0")) == "false alarm"
    hit = hpp.Disagreement(0, {"HPP Progressive(0.01)": True}, False, 1e-3, {"ours δ=0": -1e-4})
    assert hit.collides and hpp._wrongness(hit, "HPP Progressive(0.01)", 0.0) == "missed collision"
