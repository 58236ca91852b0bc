"""CollisionWorld: robots by name, multi-robot cells, obstacles, collision pairs, bad input."""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from conftest import tube_mesh


@pytest.mark.parametrize("name, dof", [("ur3", 6), ("ur5", 6), ("ur10", 6), ("panda", 7)])
def test_robots_by_name(name, dof):
    w = oe.CollisionWorld.from_robot(name)
    assert w.nq == dof
    assert len(w.pairs) > 0
    assert np.all(w.lower < w.upper)
    assert w.is_valid(w.neutral()) in (True, False)
    assert isinstance(w.model, pin.Model) and isinstance(w.collision_model, pin.GeometryModel)


def test_unknown_robot_lists_valid_names():
    with pytest.raises(oe.UnknownNameError) as e:
        oe.CollisionWorld.from_robot("ur42")
    msg = str(e.value)
    for name in ("ur3", "ur5", "ur10", "panda"):
        assert name in msg
    assert isinstance(e.value, oe.OmplExactError)


def test_self_collision_pairs_follow_srdf_and_adjacency():
    w = oe.CollisionWorld.from_robot("ur5")
    pairs = {frozenset(p) for p in w.pairs}
    # Adjacent links are never paired.
    assert frozenset(("shoulder_link_0", "upper_arm_link_0")) not in pairs
    assert frozenset(("base_link_0", "shoulder_link_0")) not in pairs
    # SRDF-disabled: forearm vs wrist_2.
    assert frozenset(("forearm_link_0", "wrist_2_link_0")) not in pairs
    # Not disabled and not adjacent: base vs forearm stays.
    assert frozenset(("base_link_0", "forearm_link_0")) in pairs
    # Same joint (fixed-joint merged ee_link on wrist_3): dropped.
    assert frozenset(("wrist_3_link_0", "ee_link_0")) not in pairs
    # Pairs are also installed in the Pinocchio GeometryModel, for interop.
    assert len(w.collision_model.collisionPairs) == len(w.pairs)


def test_obstacle_pairs_and_static_pairs():
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("table", coal.Box(1, 1, 0.02), [0, 0, -0.02])
    names = {frozenset(p) for p in w.pairs}
    # The static base cannot move relative to a static obstacle.
    assert frozenset(("base_link_0", "table")) not in names
    for link in ("shoulder_link_0", "forearm_link_0", "wrist_3_link_0", "ee_link_0"):
        assert frozenset((link, "table")) in names


def test_multi_robot_cell_combined_configuration():
    w = oe.CollisionWorld.from_robot("ur5", prefix="a/")
    w.add_robot("ur5", prefix="b/", base=[1.0, 0.0, 0.0])
    assert w.nq == 12
    assert w.joint_names[0].startswith("a/") and w.joint_names[6].startswith("b/")
    pairs = {frozenset(p) for p in w.pairs}
    assert frozenset(("a/forearm_link_0", "b/forearm_link_0")) in pairs
    assert frozenset(("a/base_link_0", "b/wrist_3_link_0")) in pairs
    # Bases of both robots are static: no pair.
    assert frozenset(("a/base_link_0", "b/base_link_0")) not in pairs
    # Self pairs of b follow the SRDF with the prefix.
    assert frozenset(("b/forearm_link_0", "b/wrist_2_link_0")) not in pairs
    # The second robot's base is where we put it.
    M = w.placements(np.zeros(12))[w.body("b/base_link_0").index]
    assert np.allclose(M.translation, [1.0, 0.0, 0.0])
    with pytest.raises(oe.InvalidArgumentError, match="prefix"):
        w.add_robot("ur5", prefix="b/")


def test_attach_tool_moves_with_link():
    w = oe.CollisionWorld.from_robot("ur5")
    V, F = tube_mesh([0, 0, 0], [0, 0, 0.5], 0.005)
    w.attach("rod", oe.mesh(V, F), "tool0")
    b = w.body("rod")
    assert b.joint == w.model.getJointId("wrist_3_joint")
    names = {frozenset(p) for p in w.pairs}
    assert frozenset(("rod", "forearm_link_0")) in names
    assert frozenset(("rod", "wrist_3_link_0")) not in names
    with pytest.raises(oe.UnknownNameError, match="tool0"):
        w.attach("rod2", coal.Sphere(0.1), "no_such_link")


def test_world_change_invalidates_checkers():
    w = oe.CollisionWorld.from_robot("ur5")
    chk = oe.SegmentChecker(w)
    w.add_obstacle("ball", coal.Sphere(0.05), [1.0, 1.0, 1.0])
    with pytest.raises(oe.WorldChangedError):
        chk.check(np.zeros(6), np.full(6, 0.1))


def test_mesh_validation_errors():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    assert oe.mesh(V, [[0, 1, 2]]).num_tris == 1
    with pytest.raises(oe.InvalidGeometryError, match="shape"):
        oe.mesh(V[:, :2], [[0, 1, 2]])
    with pytest.raises(oe.InvalidGeometryError, match="non-finite"):
        oe.mesh(np.where(V == 1, np.nan, V), [[0, 1, 2]])
    with pytest.raises(oe.InvalidGeometryError, match=r"\[0, 3\)"):
        oe.mesh(V, [[0, 1, 3]])
    w = oe.CollisionWorld.from_robot("ur5")
    with pytest.raises(oe.InvalidGeometryError):
        w.add_obstacle("bad", "not a geometry")
    with pytest.raises(oe.InvalidGeometryError, match="unbounded"):
        w.add_obstacle("floor", coal.Halfspace(np.array([0, 0, 1.0]), 0.0))
    with pytest.raises(oe.InvalidArgumentError, match="already exists"):
        w.add_obstacle("shoulder_link_0", coal.Sphere(0.1))
    with pytest.raises(oe.InvalidArgumentError, match="rotation"):
        w.add_obstacle("skew", coal.Sphere(0.1), (np.ones((3, 3)), np.zeros(3)))


