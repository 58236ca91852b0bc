"""Point clouds as obstacles (ompl_exact.pointcloud): the voxel mesh, η against the *points*, and
near-grazing segments judged against exact distances to the points, on both backends.

The main world is a sphere carried by three prismatic joints (x, y, z): its exact distance to
the points along a straight segment is closed-form (distance from each point to the centre's
segment, minus the radius), so every verdict is checked against exact distances to the points
as well as by the independent judge (which judges clouds by their points, ompl_exact.judge).
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from ompl_exact import _compiled
from ompl_exact.errors import InvalidArgumentError, InvalidGeometryError
from ompl_exact.pointcloud import (
    JOIN_GAP,
    body_parts_diameter,
    point_markers,
    voxel_grid,
    voxel_mesh,
)
from ompl_exact.reference import ReferenceKernel
from ompl_exact.settings import CheckerConfig, pair_settings
from oracle import Oracle, assert_free, assert_witness

BACKENDS = ["python", "compiled"]


# ------------------------------------------------------------------ worlds
def ball_cloud(rng: np.random.Generator, n: int, radius: float, centre, noise: float) -> np.ndarray:
    """``n`` points on a sphere of ``radius`` [m] around ``centre``, moved radially by N(0, noise)."""
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.asarray(centre) + d * (radius + noise * rng.normal(size=(n, 1)))


def slider_world(points: np.ndarray, resolution: float, ball: float) -> oe.CollisionWorld:
    """A sphere of radius ``ball`` on three prismatic joints (x, y, z in [-1, 1] m) and the cloud."""
    model = pin.Model()
    j = 0
    for name, joint in (("x", pin.JointModelPX()), ("y", pin.JointModelPY()), ("z", pin.JointModelPZ())):
        j = model.addJoint(j, joint, pin.SE3.Identity(), name, np.array([1e3]), np.array([1e3]),
                           np.array([-1.0]), np.array([1.0]))
    gm = pin.GeometryModel()
    gm.addGeometryObject(pin.GeometryObject("ball", j, 0, pin.SE3.Identity(), coal.Sphere(ball)))
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_point_cloud("cloud", points, resolution)
    return w


def segment_point_distance(a: np.ndarray, b: np.ndarray, points: np.ndarray) -> float:
    """Exact min over the points of their distance to the segment [a, b] [m]."""
    u = b - a
    uu = float(u @ u)
    t = np.clip((points - a) @ u / uu, 0.0, 1.0) if uu > 0 else np.zeros(len(points))
    return float(np.min(np.linalg.norm(points - (a + t[:, None] * u), axis=1)))


def grazing_segments(rng: np.random.Generator, points: np.ndarray, centre, ball: float, resolution: float,
                     n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Segments of the sphere's centre tangent to the cloud: passing a random point at a distance
    ``ball + δ`` along its outward normal, ``δ`` in [-4 mm, √3·h + 4 mm] (the band in which a
    verdict against the voxels and one against the points can differ), lengths 3-20 cm."""
    out = []
    for _ in range(n):
        p = points[rng.integers(len(points))]
        normal = (p - centre) / np.linalg.norm(p - centre)
        u = np.cross(normal, rng.normal(size=3))
        u /= np.linalg.norm(u)
        delta = rng.uniform(-0.004, math.sqrt(3) * resolution + 0.004)
        mid = p + normal * (ball + delta)
        length = rng.uniform(0.03, 0.2)
        s = rng.uniform(0.2, 0.8)
        out.append((mid - s * length * u, mid + (1 - s) * length * u))
    return out


def judge_cloud_segments(world, points, ball, segments, backend):
    """Check every segment; return counts. Free verdicts: the exact distance to the points is
    > 0 (closed form) and the judge (points) finds no contact; collisions: the witness is real
    against the voxels the checker certifies against (a voxels judge)."""
    checker = oe.SegmentChecker(world, 0.0, backend=backend)
    points_oracle = Oracle(world)
    voxels_oracle = Oracle(world, clouds="voxels")
    counts = {"free": 0, "collision": 0, "missed": 0, "near_grazing": 0, "free_within_diagonal": 0}
    h = world.point_clouds["cloud"].resolution
    for i, (qa, qb) in enumerate(segments):
        exact = segment_point_distance(qa, qb, points) - ball
        if -0.004 <= exact <= math.sqrt(3) * h + 0.004:
            counts["near_grazing"] += 1
        r = checker.check(qa, qb)
        if r.free:
            counts["free"] += 1
            counts["missed"] += exact <= 0.0
            counts["free_within_diagonal"] += exact < math.sqrt(3) * h
            assert exact > 0.0, f"segment {i}: free, but the sphere comes {exact:.3g} m into the points"
            assert_free(points_oracle, qa, qb, what=f"segment {i}")
        else:
            counts["collision"] += 1
            assert_witness(voxels_oracle, qa, qb, r, what=f"segment {i}: witness")
    return counts


