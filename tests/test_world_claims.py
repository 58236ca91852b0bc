"""What the world accepts, and what its kinematics mean (issue "Every claim checked", points 1, 2,
3 and 5): every input the world takes is a geometry or a kinematic model whose motion the bounds
describe exactly as Pinocchio computes it, or a typed error; bodies that never move relative to
each other are decided once, at first use for checking.

Verdicts are judged by the independent oracle (``tests/oracle.py``), placements against
Pinocchio's own ``updateGeometryPlacements`` on the world's model.
"""

from __future__ import annotations

import math
import warnings

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from conftest import rot, tube_mesh
from oracle import Oracle, assert_verdict_sound, chain_exclusions

BACKENDS = ["python", "compiled"]


def _joint(model, parent, jm, placement, name, lo, hi):
    return model.addJoint(parent, jm, placement, name, np.array([1e3]), np.array([1e3]), np.array([lo]),
                          np.array([hi]))


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


# ------------------------------------------------------------------ 1. one kinematics
def skewed_world() -> oe.CollisionWorld:
    """Every accepted joint kind twice, with odd unit axes, offsets and nested rotated placements,
    geometries placed off their joints' origins and rotated; thin obstacles around."""
    model, gm = pin.Model(), pin.GeometryModel()
    rng = np.random.default_rng(11)
    kinds = [pin.JointModelRX(), pin.JointModelRY(), pin.JointModelRZ(),
             pin.JointModelRevoluteUnaligned(_unit([0.3, -0.7, 0.2])), pin.JointModelPX(), pin.JointModelPY(),
             pin.JointModelPZ(), pin.JointModelPrismaticUnaligned(_unit([-0.5, 0.1, 0.9])),
             pin.JointModelRevoluteUnaligned(_unit([1.0, 1e-7, -2.0])),
             pin.JointModelPrismaticUnaligned(_unit([0.2, 0.2, -0.1]))]
    parent, names = 0, []
    for i, jm in enumerate(kinds):
        R = pin.utils.rpyToMatrix(*rng.uniform(-math.pi, math.pi, 3))
        t = rng.uniform(-0.03, 0.08, 3) + np.array([0.06, 0.0, 0.0])
        prismatic = jm.shortname().startswith("JointModelP")
        parent = _joint(model, parent, jm, pin.SE3(R, t), f"j{i}", -0.05 if prismatic else -2.5,
                        0.07 if prismatic else 2.5)
        Rg = pin.utils.rpyToMatrix(*rng.uniform(-math.pi, math.pi, 3))
        geometry = (coal.Box(0.05, 0.012, 0.02), coal.Capsule(0.008, 0.04), coal.Sphere(0.015))[i % 3]
        names.append(f"link{i}")
        gm.addGeometryObject(pin.GeometryObject(names[-1], parent, 0, pin.SE3(Rg, rng.uniform(-0.02, 0.02, 3)),
                                                geometry))
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_obstacle("wire", coal.Capsule(0.0005, 1.5), (rot("x", math.pi / 2), np.array([0.2, 0.0, 0.1])))
    Vw, Fw = tube_mesh([0.0, -0.4, 0.3], [0.3, 0.4, -0.2], 0.0005)
    w.add_obstacle("wire_mesh", oe.mesh(Vw, Fw))
    w.add_obstacle("plate", coal.Box(0.5, 0.5, 0.002), [0.1, 0.0, -0.15])
    w._chain = names  # the test's own record of which links are adjacent
    return w


def test_core_moves_every_accepted_joint_kind_as_pinocchio_does():
    w = skewed_world()
    checker = oe.SegmentChecker(w, backend="compiled")
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(100):
        q = w.random_configuration(rng)
        core = np.array(checker._engine._engine.placements(q, w.nq)).reshape(-1, 12)
        for g, M in enumerate(w.placements(q)):  # Pinocchio's updateGeometryPlacements on the world's model
            worst = max(worst, float(np.abs(core[g, :9].reshape(3, 3) - M.rotation).max()),
                        float(np.abs(core[g, 9:] - M.translation).max()))
    assert worst <= 1e-12, worst


@pytest.mark.parametrize("backend", BACKENDS)
def test_skewed_chain_verdicts_are_judged_true(backend):
    w = skewed_world()
    oracle = Oracle(w, chain_exclusions(w._chain))
    checker = oe.SegmentChecker(w, backend=backend)
    rng = np.random.default_rng(5)
    free = collided = 0
    for _ in range(30):
        qa = w.random_configuration(rng)
        qb = np.clip(qa + rng.normal(scale=0.4, size=w.nq) * (w.upper - w.lower) / 4, w.lower, w.upper)
        if not (w.is_valid(qa) and w.is_valid(qb)):
            continue
        r = checker.check(qa, qb)
        if assert_verdict_sound(oracle, qa, qb, r):  # free by the oracle, or a real witness
            free += 1
        else:
            collided += 1
    assert free >= 5 and collided >= 1, (free, collided)