def test_missing_files_give_model_file_errors(tmp_path):
    with pytest.raises(oe.ModelFileError, match="no_mesh.stl"):
        oe.load_mesh(tmp_path / "no_mesh.stl")
    with pytest.raises(oe.ModelFileError, match="URDF"):
        oe.CollisionWorld.from_urdf(tmp_path / "robot.urdf")
    urdf = tmp_path / "robot.urdf"
    urdf.write_text("""<robot name="r"><link name="base"><collision><geometry>
        <mesh filename="package://nowhere/missing.stl"/></geometry></collision></link></robot>""")
    with pytest.raises(oe.ModelFileError):
        oe.CollisionWorld.from_urdf(urdf, package_dirs=[tmp_path])
    good = tmp_path / "ok.urdf"
    good.write_text('<robot name="r"><link name="base"/></robot>')
    with pytest.raises(oe.ModelFileError, match="SRDF"):
        oe.CollisionWorld.from_urdf(good, srdf=tmp_path / "missing.srdf")
    bad_srdf = tmp_path / "bad.srdf"
    bad_srdf.write_text("<robot><disable_collisions link1='a'/>")
    with pytest.raises(oe.ModelFileError, match="SRDF"):
        oe.CollisionWorld.from_urdf(good, srdf=bad_srdf)


def test_mesh_file_loads(tmp_path):
    V, F = tube_mesh([0, 0, 0], [0, 0, 1], 0.01)
    path = tmp_path / "wire.obj"
    with open(path, "w") as fh:
        for v in V:
            fh.write(f"v {v[0]} {v[1]} {v[2]}\n")
        for f in F:
            fh.write(f"f {f[0] + 1} {f[1] + 1} {f[2] + 1}\n")
    m = oe.load_mesh(path, scale=2.0)
    assert m.num_tris == len(F)
    assert np.isclose(np.asarray(m.vertices())[:, 2].max(), 2.0)


def test_unsupported_joint_is_rejected():
    model = pin.Model()
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    with pytest.raises(oe.UnsupportedModelError, match="JointModelFreeFlyer"):
        oe.CollisionWorld.from_model(model, pin.GeometryModel())


@pytest.mark.parametrize("bad, match", [
    (np.zeros(5), "length 6"),
    (np.array([0, 0, np.nan, 0, 0, 0]), "finite"),
    (np.array([0, 0, 0, 0, 0, np.inf]), "finite"),
    (np.array([0, 0, 4.0, 0, 0, 0]), "outside its limits"),
    ("abc", "numeric"),
])
def test_bad_configurations(bad, match):
    w = oe.CollisionWorld.from_robot("ur5")
    with pytest.raises(oe.InvalidConfigurationError, match=match):
        w.is_valid(bad)
    with pytest.raises(oe.InvalidConfigurationError, match=match):
        oe.SegmentChecker(w).check(np.zeros(6), bad)


def test_static_check_and_exact_distance_agree(ur5_thin):
    rng = np.random.default_rng(3)
    for _ in range(200):
        q = ur5_thin.random_configuration(rng)
        d = ur5_thin.distance(q).distance
        valid = ur5_thin.is_valid(q)
        if d > 1e-4:
            assert valid
        if d <= 0:
            assert not valid
        assert ur5_thin.is_valid(q, clearance=0.05) == (d > 0.05) or abs(d - 0.05) < 1e-5


def test_penetration_is_never_reported_free():
    """A cylinder deep in a 2 mm box: with warm-started GJK and contacts off (Pinocchio's
    defaults) coal once returned such a case as free; our settings must never do that."""
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slide", np.array([1e3]), np.array([1e3]),
                       np.array([-1.0]), np.array([1.0]))
    gm = pin.GeometryModel()
    gm.addGeometryObject(pin.GeometryObject("cyl", j, 0, pin.SE3.Identity(), coal.Cylinder(0.02, 0.2)))
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_obstacle("plate", coal.Box(0.002, 0.5, 0.5), [0.0, 0.0, 0.0])
    rng = np.random.default_rng(0)
    for x in rng.uniform(-0.02, 0.02, 300):
        assert not w.is_valid([x])
        assert not oe.SegmentChecker(w, 0.0).check([x], [x]).free


def test_add_model_second_chain_and_own_placements():
    m1, g1 = oe.linkage(3, length=0.3, radius=0.01, name="a")
    m2, g2 = oe.linkage(3, length=0.3, radius=0.01, name="b")
    w = oe.CollisionWorld.from_model(m1, g1, prefix="left/")
    w.add_model(m2, g2, prefix="right/", base=[0.5, 0.0, 0.0])
    assert w.nq == 6
    pairs = {frozenset(p) for p in w.pairs}
    assert frozenset(("left/a1", "right/b1")) in pairs        # robot vs robot
    assert frozenset(("left/a1", "left/a2")) not in pairs     # adjacent
    assert frozenset(("left/a1", "left/a3")) in pairs         # self-collision
    # Each checker owns its placements; only the world's (large) Data is shared, under its lock.
    c1, c2 = oe.SegmentChecker(w, backend="python"), oe.PathChecker(w, backend="python")
    assert c1._engine.kernel.geometry_data is not c2._engine.kernel.geometry_data
