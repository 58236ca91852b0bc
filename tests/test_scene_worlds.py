"""Scene files with worlds from sensors and files: point clouds (.npy, text, a built-in scan),
half-spaces, MoveIt obstacle sets — loaded, exported and read back, and malformed entries raising
typed errors that name the file and the key."""

from __future__ import annotations

import numpy as np
import pytest

import scenes
from ompl_exact.errors import ModelFileError
from scenes.errors import SceneFileError

HEAD = """start = [0.3, -1.2, 1.0, 0.2, 0.5, 0.0]
goal = [-1.0, -1.4, 1.2, 0.0, -0.5, 0.3]
[[robots]]
robot = "ur5"
"""


def _points(tmp_path):
    P = np.random.default_rng(0).uniform([0.4, 0.4, 0.0], [0.6, 0.6, 0.2], (200, 3))
    np.save(tmp_path / "cloud.npy", P)
    (tmp_path / "cloud.xyz").write_text("# x y z\n" + "".join(f"{x}, {y} {z}\n" for x, y, z in P))
    return P


def test_clouds_and_halfspaces_from_a_scene_file(tmp_path):
    P = _points(tmp_path)
    f = tmp_path / "cell.toml"
    f.write_text(HEAD + """[[obstacles]]
name = "npy"
geometry = { points = "cloud.npy", resolution = 0.01 }
[[obstacles]]
name = "xyz"
geometry = { points = "cloud.xyz", resolution = 0.02 }
placement = { xyz = [-1.0, 0.0, 0.0] }
[[obstacles]]
name = "floor"
geometry = { halfspace = [0.0, 0.0, 2.0, -0.1], extent = 5.0 }
[[obstacles]]
name = "wall"
geometry = { halfspace = [0.0, 0.0, 1.0, 0.0] }
placement = { xyz = [0.0, -0.9, 0.0], rpy = [-1.5707963267948966, 0.0, 0.0] }
""")
    s = scenes.load(f)
    w = s.world
    assert np.array_equal(w.point_clouds["npy"].points, P)
    assert np.allclose(w.point_clouds["xyz"].points, P)
    assert w.point_clouds["xyz"].resolution == 0.02
    assert w.halfspaces["floor"].offset == pytest.approx(-0.05) and w.halfspaces["floor"].extent == 5.0
    wall = w.halfspaces["wall"]
    assert np.allclose(wall.normal, [0, 1, 0]) and wall.offset == pytest.approx(-0.9)
    back = scenes.load(scenes.export(s, tmp_path / "again.toml"))
    assert back.world.halfspaces == w.halfspaces
    assert np.array_equal(back.world.point_clouds["xyz"].points, w.point_clouds["xyz"].points)


@pytest.mark.parametrize("geometry, exc, words", [
    ('{ points = "cloud.npy" }', SceneFileError, "resolution: missing"),
    ('{ points = "cloud.npy", resolution = -1.0 }', SceneFileError, "resolution"),
    ('{ points = "cloud.npy", resolution = 0.01, scale = 2 }', SceneFileError, "unknown key"),
    ('{ points = "none.npy", resolution = 0.01 }', ModelFileError, "not found"),
    ('{ points = "bad.xyz", resolution = 0.01 }', SceneFileError, "bad.xyz:2: expected 3 numbers"),
    ('{ points = { builtin = "octomap" }, resolution = 0.01 }', SceneFileError, "unknown point-cloud"),
    ('{ points = { builtin = "table_scan", cameras = 5 }, resolution = 0.01 }', SceneFileError, "cameras"),
    ('{ points = { builtin = "table_scan", zoom = 2 }, resolution = 0.01 }', SceneFileError, "zoom"),
    ('{ halfspace = [0.0, 0.0, 0.0, 1.0] }', SceneFileError, "normal"),
    ('{ halfspace = [0.0, 0.0, 1.0] }', SceneFileError, "4 numbers"),
    ('{ halfspace = [0.0, 0.0, 1.0, 0.0], extent = 0.1 }', SceneFileError, "extent"),
])
def test_bad_entries_name_the_file_and_key(tmp_path, geometry, exc, words):
    _points(tmp_path)
    (tmp_path / "bad.xyz").write_text("0 0 0\n1 2\n")
    f = tmp_path / "bad.toml"
    f.write_text(HEAD + f'[[obstacles]]\nname = "x"\ngeometry = {geometry}\n')
    with pytest.raises(exc) as e:
        scenes.load(f)
    assert str(f) in str(e.value) and words in str(e.value), str(e.value)



def test_table_scan_exports_and_loads_back(tmp_path):
    s = scenes.load("table-scan")
    t = scenes.load(scenes.export(s, tmp_path / "scan.toml"))
    assert np.array_equal(t.world.point_clouds["scan"].points, s.world.point_clouds["scan"].points)
    assert np.array_equal(t.start, s.start) and np.array_equal(t.goal, s.goal)
    coarse = scenes.load("table-scan", resolution=0.02)
    assert coarse.world.point_clouds["scan"].resolution == 0.02
