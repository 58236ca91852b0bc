"""Adversarial regression suite: worlds built to make a wrong "free" likely, each verdict judged
by the independent oracle (``tests/oracle.py``: its own pair set, its own motion bound, coal's
exact distance), on both backends.

What is here, and why each case is hard:

* a thin rod carried by the UR5, tilted back 0.6 rad so it sweeps into the forearm (a pair the
  arm's SRDF would have removed had its exclusions applied to tools);
* a welding gun (mesh) on the flange brushing the arm and a 1 mm wire;
* grazing passes — a sphere that slides or swings past a 1 mm wire 0.1 mm away (must be proven
  free) or 0.05 mm deep (must collide), on a prismatic joint and on a 1.5 m revolute reach;
* a long-reach three-link chain among 1 mm wires;
* every joint kind (prismatic/revolute, aligned/unaligned) and primitive kind (the gadget).

Kept fast: few segments per world, mostly primitives, the oracle only where a verdict is free.
"""

from __future__ import annotations

import functools
import math

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from conftest import GADGET_CHAIN, mixed_segments, robot_oracle, rot, torus_mesh, tube_mesh
from oracle import Oracle, assert_free, assert_verdicts_sound, chain_exclusions

#: Both backends, always: CI makes the compiled one mandatory (tests/test_core.py).
BACKENDS = ["python", "compiled"]

ARM_LINKS = ("forearm_link_0", "wrist_1_link_0", "wrist_2_link_0")


# ------------------------------------------------------------------ worlds
def rod_world() -> oe.CollisionWorld:
    """UR5 carrying a 8 mm x 0.8 m rod on wrist_3_link, tilted 0.6 rad off the tool axis."""
    w = oe.CollisionWorld.from_robot("ur5")
    R = rot("x", 0.6) @ rot("x", -math.pi / 2)  # coal's cylinder axis z -> tool axis y, then tilt
    centre = np.array([0.0, 0.09, 0.0]) + 0.4 * (R @ np.array([0.0, 0.0, 1.0]))
    w.attach("rod", coal.Cylinder(0.004, 0.8), "wrist_3_link", (R, centre))
    w.add_obstacle("wire", coal.Capsule(0.0005, 2.0), (rot("y", math.pi / 2), np.array([0.0, 0.45, 0.5])))
    return w


def gun_world() -> oe.CollisionWorld:
    import scenes.meshes as meshes

    w = oe.CollisionWorld.from_robot("ur5")
    gun = meshes.welding_gun()
    w.attach("gun", oe.mesh(gun.vertices, gun.triangles), "tool0")
    V, F = tube_mesh([-0.5, 0.3, 0.4], [0.5, 0.3, 0.4], 0.0005)
    w.add_obstacle("wire", oe.mesh(V, F))
    return w


def _one_joint_world(joint, placement, body, obstacle, obstacle_placement, limits) -> oe.CollisionWorld:
    model = pin.Model()
    j = model.addJoint(0, joint, pin.SE3.Identity(), "j", np.array([1e3]), np.array([1e3]),
                       np.array([limits[0]]), np.array([limits[1]]))
    gm = pin.GeometryModel()
    gm.addGeometryObject(pin.GeometryObject("body", j, 0, placement, body))
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_obstacle("wire", obstacle, obstacle_placement)
    return w


def slider_graze(gap: float) -> oe.CollisionWorld:
    """A 1 cm sphere sliding along x; a vertical 1 mm wire whose surface is ``gap`` [m] from the
    sphere's path (negative: the sphere cuts ``-gap`` deep into it)."""
    y = 0.01 + 0.0005 + gap
    return _one_joint_world(pin.JointModelPX(), pin.SE3.Identity(), coal.Sphere(0.01),
                            coal.Capsule(0.0005, 0.5), [0.0, y, 0.0], (-1.0, 1.0))