# ------------------------------------------------------------------ the voxel mesh
def test_every_point_lies_in_its_voxel_in_the_mesh_floats():
    rng = np.random.default_rng(0)
    # Points on and next to lattice planes, where rounding decides the voxel.
    h = 0.01
    base = rng.integers(-50, 50, size=(2000, 3)) * h
    P = np.concatenate([base, base + 1e-17, base - 1e-15, rng.uniform(-0.5, 0.5, size=(2000, 3))])
    origin, voxels = voxel_grid(P, h)
    lo = origin + voxels.astype(float) * h
    hi = origin + (voxels + 1).astype(float) * h
    occupied = {tuple(v) for v in voxels}
    for p in P[::7]:
        i = np.floor((p - origin) / h).astype(int)
        cands = [i + np.array(d) for d in np.ndindex(3, 3, 3)]
        cands = [c - 1 for c in cands]
        assert any(tuple(c) in occupied and np.all(origin + c * h <= p) and np.all(p <= origin + (c + 1) * h)
                   for c in cands), p
    assert np.all(lo.min(axis=0) <= P.min(axis=0)) and np.all(hi.max(axis=0) >= P.max(axis=0))


def test_voxel_mesh_keeps_every_face_once():
    origin = np.zeros(3)
    one = voxel_mesh(origin, np.array([[0, 0, 0]]), 0.01)
    two = voxel_mesh(origin, np.array([[0, 0, 0], [1, 0, 0]]), 0.01)  # one shared face, kept once
    assert len(one[1]) == 12 and len(one[0]) == 8
    assert len(two[1]) == 22 and len(two[0]) == 12
    V, F = two
    assert np.allclose(V.min(axis=0), [0, 0, 0]) and np.allclose(V.max(axis=0), [0.02, 0.01, 0.01])
    # The internal face x = 0.01 is there (both triangles).
    on_plane = np.all(np.isclose(V[F][:, :, 0], 0.01), axis=1)
    assert on_plane.sum() == 2


def test_bad_input_raises_typed_errors():
    w = oe.CollisionWorld.from_robot("ur5")
    P = np.zeros((3, 3))
    with pytest.raises(InvalidGeometryError, match="shape"):
        w.add_point_cloud("c", np.zeros((3, 2)), 0.01)
    with pytest.raises(InvalidGeometryError, match="shape"):
        w.add_point_cloud("c", np.zeros((0, 3)), 0.01)
    with pytest.raises(InvalidGeometryError, match=r"points\[1\]"):
        w.add_point_cloud("c", [[0, 0, 0], [0, math.nan, 0]], 0.01)
    with pytest.raises(InvalidGeometryError, match="numbers"):
        w.add_point_cloud("c", [["a", 0, 0]], 0.01)
    for bad in (0.0, -0.01, math.inf, math.nan, True, "0.01"):
        with pytest.raises(InvalidArgumentError, match="resolution"):
            w.add_point_cloud("c", P, bad)
    with pytest.raises(InvalidArgumentError, match="voxels"):
        w.add_point_cloud("c", np.random.default_rng(0).uniform(-1, 1, (300_000, 3)), 0.001)
    with pytest.raises(InvalidArgumentError, match="already exists"):
        w.add_point_cloud("base_link_0", P, 0.01)
    assert "c" not in w.body_names and w.point_clouds == {}


def test_part_diameters():
    assert body_parts_diameter(coal.Sphere(0.01)) == pytest.approx(0.02)
    assert body_parts_diameter(coal.Box(0.01, 0.02, 0.02)) == pytest.approx(0.03)
    # Two cubes 1 mm apart are two parts; touching ones (gap <= JOIN_GAP) are one.
    V1, F1 = voxel_mesh(np.zeros(3), np.array([[0, 0, 0]]), 0.01)
    for gap, parts_diameter in ((1e-3, math.sqrt(3) * 0.01), (JOIN_GAP / 2, math.hypot(0.02, 0.01, 0.01))):
        V = np.concatenate([V1, V1 + [0.01 + gap, 0, 0]])
        F = np.concatenate([F1, F1 + len(V1)])
        assert body_parts_diameter(oe.mesh(V, F)) == pytest.approx(parts_diameter, abs=1e-5)
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_point_cloud("cloud", [[0.5, 0.0, 0.5]], 0.01)
    small = w.cloud_small_parts()
    assert {b for _, b, _, _ in small} == {"wrist_3_link_0"}, small  # its 9 mm pins (module docstring)
    w2 = oe.CollisionWorld.from_robot("ur5")
    w2.add_point_cloud("cloud", [[0.5, 0.0, 0.5]], 0.002)
    assert w2.cloud_small_parts() == []


