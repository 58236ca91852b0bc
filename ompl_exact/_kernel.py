"""The checker's inner loop interface: configurations in, per-pair distance bounds η out.

Everything the segment and path checkers do with Pinocchio and coal goes through
:class:`PythonKernel`: forward kinematics at a configuration, one collision-traversal query per
(pair, configuration), and static all-pair probes. The bisection logic above it only sees
:class:`Point` objects and floats, so a compiled backend can replace this class (``point``,
``eta``, ``probe``) without touching the algorithm; this Python version stays the readable
reference.

Two routes to the same coal traversal (both give a valid η, see :mod:`ompl_exact.distance`):

* **mesh–mesh pairs** go through ``pin.computeCollision(geometry_model, geometry_data, k)``:
  the placements stay in C++ (no Python transform objects), ≈ 0.2 µs of call overhead.
  Pinocchio forces ``distance_upper_bound = margin + 1e-6``: GJK on a triangle pair may then stop
  at the first separating plane farther than that, whose distance is still a lower bound (coal's
  ``NoCollisionEarlyStopped``); measured, the bounds equal a direct call's.
* **pairs with a primitive** (box, sphere, cylinder, ...) call coal directly with our own request
  (``distance_upper_bound`` = +inf): through Pinocchio GJK would stop at the first separating
  plane, a valid but useless bound (1e-6 m at 0.57 m). They need coal transforms, created lazily
  per (point, body) and shared by all pairs at that point.

The kernel's own GeometryData holds the placements of one point at a time; forward kinematics is
recomputed (≈ 0.5 µs for a 6-DOF arm) when a query needs another point. Cost model (UR5,
measured): one ``coal.Transform3s`` ≈ 1 µs; one pair traversal 1–20 µs.

Threads: everything mutable here (GeometryData, requests, results, coal functors, points) belongs
to this kernel. The one thing shared is the world's Pinocchio ``Data`` (≈ 280 MB for a 180-DOF
world, hence one per world): it is only touched through the world's locked
``_place_into``/``_collide_all``, which leave their result in this kernel's own GeometryData.

Failure atomicity: the kernel records which point its GeometryData holds only once the placements
are complete (an exception in between leaves "no point", never a wrong one). A query whose value
is no bound (NaN, inf, unset; :data:`~ompl_exact.distance.UNBOUNDED`) falls back to coal's exact
distance for that pair; if that is unusable too the kernel raises
:class:`~ompl_exact.errors.CertificationError` rather than return anything.
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin

from .distance import ROUNDING_SLACK, UNBOUNDED, eta_from_bound, make_request
from .errors import CertificationError
from .geometry import is_mesh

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
        # The world's shared Pinocchio data (a 180-DOF model's Data is ~0.5 GB): safe because every
        # use recomputes the kinematics it needs and writes placements into our own GeometryData.
        self._world = world
        pairs = world.pair_indices
        self._requests = [make_request(float(m), break_distance) for m in margins]
        self.margins = [float(r.security_margin) for r in self._requests]
        self._tols = [float(r.gjk_tolerance) for r in self._requests]
        # One GeometryData for placements, mesh–mesh queries and probes; each pair's request
        # carries its margin and the break distance.
        self.geometry_data = world._make_geometry_data()
        for k, req in enumerate(self._requests):
            gd_req = self.geometry_data.collisionRequests[k]
            gd_req.security_margin = req.security_margin
            gd_req.break_distance = req.break_distance
        # Keep references: indexing collisionResults builds a new wrapper each time (~2 µs).
        self._gd_results = [self.geometry_data.collisionResults[k] for k in range(len(pairs))]
        # Probes are pure collision queries: their own data, without the break distance (which
        # would refine every bounding-volume pair closer than it and slow them down).
        self._probe_data = world._make_geometry_data()
        for k, m in enumerate(self.margins):
            self._probe_data.collisionRequests[k].security_margin = m
        self._probe_results = [self._probe_data.collisionResults[k] for k in range(len(pairs))]
        geoms = [go.geometry for go in self.geometry_model.geometryObjects]
        self.pair_bodies = pairs
        # Per pair, one tuple: (via_pinocchio, body_a, body_b, functor, request, result, margin, tol);
        # ``request`` is the request object the query uses (ours, or Pinocchio's for mesh pairs).
        self._pair_data = []
        for k, (i, j) in enumerate(pairs):
            if is_mesh(geoms[i]) and is_mesh(geoms[j]):
                self._pair_data.append((True, i, j, None, self.geometry_data.collisionRequests[k],
                                        self._gd_results[k], self.margins[k], self._tols[k]))
            else:
                self._pair_data.append((False, i, j, coal.ComputeCollision(geoms[i], geoms[j]), self._requests[k],
                                        coal.CollisionResult(), self.margins[k], self._tols[k]))
        self.break_distance = float(break_distance)
        self._break = [self.break_distance] * len(pairs)  # break distance currently set per pair
        # Static bodies never move: their transforms go into every point's template once.
        self._template: list = [None] * len(geoms)
        world._place_into(pin.neutral(self.model), self.geometry_data)
        for g, go in enumerate(self.geometry_model.geometryObjects):
            if go.parentJoint == 0:
                self._template[g] = coal.Transform3s(self.geometry_data.oMg[g])
        # Bound once so a profiling subclass can wrap them.
        self._pin_collide = pin.computeCollision
        self._place_into = world._place_into
        self._collide_all = world._collide_all
        self._fk_point: Point | None = None
        self._geoms = geoms
        self._distance_request = coal.DistanceRequest()
        self._distance_result = coal.DistanceResult()
        self.fk_evaluations = 0
        self.pair_queries = 0
        self.points_created = 0
        self.probes = 0
        self.fallbacks = 0  # queries whose value was no bound (exact distance used instead)

    def point(self, q: np.ndarray) -> Point:
        """A new point at configuration ``q`` (nothing computed yet)."""
        self.points_created += 1
        return Point(q, self._template)

    def _place(self, point: Point) -> None:
        """Make this kernel's GeometryData hold ``point``'s placements."""
        self._fk_point = None  # until the placements are complete (an exception may intervene)
        self._place_into(point.q, self.geometry_data)
        self._fk_point = point
        self.fk_evaluations += 1

    def _transform(self, point: Point, body: int) -> coal.Transform3s:
        if self._fk_point is not point:
            self._place(point)
        tf = coal.Transform3s(self.geometry_data.oMg[body])
        point.tfs[body] = tf
        return tf

    def eta(self, pair: int, point: Point, break_distance: float | None = None) -> float | None:
        """Lower bound η [m] on the distance of ``pair`` at ``point``; ``None`` = within its margin.

        Never returns a value that is no bound: see the module docstring for the fallback.

        ``break_distance`` [m] overrides the traversal's break distance for this query (default:
        the kernel's); any value >= 0 gives a valid bound (see :mod:`ompl_exact.distance`).
        """
        # Hot path (~10^5 calls per second): one tuple lookup for everything about the pair.
        via_pin, a, b, functor, request, res, margin, tol = self._pair_data[pair]
        brk = self.break_distance if break_distance is None else break_distance
        if brk != self._break[pair]:
            request.break_distance = brk
            self._break[pair] = brk
        if via_pin:
            if self._fk_point is not point:
                self._place(point)
            self._pin_collide(self.geometry_model, self.geometry_data, pair)  # clears the result
        else:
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
        eta = eta_from_bound(res.distance_lower_bound, margin, tol)
        if eta is UNBOUNDED:
            return self._exact_fallback(pair, point, margin, tol)
        return eta

    def _exact_fallback(self, pair: int, point: Point, margin: float, tol: float) -> float | None:
        """η from coal's exact distance when the traversal's value was no bound.

        The distance query returns the norm of a point of the Minkowski difference (≥ the true
        distance), so ``d <= margin`` is a real (pseudo-)collision, and otherwise GJK's stopping
        rule gives the same slack as for η (see :mod:`ompl_exact.distance`).
        """
        self.fallbacks += 1
        a, b = self.pair_bodies[pair]
        tfs = point.tfs
        ta = tfs[a] if tfs[a] is not None else self._transform(point, a)
        tb = tfs[b] if tfs[b] is not None else self._transform(point, b)
        d = self._exact_distance(a, b, ta, tb)
        if not -1e12 < d < 1e12:  # NaN too
            name_a, name_b = (self.geometry_model.geometryObjects[i].name for i in (a, b))
            raise CertificationError(
                f"coal returned no usable distance bound for the pair {name_a!r}–{name_b!r} at "
                f"q = {np.array2string(np.asarray(point.q), precision=6)} (collision traversal and "
                f"exact distance both gave {d!r}); nothing can be proven here")
        if d <= margin:
            return None
        return max(0.0, d - tol * (1.0 + d) - ROUNDING_SLACK)

    def _exact_distance(self, a: int, b: int, ta: coal.Transform3s, tb: coal.Transform3s) -> float:
        """coal's exact distance [m] between bodies ``a`` and ``b`` at the given placements."""
        res = self._distance_result
        res.clear()
        coal.distance(self._geoms[a], ta, self._geoms[b], tb, self._distance_request, res)
        return float(res.min_distance)

    def probe(self, point: Point) -> int | None:
        """Static test of all pairs at ``point`` in one C++ call: first pair within its margin, or None.

        Cheaper than η for every pair; used to find "fat" collisions before any bound is computed.
        """
        # Placements go into the probe data; the η data keeps those of the point it holds.
        hit = self._collide_all(point.q, self._probe_data)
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
        ks = range(len(self._pair_data)) if pairs is None else pairs
        return [self.eta(k, point) for k in ks]
