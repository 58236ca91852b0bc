"""Tests of scenes.meshes: the procedural obstacle geometry of the paper's benchmark scenes.

Checks validity (shapes, dtypes, no degenerate triangles), determinism (byte-identical arrays),
triangle counts against the paper's figures, watertightness and outward orientation of closed
solids, the documented geometry promises (cage wire radius and pitch, the workshop's free region
around the robot, car-body openings and placement) and that coal accepts the meshes as BVHs.
Every scene is built once per module, so the file runs in a few seconds.
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pytest

from ompl_exact.errors import InvalidGeometryError, InvalidTypeError
from scenes import meshes
from scenes.meshes import Mesh, merge

# ----------------------------------------------------------------------------- helpers


def _areas(m: Mesh) -> np.ndarray:
    v, t = m.vertices, m.triangles
    return 0.5 * np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1)


def _edge_counts(m: Mesh):
    """(undirected edge -> number of triangles, directed edge -> number of triangles)."""
    t = m.triangles
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    n = m.n_vertices
    directed = e[:, 0] * n + e[:, 1]
    undirected = np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])
    return np.unique(undirected, return_counts=True)[1], np.unique(directed, return_counts=True)[1]


def _assert_watertight_oriented(m: Mesh) -> None:
    undirected, directed = _edge_counts(m)
    assert np.all(undirected == 2), "some edge is not shared by exactly two triangles"
    # Each directed edge once: neighbouring triangles traverse their shared edge in opposite
    # directions, i.e. the orientation is consistent across the whole surface.
    assert np.all(directed == 1), "inconsistent triangle orientation"


def _signed_volume(v: np.ndarray, t: np.ndarray) -> float:
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _component_labels(m: Mesh) -> np.ndarray:
    """Connected-component label of every triangle (through shared vertices)."""
    labels = np.arange(m.n_vertices)
    t = m.triangles
    while True:
        low = labels[t].min(axis=1)
        new = labels.copy()
        for k in range(3):
            np.minimum.at(new, t[:, k], low)
        new = new[new]  # pointer jumping: converges in a few dozen rounds even for long tubes
        if np.array_equal(new, labels):
            return labels[t[:, 0]]
        labels = new


def _assert_components_positive(m: Mesh) -> None:
    labels = _component_labels(m)
    _, inv = np.unique(labels, return_inverse=True)
    v, t = m.vertices, m.triangles
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    per_tri = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    vols = np.bincount(inv, weights=per_tri)
    assert np.all(vols > 0.0), f"{np.sum(vols <= 0)} closed parts are inside out"


def _horizontal_distance(m: Mesh) -> np.ndarray:
    """Exact distance from the z axis to each triangle's projection onto the xy plane."""
    p = m.vertices[m.triangles][:, :, :2]
    e = np.roll(p, -1, axis=1) - p
    cross = e[..., 0] * (-p[..., 1]) - e[..., 1] * (-p[..., 0])
    inside = np.all(cross >= 0, axis=1) | np.all(cross <= 0, axis=1)
    ee = np.maximum((e * e).sum(-1), 1e-300)
    s = np.clip((-p * e).sum(-1) / ee, 0.0, 1.0)
    d = np.linalg.norm(p + s[..., None] * e, axis=-1).min(axis=1)
    return np.where(inside, 0.0, d)


# Generators at their default arguments (the scenes of the paper).
GENERATORS = {
    "thin_rod": meshes.thin_rod,
    "cage": meshes.cage,
    "torus_obstacle": meshes.torus_obstacle,
    "lattice": meshes.lattice,
    "lattice_stack": meshes.lattice_stack,
    "welding_gun": meshes.welding_gun,
    "machine_tool": meshes.machine_tool,
    "workshop": meshes.workshop,
    "car_body": meshes.car_body,
    "box": lambda: meshes.box((0.3, 0.2, 0.1), (1.0, 2.0, 3.0)),
    "cylinder": lambda: meshes.cylinder((0.1, 0.2, 0.3), (-0.4, 0.5, 1.0), 0.02, 12),
    "torus": lambda: meshes.torus(0.3, 0.02, 40, 12),
    "revolve": lambda: meshes.revolve([(0.05, 0.0), (0.05, 0.1), (0.02, 0.15)], 16),
    "polyline_tube": lambda: meshes.polyline_tube(
        [(0, 0, 0), (0.5, 0, 0), (0.5, 0.5, 0), (0.5, 0.5, 0.5)], 0.01, 10, bend_radius=0.05
    ),
}
# Closed scene parts (unions of closed solids) vs open shells.
CLOSED = [k for k in GENERATORS if k != "car_body"]