def test_points_judge_sees_points_not_voxels():
    """A sphere 6 mm from a lone point but inside its 1 cm voxel: the voxels judge says contact,
    the points judge does not, and the checker (voxels) does not call it free."""
    p = np.array([0.305, 0.005, 0.005])
    w = slider_world(p[None, :], 0.01, 0.01)
    q = np.array([0.305 - 0.016, 0.005, 0.005])  # sphere surface 6 mm from the point
    d_points = Oracle(w).distance(q)[0]
    d_voxels = Oracle(w, clouds="voxels").distance(q)[0]
    assert d_points == pytest.approx(0.006, abs=2e-6)
    assert d_voxels < d_points - 0.004
    with pytest.raises(InvalidArgumentError, match="clouds"):
        oe.Judge(w, clouds="octree")
    markers = point_markers(p[None, :])
    assert markers.num_tris == 4


# ------------------------------------------------------------------ η against the points
@pytest.mark.parametrize("backend", BACKENDS)
def test_eta_is_below_the_exact_distance_to_the_points(backend):
    rng = np.random.default_rng(3)
    centre = np.array([0.3, 0.0, 0.2])
    P = ball_cloud(rng, 3000, 0.1, centre, 0.002)
    ball = 0.012
    w = slider_world(P, 0.01, ball)
    config = CheckerConfig(0.0, break_distance=0.05)
    if backend == "python":
        kernel = ReferenceKernel(w, pair_settings(w, config).margins, 0.05)
        eta = lambda q: kernel.etas(kernel.point(q))[0]  # noqa: E731
    else:
        eng = _compiled.CompiledEngine(w, pair_settings(w, config), config)._engine
        eta = lambda q: (lambda e: None if math.isnan(e) else e)(eng.eta_all(q, w.nq, 0.05)[0])  # noqa: E731
    checked = 0
    for _ in range(300):
        d = rng.normal(size=3)
        q = centre + d / np.linalg.norm(d) * rng.uniform(0.1 + ball - 0.01, 0.1 + ball + 0.05)
        exact = float(np.min(np.linalg.norm(P - q, axis=1))) - ball
        e = eta(q)
        if e is None:  # within the margin of the voxels
            continue
        checked += 1
        assert e <= exact, (q, e, exact)
    assert checked > 100


# ------------------------------------------------------------------ near-grazing segments
@pytest.mark.parametrize("backend", BACKENDS)
def test_near_grazing_segments_light(backend):
    rng = np.random.default_rng(11)
    centre = np.array([0.3, 0.0, 0.2])
    P = ball_cloud(rng, 3000, 0.1, centre, 0.001)
    w = slider_world(P, 0.01, 0.012)
    segs = grazing_segments(rng, P, centre, 0.012, 0.01, 60)
    counts = judge_cloud_segments(w, P, 0.012, segs, backend)
    assert counts["missed"] == 0 and counts["free"] > 5 and counts["collision"] > 5, counts
    assert counts["near_grazing"] >= 40, counts


@pytest.mark.slow
@pytest.mark.parametrize("resolution, n_points, radius, ball", [(0.01, 5000, 0.12, 0.012),
                                                                 (0.002, 8000, 0.05, 0.004)])
def test_near_grazing_segments_2000(resolution, n_points, radius, ball):
    """≥ 2,000 near-grazing segments per resolution, each checked by both backends: 0 missed."""
    rng = np.random.default_rng(int(resolution * 1e4))
    centre = np.array([0.3, 0.0, 0.2])
    P = ball_cloud(rng, n_points, radius, centre, 0.2 * resolution)
    w = slider_world(P, resolution, ball)
    segs = grazing_segments(rng, P, centre, ball, resolution, 2400)
    for backend in BACKENDS:
        counts = judge_cloud_segments(w, P, ball, segs, backend)
        print(f"resolution {resolution} m, {backend}: {counts}")
        assert counts["missed"] == 0 and counts["near_grazing"] >= 2000, counts
