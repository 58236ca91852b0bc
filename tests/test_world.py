"""CollisionWorld: robots by name, multi-robot cells, obstacles, collision pairs, bad input."""

from __future__ import annotations

import math
import sys
import threading
import warnings

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from conftest import robot_exclusions, robot_oracle, tube_mesh
from oracle import Oracle


@pytest.mark.parametrize("name, dof", [("ur3", 6), ("ur5", 6), ("ur10", 6), ("panda", 7)])
def test_robots_by_name(name, dof):
    w = oe.CollisionWorld.from_robot(name)
    assert w.nq == dof
    assert len(w.pairs) > 0
    assert np.all(w.lower < w.upper)
    d, pair = robot_oracle(w, name).distance(w.neutral())  # an independent judge of the same pairs
    assert w.is_valid(w.neutral()) == (d > oe.MIN_MARGIN), (d, pair)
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


# ------------------------------------------------------------------ the pair rule, every route
def _oracle_pairs(world, robots) -> set:
    """The pair set the independent oracle derives from the model and the robots' files."""
    excluded = set()
    for robot, prefix in robots:
        excluded |= robot_exclusions(robot, prefix)
    oracle = Oracle(world, excluded)
    # The oracle also judges static bodies of different owners (two robots' bases): those never
    # move apart, so the world decides them once (static_overlaps) instead of as pairs.
    static = {b.name for b in world.bodies if b.is_static}
    return {frozenset(p) for p in oracle.names if not set(p) <= static}


def test_tool_on_a_link_the_srdf_names_meets_the_whole_arm():
    w = oe.CollisionWorld.from_robot("ur5")
    w.attach("rod", coal.Cylinder(0.004, 0.8), "wrist_3_link", [0.0, 0.3, 0.0])
    pairs = {frozenset(p) for p in w.pairs}
    assert w.body("rod").attached and not w.body("forearm_link_0").attached
    # The SRDF disables forearm/wrist_1/wrist_2 against wrist_3_link — the link, not its tool.
    for link in ("forearm_link_0", "wrist_1_link_0", "wrist_2_link_0", "upper_arm_link_0"):
        assert frozenset(("rod", link)) in pairs
    assert frozenset(("rod", "wrist_3_link_0")) not in pairs  # same joint: rigid
    assert frozenset(("forearm_link_0", "wrist_3_link_0")) not in pairs  # the SRDF still holds for links
    assert pairs == _oracle_pairs(w, [("ur5", "")])
    w.disable_pair("rod", "wrist_2_link_0")  # the explicit way out
    assert frozenset(("rod", "wrist_2_link_0")) not in {frozenset(p) for p in w.pairs}


def test_locking_a_joint_does_not_make_links_adjacent():
    w = oe.CollisionWorld.from_robot("ur5", locked_joints={"elbow_joint": 0.5})
    pairs = {frozenset(p) for p in w.pairs}
    assert w.nq == 5
    # Upper arm and forearm are now one rigid body; wrist_1 hangs on it but is not adjacent to
    # the upper arm in the robot as built (only to the forearm).
    assert frozenset(("upper_arm_link_0", "forearm_link_0")) not in pairs
    assert frozenset(("upper_arm_link_0", "wrist_1_link_0")) in pairs
    assert pairs == _oracle_pairs(w, [("ur5", "")])


def test_prefixed_robots_with_tools_in_one_cell():
    w = oe.CollisionWorld.from_robot("ur5", prefix="a/")
    w.add_robot("panda", prefix="b/", base=[1.2, 0.0, 0.0])
    w.attach("a/gun", coal.Box(0.05, 0.05, 0.3), "a/tool0", [0.0, 0.0, 0.15])
    w.attach("b/rod", coal.Cylinder(0.005, 0.5), "b/panda_hand", [0.0, 0.0, 0.2])
    pairs = {frozenset(p) for p in w.pairs}
    assert frozenset(("a/gun", "b/rod")) in pairs and frozenset(("a/gun", "b/panda_link7_0")) in pairs
    assert frozenset(("b/rod", "b/panda_link6_0")) in pairs and frozenset(("a/gun", "a/wrist_2_link_0")) in pairs
    assert pairs == _oracle_pairs(w, [("ur5", "a/"), ("panda", "b/")])


@pytest.mark.slow
def test_scene_file_tools_and_disables():
    import scenes

    checked = 0
    for name in scenes.names():
        scene = scenes.load(name)
        w = scene.world
        robots = []
        for prefix in w.robot_prefixes:
            spec = next((r for r in scene.spec.get("robots", []) if r.get("prefix", "") == prefix), None)
            robots.append((spec["robot"], prefix) if spec and "robot" in spec else None)
        if None in robots:
            continue  # linkage scenes: built in code, covered by test_add_model_second_chain
        disabled = {frozenset(p) for p in scene.spec.get("disable", [])}
        assert {frozenset(p) for p in w.pairs} == _oracle_pairs(w, robots) - disabled, name
        checked += 1
    assert checked >= 6  # every arm scene, car-body's six robots included


def test_static_checker_made_before_the_pairs_exist():
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("slab", coal.Box(2.0, 2.0, 0.02), [0.0, 0.0, 0.5])
    static = w.static_checker(0.0)  # first thing: the pairs are built on demand, not missed
    up = np.array([0.0, -math.pi / 2, 0.0, -math.pi / 2, 0.0, 0.0])
    assert not static(up) and not w.is_valid(up)