@pytest.fixture(scope="module")
def built():
    return {name: fn() for name, fn in GENERATORS.items()}


# ----------------------------------------------------------------------------- Mesh container


def test_mesh_validation():
    v = np.zeros((3, 3))
    with pytest.raises(InvalidGeometryError):
        Mesh(np.zeros((3, 2)), np.zeros((1, 3), dtype=np.int64))
    with pytest.raises(InvalidGeometryError):
        Mesh(np.array([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]])
    with pytest.raises(InvalidGeometryError):
        Mesh(v, [[0, 1, 3]])
    with pytest.raises(InvalidGeometryError):
        Mesh(v, [[0, 1, -1]])
    with pytest.raises(InvalidGeometryError):
        Mesh(v, [[0, 1]])
    with pytest.raises(InvalidTypeError):
        Mesh(v, np.array([[0.0, 1.0, 2.0]]))
    m = Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    assert m.vertices.dtype == np.float64 and m.triangles.dtype == np.int64
    assert m.n_triangles == 1 and m.n_vertices == 3
    # Immutable: the arrays are read-only copies.
    with pytest.raises(ValueError, match="read-only"):
        m.vertices[0, 0] = 5.0
    with pytest.raises(AttributeError):
        m.vertices = v  # type: ignore[misc]


def test_transformed_and_merge():
    b = meshes.box((1.0, 2.0, 3.0))
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    moved = b.transformed(rot, (1.0, 0.0, 0.0))
    assert np.allclose(moved.vertices.min(0), [0.0, -0.5, -1.5])
    assert np.allclose(moved.vertices.max(0), [2.0, 0.5, 1.5])
    assert math.isclose(_signed_volume(moved.vertices, moved.triangles), 6.0)
    assert np.array_equal(moved.triangles, b.triangles)
    with pytest.raises(InvalidGeometryError):  # a reflection would turn the mesh inside out
        b.transformed(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InvalidGeometryError):
        b.transformed(np.eye(3) * 2.0)
    both = merge(b, moved)
    assert both.n_triangles == 24 and both.n_vertices == 16
    assert np.array_equal(both.triangles[12:], b.triangles + 8)
    assert merge().n_triangles == 0
    with pytest.raises(InvalidTypeError):
        merge(b, "not a mesh")  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- all generators


@pytest.mark.parametrize("name", list(GENERATORS))
def test_valid_and_not_degenerate(built, name):
    m = built[name]
    assert isinstance(m, Mesh)
    assert m.vertices.ndim == 2 and m.vertices.shape[1] == 3 and m.vertices.dtype == np.float64
    assert m.triangles.ndim == 2 and m.triangles.shape[1] == 3 and m.triangles.dtype == np.int64
    assert m.n_triangles > 0 and np.all(np.isfinite(m.vertices))
    assert m.triangles.min() >= 0 and m.triangles.max() < m.n_vertices
    # No zero-area triangles (the smallest real features are ~1 mm^2 bolt heads and wire caps).
    assert _areas(m).min() > 1e-8
    # Every vertex is used by some triangle.
    assert len(np.unique(m.triangles)) == m.n_vertices


@pytest.mark.parametrize("name", list(GENERATORS))
def test_deterministic(built, name):
    again = GENERATORS[name]()
    assert built[name].vertices.tobytes() == again.vertices.tobytes()
    assert built[name].triangles.tobytes() == again.triangles.tobytes()


@pytest.mark.parametrize(
    "name, target",
    [("machine_tool", 34171), ("workshop", 74681), ("car_body", 19668), ("torus_obstacle", 6300)],
)
def test_triangle_counts_match_paper(built, name, target):
    assert abs(built[name].n_triangles - target) <= 0.1 * target


def test_triangle_counts_scale_with_arguments():
    assert meshes.machine_tool(segments=16).n_triangles < meshes.machine_tool().n_triangles
    assert meshes.car_body(n_length=60, n_section=60).n_triangles < 8000
    assert meshes.torus_obstacle(n_major=10, n_minor=5).n_triangles == 100
    assert meshes.cage(segments=8).n_triangles == 74 * (4 * 8 - 4)
    assert 300 <= meshes.welding_gun().n_triangles <= 2000


@pytest.mark.parametrize("name", CLOSED)
def test_closed_parts_watertight_and_outward(built, name):
    m = built[name]
    _assert_watertight_oriented(m)
    _assert_components_positive(m)