def swing_graze(gap: float, reach: float = 1.5) -> oe.CollisionWorld:
    """A 5 mm sphere on a ``reach`` [m] arm about z; a vertical 1 mm wire just beyond its circle."""
    x = reach + 0.005 + 0.0005 + gap
    return _one_joint_world(pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([reach, 0.0, 0.0])), coal.Sphere(0.005),
                            coal.Capsule(0.0005, 0.5), [x, 0.0, 0.0], (-math.pi, math.pi))


def long_reach_world() -> oe.CollisionWorld:
    model, gm = oe.linkage(3, length=1.0, radius=0.01, axes="zyz", shape="capsule")
    w = oe.CollisionWorld.from_model(model, gm)
    for i, (y, z) in enumerate([(0.6, 0.3), (-0.9, 0.8), (1.4, -0.4)]):
        w.add_obstacle(f"wire{i}", coal.Capsule(0.0005, 4.0), (rot("y", math.pi / 2), np.array([0.0, y, z])))
    return w


# ------------------------------------------------------------------ the judge


def judge(oracle: Oracle, checker, segments) -> dict:
    """Check every segment and judge each verdict (:func:`oracle.assert_verdicts_sound`): every
    "free" is confirmed by the oracle; every witness is a real (pseudo-)collision of a pair the
    oracle knows, at the configuration the witness names."""
    segments = list(segments)
    return assert_verdicts_sound(oracle, segments, [checker.check(qa, qb) for qa, qb in segments])


@pytest.fixture(params=BACKENDS)
def SC(request):
    return functools.partial(oe.SegmentChecker, backend=request.param)


# ------------------------------------------------------------------ carried tools
def test_carried_rod_is_checked_against_its_own_arm():
    w = rod_world()
    pairs = {frozenset(p) for p in w.pairs}
    for link in ARM_LINKS + ("upper_arm_link_0", "shoulder_link_0", "base_link_0"):
        assert frozenset((link, "rod")) in pairs, link
    # The count: random configurations where coal itself finds the rod inside the arm.
    oracle = robot_oracle(w, "ur5")
    rng = np.random.default_rng(0)
    inside = 0
    while inside < 40:
        q = w.random_configuration(rng)
        for link in ARM_LINKS:
            k = oracle.names.index((link, "rod"))
            if oracle.pair_distance(k, q) <= 0.0:
                inside += 1
                assert not w.is_valid(q), (link, q)
                assert not oe.SegmentChecker(w, 0.0).check(q, q).free
                break


@pytest.mark.slow
def test_carried_rod_segments(SC):
    w = rod_world()
    counts = judge(robot_oracle(w, "ur5"), SC(w, 1e-3), mixed_segments(w, np.random.default_rng(1), 40, (0.2, 1.2)))
    assert counts["free"] >= 8 and counts["collision"] >= 8, counts


@pytest.mark.slow
def test_welding_gun_brushing_the_arm_and_a_wire(SC):
    w = gun_world()
    assert any("gun" in p and "wrist_2_link_0" in p for p in w.pairs)
    counts = judge(robot_oracle(w, "ur5"), SC(w, 1e-3), mixed_segments(w, np.random.default_rng(2), 24, (0.1, 0.6)))
    assert counts["free"] >= 4 and counts["collision"] >= 4, counts


def test_the_oracle_fails_a_world_that_drops_a_pair(SC):
    """The suite can fail: drop the rod–forearm pair and the oracle (which keeps it) objects."""
    w = rod_world()
    w.disable_pair("forearm_link_0", "rod")
    oracle = robot_oracle(w, "ur5")
    rng = np.random.default_rng(3)
    k = oracle.names.index(("forearm_link_0", "rod"))
    segs = []
    while len(segs) < 3:  # short segments from a configuration valid but for the rod in the forearm
        q = w.random_configuration(rng)
        if w.is_valid(q) and oracle.pair_distance(k, q) < -1e-3:
            qb = np.clip(q + 0.01 * rng.normal(size=w.nq), w.lower, w.upper)
            if w.is_valid(qb):
                segs.append((q, qb))
    with pytest.raises(AssertionError, match="forearm_link_0"):
        judge(oracle, SC(w, 1e-3), segs)


