"""The checker's inner loop interface: configurations in, per-pair distance bounds η out.

Everything the segment and path checkers do with Pinocchio and coal goes through
:class:`PythonKernel`: forward kinematics at a configuration, conversion of body placements to
coal transforms, and one collision-traversal query per (pair, configuration). The bisection
logic above it only sees :class:`Point` objects and floats, so a compiled backend can replace
this class (same three methods) without touching the algorithm; this Python version stays the
readable reference.

Cost model (UR5, measured): forward kinematics + geometry placements ≈ 0.5 µs; one
``coal.Transform3s`` from a placement ≈ 1 µs; one pair query 2–20 µs. Transforms are created
lazily per (point, body) and shared by all pairs at that point; obstacles' transforms are
computed once. When the Pinocchio data currently holds another point, FK is recomputed (cheap)
rather than storing all placements of every point.
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin

from .distance import make_request

__all__ = ["Point", "PythonKernel"]


class Point:
    """A configuration on a segment with its lazily filled coal transforms (one per body)."""

    __slots__ = ("q", "tfs")

    def __init__(self, q: np.ndarray, template: list):
        self.q = q
        self.tfs = template.copy()


class PythonKernel:
    """η queries for a world's collision pairs (see module docstring).

    Args:
        world: the :class:`~ompl_exact.world.CollisionWorld` (its current snapshot is used).
        margins: security margin per pair in [m] (already floored at MIN_MARGIN by the caller).
        break_distance: coal traversal break distance in [m].
    """

    def __init__(self, world, margins: np.ndarray, break_distance: float):
        self.model = world.model
        self.geometry_model = world.collision_model
        self.data = self.model.createData()
        # One GeometryData for placements and for probes; its per-pair requests carry each
        # pair's margin (probes) and are never used for η (coal is called directly, below).
        self.geometry_data = world._make_geometry_data()
        geoms = [go.geometry for go in self.geometry_model.geometryObjects]
        pairs = world.pair_indices
        self.pair_bodies = pairs
        self._pa = [i for i, _ in pairs]
        self._pb = [j for _, j in pairs]
        self._functors = [coal.ComputeCollision(geoms[i], geoms[j]) for i, j in pairs]
        self._requests = [make_request(float(m), break_distance) for m in margins]
        self._results = [coal.CollisionResult() for _ in pairs]
        self.margins = [float(r.security_margin) for r in self._requests]
        self._tols = [float(r.gjk_tolerance) for r in self._requests]
        self._pair_data = [
            (self._pa[k], self._pb[k], self._functors[k], self._requests[k], self._results[k],
             self.margins[k], self._tols[k]) for k in range(len(pairs))
        ]
        # Static bodies never move: their transforms go into every point's template once.
        self._template: list = [None] * len(geoms)
        pin.forwardKinematics(self.model, self.data, pin.neutral(self.model))
        pin.updateGeometryPlacements(self.model, self.data, self.geometry_model, self.geometry_data)
        for g, go in enumerate(self.geometry_model.geometryObjects):
            if go.parentJoint == 0:
                self._template[g] = coal.Transform3s(self.geometry_data.oMg[g])
        self._fk_point: Point | None = None
        self.fk_evaluations = 0
        self.pair_queries = 0
        self.points_created = 0
        self.probes = 0
        for k, m in enumerate(self.margins):
            self.geometry_data.collisionRequests[k].security_margin = m
        # Keep references: indexing collisionResults builds a new wrapper each time (~2 µs).
        self._probe_results = [self.geometry_data.collisionResults[k] for k in range(len(pairs))]

    def point(self, q: np.ndarray) -> Point:
        """A new point at configuration ``q`` (nothing computed yet)."""
        self.points_created += 1
        return Point(q, self._template)

    def _transform(self, point: Point, body: int) -> coal.Transform3s:
        if self._fk_point is not point:
            pin.forwardKinematics(self.model, self.data, point.q)
            pin.updateGeometryPlacements(self.model, self.data, self.geometry_model, self.geometry_data)
            self._fk_point = point
            self.fk_evaluations += 1
        tf = coal.Transform3s(self.geometry_data.oMg[body])
        point.tfs[body] = tf
        return tf

    def eta(self, pair: int, point: Point) -> float | None:
        """Lower bound η [m] on the distance of ``pair`` at ``point``; ``None`` = within its margin."""
        # Hot path (called ~10^5 times per second): one tuple lookup for everything about the pair.
        a, b, functor, request, res, margin, tol = self._pair_data[pair]
        tfs = point.tfs
        ta = tfs[a]
        if ta is None:
            ta = self._transform(point, a)
        tb = tfs[b]
        if tb is None:
            tb = self._transform(point, b)
        res.clear()  # a stale contact would make the query return at once
        functor(ta, tb, request, res)
        self.pair_queries += 1
        if res.isCollision():
            return None
        d = res.distance_lower_bound + margin
        if not d < 1e12:  # NaN, or a bound coal never set: refuse rather than certify
            raise RuntimeError(f"coal returned an unusable distance bound {res.distance_lower_bound!r} "
                               f"for pair {pair}")
        return d - tol * (1.0 + math.fabs(d))

    def probe(self, point: Point) -> int | None:
        """Static test of all pairs at ``point`` in one C++ call: first pair within its margin, or None.

        Cheaper than η for every pair; used to find "fat" collisions before any bound is computed.
        """
        # computeCollisions runs forward kinematics and the placements into our GeometryData,
        # so the point's transforms can be taken from it afterwards without another FK.
        hit = pin.computeCollisions(self.model, self.data, self.geometry_model, self.geometry_data, point.q, True)
        self._fk_point = point
        self.fk_evaluations += 1
        self.probes += 1
        if not hit:
            return None
        for k, res in enumerate(self._probe_results):
            if res.isCollision():
                return k
        return None  # unreachable: Pinocchio reported a collision, one result holds it

    def etas(self, point: Point, pairs: range | list[int] | None = None) -> list[float | None]:
        """η of several pairs at one point (all pairs by default)."""
        ks = range(len(self._functors)) if pairs is None else pairs
        return [self.eta(k, point) for k in ks]