# ----------------------------------------------------------------------------- primitives


def test_box():
    b = meshes.box((0.3, 0.2, 0.1), (1.0, 2.0, 3.0))
    assert b.n_triangles == 12 and b.n_vertices == 8
    assert np.allclose(b.vertices.min(0), [0.85, 1.9, 2.95])
    assert np.allclose(b.vertices.max(0), [1.15, 2.1, 3.05])
    assert math.isclose(_signed_volume(b.vertices, b.triangles), 0.006)
    with pytest.raises(InvalidGeometryError):
        meshes.box((1.0, 0.0, 1.0))


@pytest.mark.parametrize("p1", [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0.3, -0.7, 0.2), (1e-3, 0, 0)])
def test_cylinder_any_direction(p1):
    p0 = np.array([0.1, -0.2, 0.3])
    p1 = p0 + np.asarray(p1, dtype=float)
    c = meshes.cylinder(p0, p1, 0.01, 8)
    assert c.n_triangles == 4 * 8 - 4
    _assert_watertight_oriented(c)
    axis = (p1 - p0) / np.linalg.norm(p1 - p0)
    rel = c.vertices - p0
    radial = np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1)
    assert np.allclose(radial, 0.01)
    octagon = 2.0 * math.sqrt(2.0) * 0.01**2
    assert math.isclose(
        _signed_volume(c.vertices, c.triangles), octagon * np.linalg.norm(p1 - p0), rel_tol=1e-9
    )
    assert meshes.cylinder(p0, p1, 0.01, 8, caps=False).n_triangles == 16
    with pytest.raises(InvalidGeometryError):
        meshes.cylinder(p0, p0, 0.01)


@pytest.mark.parametrize("axis", [(0, 0, 1), (1, 0, 0), (0, 1, 1)])
def test_torus(axis):
    t = meshes.torus(0.3, 0.02, 60, 20, center=(1, 2, 3), axis=axis)
    assert t.n_triangles == 2 * 60 * 20
    _assert_watertight_oriented(t)
    vol = _signed_volume(t.vertices, t.triangles)
    assert math.isclose(vol, 2 * math.pi**2 * 0.3 * 0.02**2, rel_tol=0.03)
    assert np.allclose(t.vertices.mean(0), [1, 2, 3])
    with pytest.raises(InvalidGeometryError):
        meshes.torus(0.1, 0.2, 10, 10)


def test_revolve_either_profile_direction():
    prof = [(0.05, 0.0), (0.05, 0.1), (0.02, 0.15)]
    a = meshes.revolve(prof, 24)
    b = meshes.revolve(prof[::-1], 24, base=(1, 0, 0), axis=(0, 1, 0))
    for m in (a, b):
        _assert_watertight_oriented(m)
        assert _signed_volume(m.vertices, m.triangles) > 0
    assert math.isclose(_signed_volume(a.vertices, a.triangles), _signed_volume(b.vertices, b.triangles))
    with pytest.raises(InvalidGeometryError):
        meshes.revolve([(0.05, 0.0), (0.0, 0.1), (0.05, 0.2)], 8)  # touches the axis mid-profile


def test_polyline_tube():
    # Straight path split into pieces: all vertices at the radius, volume of the prism.
    straight = meshes.polyline_tube([(0, 0, 0), (0.3, 0, 0), (1.0, 0, 0)], 0.01, 8)
    assert np.allclose(np.hypot(straight.vertices[:, 1], straight.vertices[:, 2]), 0.01)
    assert math.isclose(
        _signed_volume(straight.vertices, straight.triangles), 2 * math.sqrt(2) * 1e-4, rel_tol=1e-9
    )
    # Bent pipe: closed, outward, volume close to pi r^2 times the centre-line length.
    bent = meshes.polyline_tube(
        [(0, 0, 0), (1, 0, 0), (1, 1, 0)], 0.02, 24, bend_radius=0.2, bend_segments=12
    )
    _assert_watertight_oriented(bent)
    centre_line = 2 * (1 - 0.2) + math.pi / 2 * 0.2
    assert math.isclose(
        _signed_volume(bent.vertices, bent.triangles), math.pi * 0.02**2 * centre_line, rel_tol=0.02
    )
    with pytest.raises(InvalidGeometryError):
        meshes.polyline_tube([(0, 0, 0), (1, 0, 0), (0, 0, 0.01)], 0.01)  # reverses direction
    with pytest.raises(InvalidGeometryError):
        meshes.polyline_tube([(0, 0, 0), (0.1, 0, 0), (0.1, 0.1, 0)], 0.01, bend_radius=0.5)  # bend too big