def _body_points(geometry) -> np.ndarray:
    """Points of a coal geometry in its own frame: a mesh's vertices, a convex's points, and for
    a primitive those of its local box's corners, edge midpoints and face centres that coal puts
    in or on it (the extreme points along the axes and diagonals that it has)."""
    if isinstance(geometry, coal.BVHModelBase):
        return np.asarray(geometry.vertices())
    if isinstance(geometry, coal.ConvexBase):
        return np.asarray(geometry.points())
    geometry.computeLocalAABB()
    lo, hi = np.asarray(geometry.aabb_local.min_), np.asarray(geometry.aabb_local.max_)
    dot, req, res = coal.Sphere(1e-12), coal.DistanceRequest(), coal.DistanceResult()
    out = []
    for u in np.ndindex(3, 3, 3):
        x = lo + np.array(u) / 2.0 * (hi - lo)
        res.clear()
        if coal.distance(dot, coal.Transform3s(np.eye(3), x), geometry, coal.Transform3s(), req, res) <= 1e-9:
            out.append(x)
    return np.array(out)


@pytest.mark.parametrize("name", ["ur5_thin", "panda_thin", "gadget"])
def test_the_oracles_speed_bound_holds_for_every_point(request, name):
    """The oracle steps by distance / speed bound, so it can miss a contact only where its bound
    is too small. Points of every body (the gadget has every primitive and prismatic and
    unaligned joints) move between two samples of a segment at most the bound times the
    parameter step, and the bound is not vacuous (some point comes within a factor 4 of it)."""
    world = request.getfixturevalue(name)
    oracle = Oracle(world)
    geoms = world.collision_model.geometryObjects
    points = [np.array([go.placement.act(x) for x in _body_points(go.geometry)]) for go in geoms]  # joint frames
    assert all(len(p) > 0 for p in points)
    data = world.model.createData()
    ts = np.linspace(0.0, 1.0, 65)
    tightest = 0.0
    for qa, qb in mixed_segments(world, np.random.default_rng(12), 30, (0.1, 1.5)):
        dq_abs = np.abs(qb - qa)
        where = []
        for t in ts:
            pin.forwardKinematics(world.model, data, qa + t * (qb - qa))
            frames = [data.oMi[int(go.parentJoint)] for go in geoms]
            where.append([points[g] @ M.rotation.T + M.translation for g, M in enumerate(frames)])
        for g, go in enumerate(geoms):
            if int(go.parentJoint) == 0:
                continue
            bound = oracle.speed_bound(g, dq_abs) * (ts[1] - ts[0])
            moved = max(float(np.linalg.norm(where[i + 1][g] - where[i][g], axis=1).max()) for i in range(len(ts) - 1))
            assert moved <= bound * (1 + 1e-9) + 1e-12, (go.name, moved, bound)
            tightest = max(tightest, moved / bound)
    assert tightest > 0.25, tightest


# ------------------------------------------------------------------ grazing passes
@pytest.mark.parametrize("make, a, b", [(slider_graze, -0.5, 0.5), (swing_graze, -0.3, 0.3)])
def test_grazing_passes(SC, make, a, b):
    free_world, deep_world = make(1e-4), make(-5e-5)
    qa, qb = np.array([a]), np.array([b])
    # 0.1 mm away: provably free (the floor margin is 10 µm) and free by the oracle.
    r = SC(free_world, 0.0).check(qa, qb)
    assert r.free and 0.0 < r.clearance_bound <= 1e-4
    assert_free(Oracle(free_world), qa, qb, floor=1e-5)
    # Strict: > 50 µm along the whole pass is true and provable; > 0.2 mm is false and refused.
    assert SC(free_world, 5e-5, strict=True).check(qa, qb).free
    assert not SC(free_world, 2e-4, strict=True).check(qa, qb).free
    # 0.05 mm deep: a collision at the closest approach, with a real witness.
    oracle = Oracle(deep_world)
    assert oracle.check(qa, qb, floor=1e-5).collides
    counts = judge(oracle, SC(deep_world, 0.0), [(qa, qb), (qb, qa)])
    assert counts == {"free": 0, "collision": 2}