def test_python_static_checkers_built_on_threads_warn_nothing():
    """Pinocchio's GeometryData comes with coal's deprecated cached-GJK-guess switch on; the
    world replaces those requests rather than assigning the deprecated attribute under a
    catch_warnings block, whose process-wide filters leaked the warning across threads."""
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("slab", coal.Box(2.0, 2.0, 0.02), [0.0, 0.0, 0.5])
    up = np.array([0.0, -math.pi / 2, 0.0, -math.pi / 2, 0.0, 0.0])
    verdicts = []

    def build() -> None:
        for _ in range(20):
            verdicts.append(oe.StaticChecker(w, 0.0, backend="python")(up))

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)              # switch threads often: the old code's leak showed then
    try:
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            threads = [threading.Thread(target=build) for _ in range(4)]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
    finally:
        sys.setswitchinterval(interval)
    assert verdicts == [False] * 80          # every checker built, and each finds the slab
    assert [str(x.message) for x in seen if issubclass(x.category, DeprecationWarning)] == []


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
    with pytest.raises(oe.InvalidGeometryError, match="unbounded"):  # a half-space is accepted (add_halfspace)
        w.add_obstacle("floor", coal.Plane(np.array([0, 0, 1.0]), 0.0))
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
    # a path is validated in one test, and a failure names its first bad configuration
    with pytest.raises(oe.InvalidConfigurationError, match=r"path\[1\].*" + match):
        oe.PathChecker(w).check([np.zeros(6), bad, np.zeros(6)])
    with pytest.raises(oe.InvalidConfigurationError, match=r"paths\[1\]\[2\]"):
        oe.PathChecker(w).check_many([[np.zeros(6)], [np.zeros(6), np.zeros(6), bad]], threads=1)


def test_validate_path_returns_a_checked_copy():
    """CollisionWorld.validate_path: one (n, nq) float copy of a good path (lists, arrays, ints
    alike), an empty path as (0, nq); a ragged path names the configuration of the wrong length."""
    w = oe.CollisionWorld.from_robot("ur5")
    q = np.zeros(6)
    A = w.validate_path([q, [0, 0, 1, 0, 0, 0]])
    assert A.shape == (2, 6) and A.dtype == float and A[1, 2] == 1.0
    A[0, 0] = 1.0
    assert q[0] == 0.0                                   # a copy
    assert w.validate_path([]).shape == (0, 6)
    with pytest.raises(oe.InvalidConfigurationError, match=r"path\[1\] must have length 6"):
        w.validate_path([q, np.zeros(5), q])
    with pytest.raises(oe.InvalidConfigurationError, match=r"seg\[0\].*length 6"):
        w.validate_path(np.zeros(6), "seg")              # one configuration, not a path


def test_within_limits_compiled_and_numpy_agree_on_the_edges():
    """The compiled fast path of configuration validation (_compiled.within_limits) says what the
    numpy test says: bounds inclusive, NaN, ±inf, a value one ulp outside, a wrong width."""
    from ompl_exact import _compiled

    if not _compiled.available():
        pytest.skip(f"compiled core not built: {_compiled.unavailable_reason()}")
    lo, hi = np.array([-1.0, 0.0, -np.pi]), np.array([1.0, 2.0, np.pi])

    def numpy_says(q):
        return bool(q.shape[1:] == lo.shape and ((q >= lo) & (q <= hi)).all())

    cases = [np.array([lo, hi]), np.array([[0.0, 1.0, 0.0]]), np.array([[np.nextafter(1.0, 2.0), 1.0, 0.0]]),
             np.array([[0.0, np.nextafter(0.0, -1.0), 0.0]]), np.array([[0.0, 1.0, np.nan]]),
             np.array([[0.0, 1.0, 0.0], [np.inf, 1.0, 0.0]]), np.array([[-np.inf, 1.0, 0.0]]),
             np.zeros((2, 4)), np.zeros((1, 2))]
    says = [_compiled.within_limits(np.ascontiguousarray(q), lo, hi) for q in cases]
    assert says == [numpy_says(q) for q in cases]
    assert says == [True, True, False, False, False, False, False, False, False]


@pytest.mark.slow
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
    # Each checker owns its mutable data; only the world's (large) Data is shared, under its lock.
    c1, c2 = oe.SegmentChecker(w, backend="python"), oe.PathChecker(w, backend="python")
    assert c1._engine.kernel is not c2._engine.kernel
    assert not {id(p[4]) for p in c1._engine.kernel._pairs} & {id(p[4]) for p in c2._engine.kernel._pairs}
    c3, c4 = oe.SegmentChecker(w, backend="compiled"), oe.SegmentChecker(w, backend="compiled")
    assert c3._engine._engine is not c4._engine._engine  # each its own engine, one shared World


def test_bad_tools_give_typed_errors():
    w = oe.CollisionWorld.from_robot("ur5")
    with pytest.raises(oe.UnknownNameError, match="wrist_3_link"):  # the valid links are listed
        w.attach("rod", coal.Cylinder(0.004, 0.8), "wrist_4_link")
    with pytest.raises(oe.InvalidArgumentError, match="finite"):
        w.attach("rod", coal.Cylinder(0.004, 0.8), "tool0", [0.0, math.nan, 0.0])
    with pytest.raises(oe.InvalidArgumentError, match="finite"):
        M = np.eye(4)
        M[0, 3] = math.inf
        w.attach("rod", coal.Cylinder(0.004, 0.8), "tool0", M)
    for geometry in (coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0), coal.OcTree(0.1)):
        with pytest.raises(oe.InvalidGeometryError, match="valid types|unbounded"):
            w.attach("bad", geometry, "tool0")
    swept = coal.Sphere(0.01)
    swept.setSweptSphereRadius(math.nan)  # coal refuses negative radii, not NaN
    with pytest.raises(oe.InvalidGeometryError, match="swept-sphere"):
        w.attach("bad", swept, "tool0")
    assert "rod" not in w.body_names and "bad" not in w.body_names  # nothing half-added