@pytest.mark.parametrize("kind", ["revolute", "prismatic"])
@pytest.mark.parametrize("axis", [[0.0, 0.0, 3.0], [0.0, 0.6, 0.6], [0.0, 0.0, 1.0 + 1e-9]])
def test_non_unit_axis_is_refused_at_load(kind, axis):
    model, gm = pin.Model(), pin.GeometryModel()
    jm = (pin.JointModelRevoluteUnaligned if kind == "revolute" else pin.JointModelPrismaticUnaligned)(np.array(axis))
    j = _joint(model, 0, jm, pin.SE3.Identity(), "j", -1.0, 1.0)
    gm.addGeometryObject(pin.GeometryObject("arm", j, 0, pin.SE3(np.eye(3), np.array([0.5, 0.0, 0.0])),
                                            coal.Box(0.2, 0.02, 0.02)))
    with pytest.raises(oe.UnsupportedModelError, match="'j'.*unit vector"):
        oe.CollisionWorld.from_model(model, gm)


def test_non_rigid_placements_are_refused_at_load():
    model, gm = pin.Model(), pin.GeometryModel()
    j = _joint(model, 0, pin.JointModelRZ(), pin.SE3(np.diag([2.0, 1.0, 1.0]), np.zeros(3)), "stretch", -1.0, 1.0)
    gm.addGeometryObject(pin.GeometryObject("arm", j, 0, pin.SE3.Identity(), coal.Box(0.2, 0.02, 0.02)))
    with pytest.raises(oe.UnsupportedModelError, match="'stretch' placement.*not a proper rotation"):
        oe.CollisionWorld.from_model(model, gm)
    model, gm = pin.Model(), pin.GeometryModel()
    j = _joint(model, 0, pin.JointModelRZ(), pin.SE3.Identity(), "j", -1.0, 1.0)
    shear = np.eye(3)
    shear[0, 1] = 0.3
    gm.addGeometryObject(pin.GeometryObject("arm", j, 0, pin.SE3(shear, np.zeros(3)), coal.Box(0.2, 0.02, 0.02)))
    with pytest.raises(oe.InvalidGeometryError, match="'arm' placement"):
        oe.CollisionWorld.from_model(model, gm)


def test_urdf_axes_arrive_normalised(tmp_path):
    """Pinocchio's URDF parser normalises axes: a URDF with axis "0 0 3" loads, as a unit axis."""
    urdf = tmp_path / "r.urdf"
    urdf.write_text("""<robot name="r"><link name="base"/>
      <link name="l1"><collision><geometry><box size="0.2 0.02 0.02"/></geometry></collision></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0.7071 3"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>""")
    w = oe.CollisionWorld.from_urdf(urdf)
    assert abs(np.linalg.norm(w.model.joints[1].extract().axis) - 1.0) < 1e-15


# ------------------------------------------------------------------ 2. geometry at the door
def _bad_geometries():
    unbuilt = coal.BVHModelOBBRSS()
    unbuilt.beginModel(1, 3)
    swept = coal.Box(0.1, 0.1, 0.1)
    swept.setSweptSphereRadius(0.01)
    cases = [
        ("sphere radius NaN", coal.Sphere(math.nan), "radius"),
        ("sphere radius inf", coal.Sphere(math.inf), "radius"),
        ("sphere radius 0", coal.Sphere(0.0), "radius"),
        ("box negative side", coal.Box(-0.1, 0.1, 0.1), "halfSide"),
        ("box zero side", coal.Box(0.1, 0.0, 0.1), "halfSide"),
        ("cylinder NaN radius", coal.Cylinder(math.nan, 0.2), "radius"),
        ("capsule zero length", coal.Capsule(0.01, 0.0), "halfLength"),
        ("cone negative length", coal.Cone(0.01, -0.2), "halfLength"),
        ("ellipsoid inf radius", coal.Ellipsoid(0.1, math.inf, 0.1), "radii"),
        ("triangle collinear", coal.TriangleP(np.zeros(3), np.array([1.0, 0, 0]), np.array([2.0, 0, 0])), "collinear"),
        ("triangle NaN corner", coal.TriangleP(np.zeros(3), np.array([1.0, 0, 0]), np.array([0, math.nan, 0])),
         "corners"),
        ("empty mesh", coal.BVHModelOBBRSS(), "not built|empty"),
        ("mesh not built", unbuilt, "not built"),
        ("swept-sphere radius", swept, "swept-sphere"),
    ]
    # (A coplanar ConvexBase cannot be made: coal's convexHull crashes on one, so it never reaches us.)
    return cases