# ------------------------------------------------------------------ thin obstacles, long reach, every joint
@pytest.mark.slow
def test_thin_wires_and_plates(SC, ur5_thin):
    counts = judge(robot_oracle(ur5_thin, "ur5"), SC(ur5_thin, 1e-3),
                   mixed_segments(ur5_thin, np.random.default_rng(4), 40, (0.2, 1.2)))
    assert counts["free"] >= 8 and counts["collision"] >= 8, counts


def test_long_reach_chain_among_wires(SC):
    w = long_reach_world()
    oracle = Oracle(w, chain_exclusions(["link1", "link2", "link3"]))
    assert set(oracle.names) == set(w.pairs)
    counts = judge(oracle, SC(w, 1e-3), mixed_segments(w, np.random.default_rng(5), 60, (0.05, 0.6)))
    assert counts["free"] >= 10 and counts["collision"] >= 10, counts


def test_prismatic_and_unaligned_joints(SC, gadget):
    oracle = Oracle(gadget, chain_exclusions(GADGET_CHAIN))
    assert set(oracle.names) == set(gadget.pairs)
    counts = judge(oracle, SC(gadget, 1e-3), mixed_segments(gadget, np.random.default_rng(6), 120, (0.1, 1.5)))
    assert counts["free"] >= 20 and counts["collision"] >= 20, counts


# ------------------------------------------------------------------ convex links
def _threaded_chain(shape: str) -> oe.CollisionWorld:
    """A skinny 8-link chain (as the linkage scenes', 7 cm × 5 mm) among a thin mesh torus around
    it, a 1 mm mesh wire and a 2 mm plate; ``shape`` is the links' representation."""
    base = pin.SE3(rot("y", -math.pi / 2), np.zeros(3))   # the chain points up along +z at q = 0
    model, gm = oe.linkage(8, length=0.07, radius=0.005, axes="zy", shape=shape, base=base)
    w = oe.CollisionWorld.from_model(model, gm)
    V, F = torus_mesh(0.045, 0.004)
    w.add_obstacle("torus", oe.mesh(V, F), [0.0, 0.0, 0.25])
    V, F = tube_mesh([0.08, -0.4, 0.15], [0.08, 0.4, 0.15], 0.0005)
    w.add_obstacle("wire", oe.mesh(V, F))
    w.add_obstacle("plate", coal.Box(0.6, 0.6, 0.002), [0.0, 0.0, 0.4])
    return w


def test_convex_links_are_judged_free_where_free_and_agree_with_mesh_links():
    """``linkage(shape="convex")`` (the prism as a coal convex solid, GJK) against mesh obstacles:
    every "free" is confirmed by the oracle, every witness is a real (pseudo-)collision, and the
    verdicts equal the mesh links' except on segments passing within 20 µm of contact."""
    wc, wm = _threaded_chain("convex"), _threaded_chain("prism")
    assert isinstance(wc.collision_model.geometryObjects[0].geometry, coal.ConvexBase)
    oracle = Oracle(wc, chain_exclusions([f"link{i + 1}" for i in range(8)]))
    segments = mixed_segments(wc, np.random.default_rng(41), 60, (0.3, 2.0))
    counts = judge(oracle, oe.SegmentChecker(wc, 0.0, backend="compiled"), segments)
    assert counts["free"] >= 10 and counts["collision"] >= 10, counts
    mesh_checker = oe.SegmentChecker(wm, 0.0, backend="compiled")
    convex_checker = oe.SegmentChecker(wc, 0.0, backend="compiled")
    python = oe.SegmentChecker(wc, 0.0, backend="python")
    for qa, qb in segments:
        c = convex_checker.check(qa, qb).free
        # Other bodies (mesh links) or another backend evaluate other configurations: only a
        # segment passing within the margin may be free on one and a (pseudo-)collision on another.
        for other in (mesh_checker.check(qa, qb).free, python.check(qa, qb).free):
            if other != c:
                assert oracle.check(qa, qb, contact=2 * oe.MIN_MARGIN).collides, (qa, qb)
