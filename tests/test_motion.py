"""Motion bounds λ against numerically integrated curve lengths (paper §3.3)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from ompl_exact.motion import point_weights


def _curve_lengths(model, joint_of, points_of, qa, qb, n_steps):
    """Polyline length of each point's trajectory with ``n_steps`` steps (a lower bound that
    converges to the arc length)."""
    data = model.createData()
    prev = None
    total = None
    for t in np.linspace(0.0, 1.0, n_steps + 1):
        pin.forwardKinematics(model, data, qa + t * (qb - qa))
        pos = []
        for j, P in zip(joint_of, points_of):
            M = data.oMi[j]
            pos.append((np.asarray(M.rotation) @ P.T).T + np.asarray(M.translation))
        pos = np.concatenate(pos)
        if prev is not None:
            step = np.linalg.norm(pos - prev, axis=1)
            total = step if total is None else total + step
        prev = pos
    return total


@pytest.mark.slow
@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_body_bounds_dominate_integrated_lengths(robot):
    w = oe.CollisionWorld.from_robot(robot)
    bounds = oe.MotionBounds.from_world(w)
    gm = w.collision_model
    rng = np.random.default_rng(7)
    # Points of every body: all hull vertices (meshes) or corners, plus random interior mixes.
    joint_of, points_of, body_of = [], [], []
    for g, go in enumerate(gm.geometryObjects):
        P, r = w.hull(g)
        pick = P[rng.choice(len(P), size=min(len(P), 40), replace=False)]
        mix = rng.dirichlet(np.ones(len(pick)), size=10) @ pick
        pts = np.vstack([pick, mix])
        joint_of.append(int(go.parentJoint))
        points_of.append(pts)
        body_of += [g] * len(pts)
    body_of = np.array(body_of)
    worst = 0.0
    for _ in range(25):
        qa, qb = w.random_configuration(rng), w.random_configuration(rng)
        if rng.random() < 0.5:  # also short segments, where curvature matters less
            qb = qa + 0.1 * (qb - qa)
        lengths = _curve_lengths(w.model, joint_of, points_of, qa, qb, 600)
        lam = bounds.body_bounds(qa, qb)[body_of]
        assert np.all(lengths <= lam * (1 + 1e-9) + 1e-12), float(np.max(lengths - lam))
        worst = max(worst, float(np.max(lengths / np.maximum(lam, 1e-12))))
    assert worst > 0.5  # the bound is not absurdly loose for the most moving point


def test_pair_bound_excludes_common_ancestor_joints():
    w = oe.CollisionWorld.from_robot("ur5")
    mb = oe.MotionBounds.from_world(w)
    names = w.pairs
    k = names.index(("upper_arm_link_0", "wrist_3_link_0")) if ("upper_arm_link_0", "wrist_3_link_0") in names \
        else names.index(("upper_arm_link_0", "wrist_2_link_0"))
    a, b = (w.body(n).index for n in names[k])
    # Joints 1 (pan) and 2 (shoulder lift, carrying the upper arm) move both bodies rigidly.
    assert mb.pair[k][0] == 0 and mb.pair[k][1] == 0
    assert np.all(mb.pair[k] <= mb.body[a] + mb.body[b] + 1e-15)
    assert np.all(mb.pair[k][2:] > 0) or mb.pair[k][2] > 0


def test_bound_is_linear_in_delta_q():
    w = oe.CollisionWorld.from_robot("panda")
    mb = oe.MotionBounds.from_world(w)
    rng = np.random.default_rng(1)
    qa, qb = w.random_configuration(rng), w.random_configuration(rng)
    qm = 0.5 * (qa + qb)
    full = mb.pair_bounds(qa, qb)
    assert np.allclose(mb.pair_bounds(qa, qm), 0.5 * full)
    assert np.allclose(mb.pair_bounds(qm, qb), 0.5 * full)


@pytest.mark.parametrize("n", [1] + [pytest.param(n, marks=pytest.mark.slow) for n in (3, 6, 12)])
def test_planar_unit_chain_matches_paper_formula(n):
    """λ_i = Σ_{j≤i} (i − j + 1)|Δq_j| for the end point of link i of a planar unit chain."""
    model, geom = oe.linkage(n, length=1.0, radius=0.01, axes="z")
    w = oe.CollisionWorld.from_model(model, geom)
    rng = np.random.default_rng(n)
    end = np.array([[1.0, 0.0, 0.0]])
    for i in range(1, n + 1):
        jid = w.model.getJointId(f"link_joint{i}")
        wts = point_weights(w.model, jid, end)
        expected = np.array([(i - j + 1) if j <= i else 0 for j in range(1, n + 1)], dtype=float)
        assert np.allclose(wts, expected, rtol=0, atol=1e-12)
    # And the integrated end-point length never exceeds it.
    for _ in range(20):
        qa, qb = w.random_configuration(rng), w.random_configuration(rng)
        joints = [w.model.getJointId(f"link_joint{i}") for i in range(1, n + 1)]
        lengths = _curve_lengths(w.model, joints, [end] * n, qa, qb, 2000)
        lam = [point_weights(w.model, j, end) @ np.abs(qb - qa) for j in joints]
        assert np.all(lengths <= np.array(lam) + 1e-9)


def test_prismatic_joint_weight_is_one():
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slide", np.array([1e3]), np.array([1e3]),
                       np.array([-1.0]), np.array([1.0]))
    assert np.allclose(point_weights(model, j, np.array([[0.3, 0.2, 0.1]])), [1.0])


def test_bounds_use_the_whole_body_not_sampled_points():
    """A box body: its far corner sets the bound (hull corners, not the centre)."""
    import coal
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "spin", np.array([1e3]), np.array([1e3]),
                       np.array([-math.pi]), np.array([math.pi]))
    gm = pin.GeometryModel()
    gm.addGeometryObject(pin.GeometryObject("plank", j, 0, pin.SE3(np.eye(3), np.array([1.0, 0, 0])),
                                            coal.Box(0.2, 0.1, 0.05)))
    w = oe.CollisionWorld.from_model(model, gm)
    mb = oe.MotionBounds.from_world(w)
    assert math.isclose(mb.body[0][0], math.hypot(1.1, 0.05), rel_tol=1e-12)


# ------------------------------------------------------------------ pair bounds, independent points
def _surface_points(geometry, rng, n: int) -> np.ndarray:
    """Random points on a geometry's surface in its local frame, from its own parameters (mesh
    triangles, primitive dimensions) — not from ompl_exact.geometry.hull_points."""
    import coal

    g = geometry
    if isinstance(g, coal.BVHModelBase):
        V = np.asarray(g.vertices(), dtype=float)
        T = np.array([[g.tri_indices(i)[k] for k in range(3)] for i in range(g.num_tris)])
        tri = T[rng.integers(len(T), size=n)]
        u = rng.dirichlet(np.ones(3), size=n)
        return np.einsum("ni,nij->nj", u, V[tri])
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    if isinstance(g, coal.Sphere):
        return g.radius * d
    if isinstance(g, coal.Ellipsoid):
        return d * np.asarray(g.radii)
    if isinstance(g, coal.Box):
        h = np.asarray(g.halfSide)
        p = rng.uniform(-1, 1, size=(n, 3))
        axis = rng.integers(3, size=n)
        p[np.arange(n), axis] = rng.choice([-1.0, 1.0], size=n)
        return p * h
    r, hl = float(g.radius), float(g.halfLength)
    ang = rng.uniform(0, 2 * math.pi, n)
    z = rng.uniform(-hl, hl, n)
    if isinstance(g, coal.Cone):  # apex at +hl, base radius r at -hl
        rad = r * (hl - z) / (2 * hl)
        return np.stack([rad * np.cos(ang), rad * np.sin(ang), z], axis=1)
    ring = np.stack([r * np.cos(ang), r * np.sin(ang), z], axis=1)
    if isinstance(g, coal.Capsule):  # and the hemispherical caps
        caps = r * d + np.stack([np.zeros(n), np.zeros(n), np.sign(d[:, 2]) * hl], axis=1)
        return np.where((rng.random(n) < 0.5)[:, None], ring, caps)
    return ring  # cylinder wall (the caps lie closer to the axis)


def _ancestors(model, joint: int) -> list[int]:
    out = [joint]
    while joint != 0:
        joint = model.parents[joint]
        out.append(joint)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("which", ["ur5_rod", "panda", "gadget"])
def test_pair_bounds_dominate_relative_curve_lengths(which, request):
    """λ of every pair the checker uses bounds the sum of the longest curves the two bodies'
    points trace *relative to each other*, measured in the frame of their deepest common joint
    (integrated numerically; points sampled on the surfaces, independently of hull())."""
    import coal

    from conftest import rot

    if which == "ur5_rod":
        w = oe.CollisionWorld.from_robot("ur5")
        w.attach("rod", coal.Cylinder(0.004, 0.8), "wrist_3_link", (rot("x", 0.6), np.array([0.0, 0.3, 0.0])))
    elif which == "panda":
        w = oe.CollisionWorld.from_robot("panda")
    else:
        w = request.getfixturevalue("gadget")
    model, gm = w.model, w.collision_model
    mb = oe.MotionBounds.from_world(w)
    rng = np.random.default_rng(3)
    pts = []
    for go in gm.geometryObjects:
        P = _surface_points(go.geometry, rng, 60)
        pts.append((np.asarray(go.placement.rotation) @ P.T).T + np.asarray(go.placement.translation))
    data = model.createData()
    tight = 0.0
    for trial in range(8):
        qa, qb = w.random_configuration(rng), w.random_configuration(rng)
        if trial % 2:
            qb = qa + 0.2 * (qb - qa)
        lam = mb.pair_bounds(qa, qb)
        prev, length = None, None
        for t in np.linspace(0.0, 1.0, 401):
            pin.forwardKinematics(model, data, qa + t * (qb - qa))
            rel = []
            for i, j in w.pair_indices:
                ji, jj = int(gm.geometryObjects[i].parentJoint), int(gm.geometryObjects[j].parentJoint)
                ca = _ancestors(model, ji)
                c = next(a for a in ca if a in set(_ancestors(model, jj)))
                Mc_inv = data.oMi[c].inverse()
                for g, jg in ((i, ji), (j, jj)):
                    M = Mc_inv * data.oMi[jg]
                    rel.append((np.asarray(M.rotation) @ pts[g].T).T + np.asarray(M.translation))
            cur = np.stack(rel)  # (2·pairs, points, 3)
            if prev is not None:
                step = np.linalg.norm(cur - prev, axis=2)
                length = step if length is None else length + step
            prev = cur
        longest = length.max(axis=1).reshape(-1, 2).sum(axis=1)  # per pair: A's longest + B's longest
        assert np.all(longest <= lam * (1 + 1e-9) + 1e-12), float(np.max(longest - lam))
        tight = max(tight, float(np.max(longest / np.maximum(lam, 1e-12))))
    assert tight > 0.3  # and not absurdly loose for the most moving pair