BAD = _bad_geometries()


@pytest.mark.parametrize("label, geometry, field", BAD, ids=[c[0] for c in BAD])
@pytest.mark.parametrize("door", ["add_obstacle", "attach", "add_model"])
def test_geometry_that_is_no_geometry_is_refused(label, geometry, field, door):
    w = oe.CollisionWorld.from_robot("ur5")
    with pytest.raises(oe.InvalidGeometryError, match=field) as err:
        if door == "add_obstacle":
            w.add_obstacle("bad", geometry, [0.4, 0.4, 0.4])
        elif door == "attach":
            w.attach("bad", geometry, "tool0")
        else:
            model, gm = pin.Model(), pin.GeometryModel()
            j = _joint(model, 0, pin.JointModelPX(), pin.SE3.Identity(), "slide", -0.5, 0.5)
            gm.addGeometryObject(pin.GeometryObject("bad", j, 0, pin.SE3.Identity(), geometry))
            w.add_model(model, gm, prefix="r2/", base=[1.0, 0.0, 0.0])
    assert "bad" in str(err.value)  # the body is named
    assert not any(n.endswith("bad") for n in w.body_names)  # nothing half-added


def test_urdf_with_a_zero_box_names_the_body(tmp_path):
    urdf = tmp_path / "r.urdf"
    urdf.write_text("""<robot name="r"><link name="base"/>
      <link name="l1"><collision><geometry><box size="0 0.02 0.02"/></geometry></collision></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>""")
    with pytest.raises(oe.InvalidGeometryError, match="l1_0.*halfSide"):
        oe.CollisionWorld.from_urdf(urdf)


def test_scene_file_geometry_is_validated(tmp_path):
    import scenes

    path = tmp_path / "cell.toml"
    path.write_text('format = 1\nname = "cell"\nstart = [0, -1.5, 1.5, 0, 0, 0]\ngoal = [1, -1.5, 1.5, 0, 0, 0]\n'
                    '[[robots]]\nrobot = "ur5"\n'
                    '[[obstacles]]\nname = "ball"\ngeometry = { box = [0.0, 0.1, 0.1] }\nplacement = [0.4, 0.4, 0.4]\n')
    with pytest.raises(oe.OmplExactError, match=r"obstacles\[0\]|ball"):
        scenes.load(path)


# ------------------------------------------------------------------ 3. the world keeps its own copy
@pytest.mark.parametrize("backend", BACKENDS)
def test_changing_the_callers_geometry_changes_nothing(backend):
    w = oe.CollisionWorld.from_robot("ur5")
    box = coal.Box(0.05, 0.05, 0.05)
    w.add_obstacle("box", box, [0.4, 0.4, 0.4])
    V, F = tube_mesh([-0.4, -0.4, 0.0], [-0.4, -0.4, 1.0], 0.001)
    wire = oe.mesh(V, F)
    w.add_obstacle("wire", wire)
    tool = coal.Cylinder(0.01, 0.1)
    w.attach("tool", tool, "tool0")
    q = w.neutral()
    before = (w.distance(q).distance, w.is_valid(q), w.revision)
    box.halfSide = np.array([0.5, 0.5, 0.5])          # would swallow the arm
    wire.beginReplaceModel()
    for _ in range(wire.num_vertices):
        wire.replaceVertex(np.zeros(3))
    wire.endReplaceModel(True, True)
    tool.radius = 1.0
    after = (w.distance(q).distance, w.is_valid(q), w.revision)
    assert after == before
    assert oe.SegmentChecker(w, backend=backend).check(q, q).free == before[1]


def test_changing_the_callers_model_geometry_changes_nothing():
    model, gm = pin.Model(), pin.GeometryModel()
    j = _joint(model, 0, pin.JointModelPX(), pin.SE3.Identity(), "slide", -0.5, 0.5)
    ball = coal.Sphere(0.01)
    gm.addGeometryObject(pin.GeometryObject("ball", j, 0, pin.SE3.Identity(), ball))
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_obstacle("post", coal.Capsule(0.005, 0.4), [0.0, 0.1, 0.0])
    d = w.distance([0.0]).distance
    ball.radius = 0.5
    gm.geometryObjects[0].geometry.radius = 0.5
    assert w.distance([0.0]).distance == d and w.is_valid([0.0])