# ----------------------------------------------------------------------------- scene parts


def test_cage_wires(built):
    c = built["cage"]
    axes = meshes.cage_wire_axes()
    seg = 6
    assert c.n_vertices == len(axes) * 2 * seg
    blocks = c.vertices.reshape(len(axes), 2 * seg, 3)
    a, b = axes[:, 0][:, None, :], axes[:, 1][:, None, :]
    d = (b - a) / np.linalg.norm(b - a, axis=-1, keepdims=True)
    rel = blocks - a
    radial = np.linalg.norm(rel - (rel * d).sum(-1, keepdims=True) * d, axis=-1)
    assert np.allclose(radial, 0.003, atol=1e-12)
    # Box 1.6 x 1.6 x 1.4 around the origin, floor at 0, gaps of 0.2 m between the wires.
    assert np.allclose(axes.reshape(-1, 3).min(0), [-0.8, -0.8, 0.0])
    assert np.allclose(axes.reshape(-1, 3).max(0), [0.8, 0.8, 1.4])
    vertical = axes[np.isclose(axes[:, 0, 2], 0.0)]
    wall = np.sort(vertical[np.isclose(vertical[:, 0, 1], -0.8)][:, 0, 0])
    assert np.allclose(np.diff(wall), 0.2)
    heights = np.unique(np.round(axes[~np.isclose(axes[:, 0, 2], 0.0)][:, 0, 2], 9))
    assert np.allclose(np.diff(np.concatenate([[0.0], heights])), 0.2)
    assert len(meshes.cage_wire_axes(roof=False)) < len(axes)
    with pytest.raises(InvalidGeometryError):
        meshes.cage(wire_radius=0.06)


def test_lattice_topology():
    lat = meshes.lattice(1.0, 0.8, holes=(4, 3), bar_width=0.04, thickness=0.01, center=(0, 0, 0.5))
    _assert_watertight_oriented(lat)
    # A plate with h holes is a closed surface of genus h: V - E + F = 2 - 2h.
    edges = len(_edge_counts(lat)[0])
    assert lat.n_vertices - edges + lat.n_triangles == 2 - 2 * 12
    assert np.allclose(lat.vertices.min(0), [-0.5, -0.4, 0.495])
    assert np.allclose(lat.vertices.max(0), [0.5, 0.4, 0.505])
    hole = (1.0 - 5 * 0.04) / 4
    vol = 0.01 * (1.0 * 0.8 - 12 * hole * (0.8 - 4 * 0.04) / 3)
    assert math.isclose(_signed_volume(lat.vertices, lat.triangles), vol, rel_tol=1e-9)
    stack = meshes.lattice_stack(levels=(0.2, 0.5), offsets=[(0.0, 0.0), (0.05, 0.0)])
    z = np.unique(np.round(stack.vertices[:, 2], 9))
    assert np.allclose(z, [0.195, 0.205, 0.495, 0.505])
    with pytest.raises(InvalidGeometryError):
        meshes.lattice(1.0, 1.0, holes=(5, 5), bar_width=0.2)


def test_workshop_free_region(built):
    w = built["workshop"]
    d = _horizontal_distance(w)
    zmin = w.vertices[w.triangles][:, :, 2].min(axis=1)
    # Conservative: the whole triangle's footprint counts if any part of it is below the height.
    assert d[zmin < meshes.WORKSHOP_FREE_HEIGHT].min() >= meshes.WORKSHOP_FREE_RADIUS
    assert d[zmin < meshes.WORKSHOP_BASE_HEIGHT].min() >= meshes.WORKSHOP_BASE_RADIUS
    assert meshes.WORKSHOP_FREE_RADIUS >= 0.6 and meshes.WORKSHOP_BASE_RADIUS >= 1.0
    # ...and there is plenty to reach: obstacles 0.7-1.3 m from the base at working heights.
    zmax = w.vertices[w.triangles][:, :, 2].max(axis=1)
    reachable = (d < 1.3) & (zmax > 0.6) & (zmin < 2.0)
    assert reachable.sum() > 1000


