"""Distance lower bounds η (paper §3.2) against coal's exact distance."""

from __future__ import annotations

import math

import coal
import numpy as np
import pytest

import ompl_exact as oe
from conftest import free_configurations, rot, thin_world
from ompl_exact import _compiled
from ompl_exact.reference import ReferenceKernel as PythonKernel
from ompl_exact.settings import CheckerConfig, pair_settings


def _eta_function(world, backend, margins, break_distance):
    """q -> [η or None per pair] on one backend (both must give bounds, not the same ones)."""
    if backend == "python":
        kernel = PythonKernel(world, margins, break_distance)
        return lambda q: kernel.etas(kernel.point(q))
    config = CheckerConfig(float(margins[0]), break_distance=break_distance)
    eng = _compiled.CompiledEngine(world, pair_settings(world, config), config)._engine
    return lambda q: [None if math.isnan(e) else e for e in eng.eta_all(q, world.nq, break_distance)]


def _near_contact(world, rng, n):
    """Configurations close to contact: bisect between a free and a colliding configuration."""
    out = []
    while len(out) < n:
        a, b = world.random_configuration(rng), world.random_configuration(rng)
        va, vb = world.is_valid(a), world.is_valid(b)
        if va == vb:
            continue
        free, hit = (a, b) if va else (b, a)
        for _ in range(rng.integers(6, 30)):
            mid = 0.5 * (free + hit)
            if world.is_valid(mid):
                free = mid
            else:
                hit = mid
        out.append(free)
    return out


def _primitive_world(robot):
    w = thin_world(robot)
    w.add_obstacle("ball", coal.Sphere(0.04), [-0.3, 0.3, 0.6])
    w.add_obstacle("capsule", coal.Capsule(0.005, 0.6), (rot("x", 0.7), np.array([0.3, 0.3, 0.2])))
    w.add_obstacle("cone", coal.Cone(0.05, 0.1), [0.0, -0.45, 0.8])
    w.add_obstacle("post", coal.Cylinder(0.015, 0.9), [-0.5, 0.1, 0.45])
    return w


# A light case for the fast loop, the heavy ones marked slow (pyproject, "markers").
@pytest.mark.parametrize("robot, n_random, n_near, min_checked, min_small", [
    ("panda", 60, 20, 10_000, 10),
    pytest.param("ur5", 900, 300, 10_000, 100, marks=pytest.mark.slow),
    pytest.param("panda", 600, 200, 10_000, 100, marks=pytest.mark.slow)])
@pytest.mark.parametrize("break_distance", [1e-3, 0.02])
@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_eta_never_exceeds_exact_distance(robot, n_random, n_near, min_checked, min_small, break_distance, backend):
    w = _primitive_world(robot)
    margins = np.full(len(w.pairs), 1e-3)
    etas_at = _eta_function(w, backend, margins, break_distance)
    rng = np.random.default_rng(11)
    qs = [w.random_configuration(rng) for _ in range(n_random)] + _near_contact(w, rng, n_near)
    checked = small = 0
    for q in qs:
        etas = etas_at(q)
        exact = w.pair_distances(q)
        for k, (eta, d) in enumerate(zip(etas, exact)):
            if eta is None:
                # Within the margin: the pair must really be closer than it (GJK tolerance aside).
                assert d <= 1e-3 + 1e-6, (w.pairs[k], d)
                continue
            checked += 1
            small += d < 0.01
            assert eta <= d, (w.pairs[k], eta, d, q)
            assert eta > 0
    assert checked > min_checked and small > min_small, (checked, small)


@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_eta_is_history_independent(backend):
    """Same configuration, same bound, whatever was queried before (no GJK warm start)."""
    w = _primitive_world("ur5")
    f1 = _eta_function(w, backend, np.full(len(w.pairs), 1e-3), 0.01)
    f2 = _eta_function(w, backend, np.full(len(w.pairs), 1e-3), 0.01)
    rng = np.random.default_rng(5)
    qs = free_configurations(w, 40, rng)
    ref = [f1(q) for q in qs]
    for i in rng.permutation(len(qs)):
        assert f2(qs[i]) == ref[i]


def test_margin_floor_and_formula():
    req = oe.distance.make_request(0.0)
    assert req.security_margin == oe.MIN_MARGIN
    assert req.gjk_initial_guess == coal.GJKInitialGuess.DefaultGuess
    # Two unit spheres 1 m apart (surface distance 1 - 0.2): η within GJK tolerance below it.
    a, b = coal.Sphere(0.1), coal.Sphere(0.1)
    pd = oe.distance.PairDistance(a, b, 1e-3, 0.01)
    eta = pd.eta(coal.Transform3s(), coal.Transform3s(np.eye(3), np.array([1.0, 0, 0])))
    assert 0.8 - 1e-5 < eta <= 0.8
    # Within the margin: None.
    assert pd.eta(coal.Transform3s(), coal.Transform3s(np.eye(3), np.array([0.2005, 0, 0]))) is None
    # Primitive bounds are tight (not Pinocchio's 1e-6 early-stop bound).
    far = pd.eta(coal.Transform3s(), coal.Transform3s(np.eye(3), np.array([0.77, 0, 0])))
    assert math.isclose(far, 0.57, rel_tol=1e-5)