# ------------------------------------------------------------------ 5. static overlaps
def _plate_through_base() -> oe.CollisionWorld:
    """A 4 mm plate cutting through the UR5's base link only (the shoulder is above it)."""
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("plate", coal.Box(0.6, 0.6, 0.004), [0.0, 0.0, 0.012])
    return w


def test_plate_through_the_base_is_refused_wherever_the_world_is_checked():
    w = _plate_through_base()
    (o,) = w.static_overlaps()
    assert set(o.bodies) == {"base_link_0", "plate"} and o.kind == "error" and o.distance <= 0.0
    q = w.neutral()
    oracle = Oracle(w)  # the judge's own pair set sees the static pair
    assert oracle.world.distance(q).distance > 0  # no pair of the world reports it ...
    assert oracle.distance(q)[0] <= 0.0           # ... the independent judge does
    for use in (lambda: w.is_valid(q), lambda: w.static_checker(), lambda: oe.SegmentChecker(w),
                lambda: oe.SegmentChecker(w, backend="python"), lambda: oe.PathChecker(w),
                lambda: oe.certify(w, [q, q]), lambda: oe.make_setup(w)):
        with pytest.raises(oe.StaticOverlapError, match="base_link_0.*plate.*disable_pair"):
            use()


def test_a_disabled_static_overlap_is_the_users_choice():
    w = _plate_through_base()
    w.disable_pair("plate", "base_link_0")
    assert [o.kind for o in w.static_overlaps()] == ["disabled"]
    assert w.disabled_pairs == [("base_link_0", "plate")]
    assert w.is_valid(w.neutral())


def test_fixture_on_the_base_and_overlapping_robots_are_refused():
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("table", coal.Box(1.0, 1.0, 0.1), [0.6, 0.0, 0.3])
    w.attach("fixture", coal.Box(0.2, 0.2, 0.3), "base_link", [0.3, 0.0, 0.2])
    (o,) = w.static_overlaps()
    assert set(o.bodies) == {"fixture", "table"} and o.kind == "error" and o.distance < -0.1
    with pytest.raises(oe.StaticOverlapError, match="fixture"):
        oe.SegmentChecker(w)
    cell = oe.CollisionWorld.from_robot("ur5", prefix="a/").add_robot("ur5", prefix="b/", base=[0.05, 0.0, 0.0])
    assert {frozenset(o.bodies) for o in cell.static_overlaps()} == {frozenset(("a/base_link_0", "b/base_link_0"))}
    with pytest.raises(oe.StaticOverlapError, match="a/base_link_0"):
        cell.is_valid(cell.neutral())


def test_obstacles_resting_on_each_other_are_a_warning_only():
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("tray", coal.Box(0.3, 0.3, 0.02), [0.5, 0.0, 0.2])
    w.add_obstacle("box", coal.Box(0.1, 0.1, 0.1), [0.5, 0.0, 0.255])  # sinks 5 mm into the tray
    assert [(set(o.bodies), o.kind) for o in w.static_overlaps()] == [({"tray", "box"}, "warning")]
    with pytest.warns(oe.StaticOverlapWarning, match="tray"):
        assert w.is_valid(w.neutral())
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # said once per world revision
        oe.SegmentChecker(w)


def test_robot_own_rigid_parts_are_not_overlaps():
    """A tool on its flange and links merged by fixed joints touch by design: not listed."""
    w = oe.CollisionWorld.from_robot("panda")  # fingers locked onto the hand's joint
    w.attach("gun", coal.Cylinder(0.02, 0.2), "panda_hand")
    assert w.static_overlaps() == []


@pytest.mark.parametrize("name", ["cage-gun", "machine-tool"])
def test_builtin_scenes_disable_their_mountings_knowingly(name):
    import scenes

    kinds = [(set(o.bodies), o.kind) for o in scenes.load(name).world.static_overlaps()]
    assert kinds and all(k == "disabled" for _, k in kinds), kinds


def test_verify_refuses_a_world_whose_static_parts_touch():
    """A certificate of a world where the base–plate contact was disabled, replayed against the same
    world without that choice: the pair list and fingerprint are the same (static pairs are never
    pairs), so only verify's own look at the static parts can refuse it."""
    knowing = _plate_through_base().disable_pair("base_link_0", "plate")
    q = knowing.neutral()
    qb = q.copy()
    qb[0] += 0.3
    cert = oe.certify(knowing, [q, qb])
    assert cert.free and oe.verify(knowing, cert).ok
    unaware = _plate_through_base()
    r = oe.verify(unaware, cert)
    assert not r.ok and "base_link_0" in r.reason and "plate" in r.reason