def test_machine_tool_placement(built):
    m = built["machine_tool"]
    v = m.vertices
    assert v[:, 2].min() >= 0.0 and v[:, 2].max() < 3.0
    assert np.hypot(v[:, 0], v[:, 1]).min() > 0.6  # the robot at the origin has room
    # Moving it moves every vertex rigidly.
    moved = meshes.machine_tool(position=(0.0, 0.0, 0.0), yaw=np.pi / 2)
    assert moved.n_triangles == m.n_triangles
    assert np.allclose(moved.vertices[:, 1], v[:, 0] - 0.7)


def test_car_body(built):
    car = built["car_body"]
    v = car.vertices
    size = v.max(0) - v.min(0)
    assert np.allclose(size, [4.5, 1.8, 1.4], atol=0.02)
    assert math.isclose(v[:, 2].min(), 0.3)
    assert np.allclose(v[:, :2].min(0) + v[:, :2].max(0), 0.0, atol=1e-9)  # centred in x, y
    # Robots at 1.1-1.4 m from the centre line stand outside the body's footprint.
    assert np.abs(v[:, 1]).max() < 1.0
    # Open shell with openings: boundary edges exist, and normals point away from the body's centre.
    undirected, directed = _edge_counts(car)
    assert np.any(undirected == 1) and np.all(undirected <= 2) and np.all(directed == 1)
    tri = v[car.triangles]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    cen = tri.mean(axis=1)
    outward = np.einsum("ij,ij->i", n, cen - np.array([0.0, 0.0, 0.3 + 0.7]))
    assert np.mean(outward > 0) > 0.95
    # Front door aperture and windscreen are open.
    door = (
        (cen[:, 0] > 0.1)
        & (cen[:, 0] < 0.4)
        & (np.abs(cen[:, 1]) > 0.5)
        & (cen[:, 2] > 0.7)
        & (cen[:, 2] < 1.4)
    )
    screen = (cen[:, 0] > 0.6) & (cen[:, 0] < 1.0) & (np.abs(cen[:, 1]) < 0.3) & (cen[:, 2] > 0.9)
    assert not door.any() and not screen.any()
    closed_doors = meshes.car_body(door_openings=False)
    assert closed_doors.n_triangles > car.n_triangles


def test_welding_gun_and_rod(built):
    gun = built["welding_gun"]
    v = gun.vertices
    assert math.isclose(v[:, 2].min(), 0.0, abs_tol=1e-12)  # mount face at the origin
    assert np.abs(v[:, :2]).max() < 0.3
    tip, direction = meshes.welding_gun_tip()
    assert math.isclose(np.linalg.norm(direction), 1.0)
    assert direction[0] > 0 and direction[2] > 0  # bent from +z towards +x
    assert tip[2] > 0.3 and np.linalg.norm(v - tip, axis=1).min() > 0.01  # wire stick-out
    straight = meshes.welding_gun(bend_deg=0.0)
    _assert_watertight_oriented(straight)
    rod = built["thin_rod"]
    assert np.allclose(rod.vertices[:, 2].min(), 0.0) and np.allclose(rod.vertices[:, 2].max(), 1.0)
    assert np.allclose(np.hypot(rod.vertices[:, 0], rod.vertices[:, 1]), 0.005)


# ----------------------------------------------------------------------------- coal


def test_coal_accepts_meshes(built):
    def bvh(m: Mesh):
        model = coal.BVHModelOBBRSS()
        model.beginModel(m.n_triangles, m.n_vertices)
        model.addVertices(m.vertices)
        model.addTriangles(m.triangles)
        model.endModel()
        model.computeLocalAABB()
        return model

    def hits(model, position) -> bool:
        req, res = coal.CollisionRequest(), coal.CollisionResult()
        probe = coal.Box(0.01, 0.01, 0.01)
        coal.collide(
            model,
            coal.Transform3s(),
            probe,
            coal.Transform3s(np.eye(3), np.asarray(position, float)),
            req,
            res,
        )
        return res.isCollision()

    cage = bvh(built["cage"])
    assert cage.num_tris == built["cage"].n_triangles
    assert hits(cage, (-0.8, -0.8, 0.7))  # on a corner post
    assert hits(cage, (-0.4, -0.8, 0.7))  # on a wall wire
    assert not hits(cage, (-0.7, -0.8, 0.7))  # in the middle of a gap
    assert not hits(cage, (0.0, 0.0, 0.7))  # inside, where the robot works
    car = bvh(built["car_body"])
    assert hits(car, (0.0, 0.0, 0.3))  # floor pan
    assert not hits(car, (0.25, 0.9, 1.0))  # in the front door aperture
