"""Meshes from files (ompl_exact.load_mesh): STL, OBJ and DAE, scale and units, typed errors naming
the file, and the same files used from a scene file (``{ mesh = "part.stl", scale = 0.001 }``)."""

from __future__ import annotations

import numpy as np
import pytest

import ompl_exact as oe
import scenes
from ompl_exact.errors import InvalidArgumentError, ModelFileError

#: A tetrahedron with 10-unit edges along the axes (vertices, triangles).
TET_V = [[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 10]]
TET_F = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]


def write_stl(path, V=TET_V, F=TET_F):
    lines = ["solid tet"]
    for f in F:
        lines += ["facet normal 0 0 0", " outer loop", *(f"  vertex {V[i][0]} {V[i][1]} {V[i][2]}" for i in f),
                  " endloop", "endfacet"]
    path.write_text("\n".join([*lines, "endsolid tet", ""]))
    return path


def write_obj(path, V=TET_V, F=TET_F):
    path.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in V) + "".join(f"f {a + 1} {b + 1} {c + 1}\n"
                                                                          for a, b, c in F))
    return path


def write_dae(path, meter: float, V=TET_V, F=TET_F):
    flat = " ".join(str(x) for v in V for x in v)
    idx = " ".join(str(i) for f in F for i in f)
    path.write_text(f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="u" meter="{meter}"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="{3 * len(V)}">{flat}</float_array>
      <technique_common><accessor source="#pa" count="{len(V)}" stride="3"><param name="X" type="float"/>
      <param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="{len(F)}"><input semantic="VERTEX" source="#v" offset="0"/><p>{idx}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene>
  </library_visual_scenes><scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
""")
    return path


@pytest.mark.parametrize("kind", ["stl", "obj", "dae"])
def test_formats_load_with_scale(tmp_path, kind):
    path = tmp_path / f"tet.{kind}"
    {"stl": write_stl, "obj": write_obj, "dae": lambda p: write_dae(p, 1.0)}[kind](path)
    m = oe.load_mesh(path, 0.001)  # a part drawn in millimetres
    V = np.array(m.vertices())
    assert m.num_tris == 4 and np.allclose(V.max(axis=0), 0.01) and np.allclose(V.min(axis=0), 0.0)
    per_axis = np.array(oe.load_mesh(path, [0.001, 0.002, 0.003]).vertices())
    assert np.allclose(per_axis.max(axis=0), [0.01, 0.02, 0.03])


def test_collada_units_are_applied(tmp_path):
    mm = oe.load_mesh(write_dae(tmp_path / "mm.dae", 0.001))
    assert np.allclose(np.array(mm.vertices()).max(axis=0), 0.01)  # 10 mm
    both = oe.load_mesh(write_dae(tmp_path / "mm2.dae", 0.001), 2.0)
    assert np.allclose(np.array(both.vertices()).max(axis=0), 0.02)


def test_bad_files_name_the_file(tmp_path):
    empty = tmp_path / "empty.stl"
    empty.write_text("")
    junk = tmp_path / "junk.obj"
    junk.write_text("not a mesh\n")
    (tmp_path / "folder.stl").mkdir()
    for path, words in ((tmp_path / "missing.stl", "not found"), (empty, "empty"), (junk, "cannot load mesh"),
                        (tmp_path / "folder.stl", "not a file")):
        with pytest.raises(ModelFileError) as e:
            oe.load_mesh(path)
        assert str(path) in str(e.value) and words in str(e.value), str(e.value)
        assert "\n" not in str(e.value)
    good = write_stl(tmp_path / "ok.stl")
    for bad in (0.0, -1.0, float("nan"), [1.0, 2.0], "big"):
        with pytest.raises(InvalidArgumentError, match="scale"):
            oe.load_mesh(good, bad)


def test_meshes_from_a_scene_file(tmp_path):
    write_stl(tmp_path / "part.stl", V=[[x * 10 for x in v] for v in TET_V])   # 100 mm
    write_dae(tmp_path / "part.dae", 0.001, V=[[x * 10 for x in v] for v in TET_V])
    scene = tmp_path / "cell.toml"
    scene.write_text("""start = [0.3, -1.2, 1.0, 0.2, 0.5, 0.0]
goal = [-1.0, -1.4, 1.2, 0.0, -0.5, 0.3]
[[robots]]
robot = "ur5"
[[obstacles]]
name = "stl_part"
geometry = { mesh = "part.stl", scale = 0.001 }
placement = [0.5, 0.4, 0.0]
[[obstacles]]
name = "dae_part"
geometry = { mesh = "part.dae" }
placement = [-0.5, 0.4, 0.0]
""")
    s = scenes.load(scene)
    w = s.world
    for name in ("stl_part", "dae_part"):
        g = w.collision_model.geometryObjects[w.body(name).index].geometry
        assert np.allclose(np.array(g.vertices()).max(axis=0), 0.1), name
    scene.write_text(scene.read_text().replace('"part.stl"', '"gone.stl"'))
    with pytest.raises(ModelFileError, match="gone.stl"):
        scenes.load(scene)
