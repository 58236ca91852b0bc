r"""Replay a path certificate without search: the small, separate verifier.

A certificate (:class:`ompl_exact.certify.PathCertificate`) lists for segments ``[q_i, q_{i+1}]``
of a path and every collision pair ``k`` of a world entries ``(k, t_a, t_b, λ, ref_t, ref_len, η_a,
η_b)``. :func:`verify` checks them from the world model alone (its Pinocchio model, collision
geometry model and pair list) with code of its own: it imports nothing of the checker (motion,
distance, certificate, geometry, engines) and never searches — one pass over the entries.

What ``ok`` means: the certificate is about the path it states (and the one passed as ``path=``,
if any) and the world given here, and *every* claim it states was re-derived here — none is
copied into the result:

* **settings**: ``pairs`` is this world's pair list, name for name; ``margins`` and
  ``strict_clearance`` are, for every pair, what ``clearance`` = δ [m] and ``strict`` imply
  (:data:`MARGIN_FLOOR` = 10 µm; not strict: margin ``max(δ, 10 µm)``, s = 0; strict: margin
  ``δ + 10 µm``, s = δ), bit for bit.
* **the world's static parts**: bodies that never move (joint 0) of different owners — a robot's
  base and an obstacle, two robots' bases — are no pair, so no entry covers them; this module's
  own query finds them apart (margin ``_MARGIN``), unless the world disables the pair knowingly.
  A half-space is a box in the world's geometry (:mod:`ompl_exact.halfspace`), the half-space
  itself only within its extent: the world's own reach check must pass
  (:meth:`~ompl_exact.CollisionWorld.check_halfspace_extents`).
* **free** segments (and a witness's free prefix, below): per pair the entries' intervals cover
  ``[0, 1]`` and each entry satisfies

      Λ < η_a + η_b − 2 s_k                                                          (★)

  with ``Λ`` *this module's* bound on the length of the curve any point of either body traces
  relative to the other on ``[t_a, t_b]`` (1 below; a recorded ``λ`` below it is refused as
  inconsistent), and ``η_a``, ``η_b`` numbers this module proved, with its own coal query, to be
  lower bounds on the pair's distance at ``q(t_a)``, ``q(t_b)`` (2 below). Then the pair stays
  more than ``s_k`` apart on the interval: points closer than ``s_k`` at some ``t`` were ≥ ``η_a``
  apart at ``t_a`` and ≥ ``η_b`` at ``t_b``, so they traced together more than
  ``η_a + η_b − 2 s_k > Λ``. Strict (s = δ): every pair more than δ apart all along. Not strict,
  the checker's claim at the configurations it evaluated is checked too: every entry's
  ``η_a, η_b ≥ m_k − ε(m_k)``, so the pair is at least ``m_k − ε(m_k)`` apart at ``q(t_a)`` and
  ``q(t_b)`` (``m_k = max(δ, 10 µm)``; :func:`evaluated_slack`: ``ε(m) = 1e-6 (1 + m) + 1e-9 +
  1e-12`` m, ≈ 1.002 µm at δ = 1 mm). Why that slack: the checker accepts a configuration when
  coal reports the pair farther than its margin m — then every leaf's margin-relative distance
  exceeds coal's threshold (1e-12) and every pruned volume pair's bound is ≥ 0, so ``lb ≥ 0`` and
  ``D = lb + m ≥ m`` — and records ``η = D − τ(1 + D) − 1e-9`` (``ompl_exact/_core/distance.cpp``;
  ``τ`` = coal's default GJK tolerance 1e-6, 1e-9 its rounding slack), increasing in D, so
  ``η ≥ m − τ(1 + m) − 1e-9``; capsule and box-gap bounds settle a pair only above m; 1e-12 m is
  for rounding. A certificate whose checker found no bound somewhere (η = 0) is refused: its
  claim there is not established.
* ``segment_clearance``: one number [m] per proven segment, each at most this module's bound
  ``min (η_a + η_b − Λ) / 2`` over the segment's entries, plus ``1e-12 (1 + max Λ)`` m for the
  rounding of the certifier's λ against Λ (a recorded λ is accepted down to ``Λ − 1e-12 (1 + Λ)``).
* **colliding** certificates: every segment before the witness's verifies as a free one (so the
  witness's segment is the first colliding one); the witness's ``pair`` is a world pair, its
  ``q`` is the path's point at ``t`` of its segment (within 1e-9), ``0 ≤ distance_bound ≤`` the
  pair's margin and coal finds the pair within ``distance_bound`` (+1e-12 m) at ``q(t)``. Its
  ``t_free``: the witness's entries replay like a free segment's on ``[0, t_free]`` (coverage of
  ``[0, t_free]`` instead of ``[0, 1]``) and ``0 ≤ t − t_free ≤``
  :data:`FIRST_COLLISION_TOLERANCE`; with ``t_free = 0`` on the path's first segment the start
  is checked here, pair by pair, to be at least ``m_k − ε(m_k)`` from contact (later segments'
  starts are proven by the segment before). ``t_free = None`` (the segment's start is within a
  margin) requires ``t = 0`` and no entries.

The world fingerprint only names a mismatch early: the proof is the replay against *this* world.

1. Motion bound Λ (paper §3.3). On ``q(t) = q_a + t Δq`` a point ``p`` of a body on joint ``J``
   moves with ``|ṗ| ≤ Σ_{j ∈ chain(J)} w_j |Δq_j|``, ``w_j`` a bound on the distance from ``p`` to the
   axis of revolute ``j`` (1 for prismatic); Λ = (t_b − t_a) · Σ over both bodies. Two bounds for
   ``w_j``, the smaller is used:

   * global ``G_j``, over all configurations within the limits. In joint ``j``'s frame
     ``p − o_j = t_1 + R_1 S_1 (t_2 + R_2 S_2 (… y))`` (joint placements ``(R_i, t_i)``, motions
     ``S_i``, ``y`` the body point) and ``|P⊥_a (x + R S v)| ≤ |P⊥_a x| + |P⊥_{Rᵀa} S v|``. A revolute
     ``S`` about an axis parallel to ``Rᵀa`` keeps ``|P⊥ S v|`` (tracking goes on); a prismatic one
     adds ``|P⊥ u| max|q|``; any other revolute ends it with ``|P⊥ S v| ≤ |v| ≤ Σ|t_i| (+ max|q| of
     prismatic ones) + max|y|``.
   * local ``L_j`` about ``t_r = ref_t`` (a hint, not trusted): for ``|t − t_r| ≤ ℓ`` the distance to
     axis ``j`` is at most its value at ``q(t_r)`` plus the length of ``p``'s curve in ``j``'s frame
     (only joints below ``j`` move ``p`` there): ``e_j(t_r) + ℓ Σ_{i below j} w_i |Δq_i|``, built from
     ``J`` upwards, ``ℓ = max(ref_len, |t_a − t_r|, |t_b − t_r|)`` — a wrong ``ref_len`` cannot make
     it unsound.

   Maxima over a body use a container ``conv(P) ⊕ ball(r)`` (:func:`_container`): distances to a
   point or a line are convex, so their maximum there is ``max over P + r``. A pair measures curves
   in the frame of its bodies' deepest common ancestor joint: joints at and above it move both
   bodies rigidly and are left out (distances do not depend on the frame).
2. Distances η (paper §3.2). One coal collision query per (pair, configuration) with security
   margin ``m = 1e-5`` m and break distance ``η``, no warm start, GJK tolerance ``τ = 1e-11``
   (relative criterion): coal refines every bounding-volume pair closer than the break distance
   and, when it reports no collision, ``lb`` is the minimum over the pruned volume pairs'
   separating-axis bounds and the leaves' GJK distances (each ``r`` with ``d ≥ r − τ(1 + r)``), all
   relative to ``m``; so the distance is ``≥ D − τ(1 + |D|)``, ``D = lb + m``, and η is accepted
   when that, less 1e-12 m for rounding, is ≥ η. A margin above τ turns GJK's "collision with a
   residual |v| < τ" (coal reporting a penetration as free) into a collision. A genuine η lies
   ≥ 1e-9 m under the true distance (the checker's slack), so the query confirms it. ``η ≤ 0``
   claims nothing and is not queried.
3. Coverage: per segment and pair, entries sorted by ``t_a`` start at 0, leave no gap, end at 1.

Assumptions: Pinocchio's kinematics and coal's bounds are as stated; coal's GJK converges within
``_GJK_ITERATIONS`` (its Python bindings do not report it); axes within 1e-12 of parallel are
parallel (rounding of exactly parallel URDF axes); rounding (~1e-15 m) is absorbed by the 1e-12 m
above and by the 1e-12 m to spare with which the checker takes (★).
"""

from __future__ import annotations

import hashlib
import math
import time
import weakref
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from .errors import InvalidArgumentError, InvalidTypeError, OmplExactError, UnsupportedModelError

__all__ = ["verify", "VerifyResult", "world_fingerprint", "evaluated_slack", "LIMIT_SLACK", "MARGIN_FLOOR",
           "FIRST_COLLISION_TOLERANCE"]

#: Configurations may lie this far outside their joint limits [rad | m] (the world's own slack).
LIMIT_SLACK = 1e-9
#: Smallest security margin a certificate's settings imply [m] (the checker's
#: ``ompl_exact.MIN_MARGIN``, stated here again; a test compares them).
MARGIN_FLOOR = 1e-5
#: A witness lies at most this far (segment parameter) past its segment's proven-free prefix (the
#: certifier's first-collision tolerance, stated here again; a test compares them).
FIRST_COLLISION_TOLERANCE = 1e-3
_CHECKER_GJK_TOL = 1e-6  # τ of the checker's η: coal's default GJK tolerance (docstring, "free")
_CHECKER_ROUNDING = 1e-9  # [m] the checker's rounding slack in η
_PARALLEL = 1e-12        # |a × b| below this: axes taken as parallel
_MARGIN = 1e-5           # [m] security margin of our queries (docstring, 2)
_GJK_TOL = 1e-11
_GJK_ITERATIONS = 2000
_ROUND = 1e-12           # [m] rounding allowance
_JOINTS = {"JointModelRX": "RX", "JointModelRY": "RY", "JointModelRZ": "RZ", "JointModelRevoluteUnaligned": "R",
           "JointModelPX": "PX", "JointModelPY": "PY", "JointModelPZ": "PZ", "JointModelPrismaticUnaligned": "P"}


def evaluated_slack(margin: float) -> float:
    """ε(m) [m]: a non-strict certificate's η at an evaluated configuration is at least ``m − ε(m)``
    for a pair of margin ``m`` [m] (module docstring, "free")."""
    return _CHECKER_GJK_TOL * (1.0 + margin) + _CHECKER_ROUNDING + _ROUND


@dataclass(frozen=True)
class VerifyResult:
    """Outcome of :func:`verify`. Every number in it is this module's (re-derived or checked here).

    Attributes:
        ok: every claim of the certificate verified (module docstring).
        free: the certificate's claim (True: the path is free).
        reason: why the first failing check failed (``None`` when ok); segment, pair, interval:
            where (segment index, body names, ``(t_a, t_b)``).
        segments, entries, distance_queries: work done.
        clearance_bound: ok and free: lower bound [m] on every pair's distance along the path
            from this module's Λ, ``min (η_a + η_b − Λ) / 2``.
        segment_clearance: ok: per proven segment, that bound on the segment [m].
        clearance, strict: ok: the settings the certificate was checked against (δ [m]).
        witness_segment, witness_t, witness_pair, witness_distance_bound, t_free: ok and colliding:
            the checked witness — pair ``witness_pair`` within ``witness_distance_bound`` [m] at
            ``t`` of segment ``witness_segment``, ``[0, t_free]`` of it proven free (``None``:
            its start is the witness).
        seconds: wall time [s].
    """

    ok: bool
    free: bool
    reason: str | None = None
    segment: int | None = None
    pair: tuple[str, str] | None = None
    interval: tuple[float, float] | None = None
    segments: int = 0
    entries: int = 0
    distance_queries: int = 0
    clearance_bound: float | None = None
    segment_clearance: tuple[float, ...] = ()
    clearance: float | None = None
    strict: bool | None = None
    witness_segment: int | None = None
    witness_t: float | None = None
    witness_pair: tuple[str, str] | None = None
    witness_distance_bound: float | None = None
    t_free: float | None = None
    seconds: float = 0.0

    def __bool__(self) -> bool:
        return self.ok


def _container(g):
    """``(P, r)``: the geometry lies in ``conv(P) ⊕ ball(r)`` (its frame; coal inflates primitives
    by their swept-sphere radius)."""
    swept = float(g.getSweptSphereRadius()) if hasattr(g, "getSweptSphereRadius") else 0.0
    box = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    if isinstance(g, coal.BVHModelBase):
        return np.array(g.vertices(), dtype=float).reshape(-1, 3), 0.0
    if isinstance(g, coal.Box):
        return box * np.asarray(g.halfSide, float), swept
    if isinstance(g, coal.Sphere):
        return np.zeros((1, 3)), float(g.radius) + swept
    if isinstance(g, (coal.Capsule, coal.Cylinder, coal.Cone)):  # ⊆ axis segment ⊕ radius
        return np.array([[0, 0, -g.halfLength], [0, 0, g.halfLength]], float), float(g.radius) + swept
    if isinstance(g, coal.Ellipsoid):  # ⊆ its box
        return box * np.asarray(g.radii, float), swept
    if isinstance(g, coal.TriangleP):
        return np.array([g.a, g.b, g.c], float), swept
    if isinstance(g, coal.ConvexBase):
        return np.array([np.asarray(p) for p in g.points()], float).reshape(-1, 3), swept
    raise InvalidTypeError(f"verify: no container for a {type(g).__name__}; supported: meshes, Box, Sphere, "
                           "Capsule, Cylinder, Cone, Ellipsoid, TriangleP, ConvexBase")


def _perp(a, v):
    """|P⊥_a v| for a unit axis ``a`` and vectors ``v`` (..., 3)."""
    return np.sqrt(np.maximum(np.sum(v * v, axis=-1) - (v @ a) ** 2, 0.0))


def _sha(*parts) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(np.ascontiguousarray(p, dtype=float).tobytes() if isinstance(p, np.ndarray) else repr(p).encode())
    return h.hexdigest()[:32]


_CACHE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()  # world -> (revision, parts)
_MOTION: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()  # world -> (revision, _Motion)


def world_fingerprint(world, margins=(), strict_clearance=()) -> dict:
    """Digests of what a certificate is about: ``model`` (joints, tree, placements, limits),
    ``bodies`` ({name: digest of joint, placement, geometry type, container, triangle count}),
    ``pairs``, ``settings`` (per-pair margins and strict clearances [m]), ``digest`` of them all.
    It names a mismatch; it proves nothing (the replay against the given world does)."""
    cached = _CACHE.get(world)
    if cached is None or cached[0] != world.revision:
        model, gm = world.model, world.collision_model
        joints = [(model.names[j], model.joints[j].shortname(), int(model.parents[j]), model.joints[j].idx_q,
                   np.asarray(model.jointPlacements[j].homogeneous), model.lowerPositionLimit[model.joints[j].idx_q],
                   model.upperPositionLimit[model.joints[j].idx_q]) for j in range(1, model.njoints)]
        bodies = {go.name: _sha(int(go.parentJoint), np.asarray(go.placement.homogeneous), type(go.geometry).__name__,
                                getattr(go.geometry, "num_tris", 0), *_container(go.geometry))
                  for go in gm.geometryObjects}
        cached = (world.revision, {"model": _sha(*[_sha(*j) for j in joints]), "bodies": bodies,
                                   "pairs": _sha(tuple(world.pairs))})
        _CACHE[world] = cached
    parts = dict(cached[1])
    parts["settings"] = _sha(tuple(float(m) for m in margins), tuple(float(s) for s in strict_clearance))
    parts["digest"] = _sha(parts["model"], sorted(parts["bodies"].items()), parts["pairs"], parts["settings"])
    return parts


def _world_mismatch(claimed, actual) -> str | None:
    """Which part of the fingerprint differs (``None``: none). Every part is compared, not only
    the digest: each is a statement of the certificate."""
    claimed = claimed if isinstance(claimed, dict) else {}
    if claimed == actual:
        return None
    theirs, mine = claimed.get("bodies") if isinstance(claimed.get("bodies"), dict) else {}, actual["bodies"]
    for names, what in ((set(theirs) - set(mine), "missing from this world"),
                        (set(mine) - set(theirs), "not in the certificate's world"),
                        ({n for n in mine if n in theirs and mine[n] != theirs[n]}, "different (geometry, placement)")):
        if names:
            return f"different world: bodies {sorted(names)} are {what}"
    what = [w for k, w in (("model", "kinematic model"), ("pairs", "pair list"), ("settings", "margins / strict "
            "clearances"), ("digest", "digest")) if claimed.get(k) != actual[k]]
    extra = sorted(set(claimed) - set(actual))
    return f"different world: the {what[0] if what else f'fingerprint (unknown parts {extra})'} differs"


class _Motion:
    """1. Per body: container in its joint's frame, chain (root → joint), global weights ``G``."""

    def __init__(self, world):
        model, self.model = world.model, world.model
        self.kind, self.axis, self.qmax = {}, {}, {}
        for j in range(1, model.njoints):
            jm = model.joints[j]
            code = _JOINTS.get(jm.shortname())
            if code is None:
                raise UnsupportedModelError(f"verify: joint {model.names[j]!r} is a {jm.shortname()}; supported: "
                                            f"{', '.join(sorted(_JOINTS))}")
            a = np.asarray(jm.extract().axis, float) if len(code) == 1 else np.eye(3)["XYZ".index(code[1])]
            self.kind[j], self.axis[j] = code[0], a / np.linalg.norm(a)
            i = jm.idx_q
            self.qmax[j] = max(abs(model.lowerPositionLimit[i]), abs(model.upperPositionLimit[i])) + LIMIT_SLACK
        self.bodies = []
        for go in world.collision_model.geometryObjects:
            P, r = _container(go.geometry)
            chain, j = [], int(go.parentJoint)
            while j != 0:
                chain.insert(0, j)
                j = int(model.parents[j])
            PJ = P @ np.asarray(go.placement.rotation).T + np.asarray(go.placement.translation)
            G = [1.0 if self.kind[c] == "P" else self._reach(chain, pos, PJ, r) for pos, c in enumerate(chain)]
            self.bodies.append((P, r, chain, G, [model.joints[c].idx_v for c in chain]))
        self.A = np.array([np.zeros(3)] + [self.axis[j] for j in range(1, model.njoints)])
        self.below = []  # per pair: chain positions of each body strictly below the common ancestor
        for a, b in world.pair_indices:
            ca, cb = self.bodies[a][2], self.bodies[b][2]
            n = 0
            while n < min(len(ca), len(cb)) and ca[n] == cb[n]:
                n += 1
            self.below.append((range(n, len(ca)), range(n, len(cb))))

    def _reach(self, chain, pos, PJ, r) -> float:
        """``G``: distance from the axis of revolute ``chain[pos]`` to the body, any configuration."""
        b, total = self.axis[chain[pos]], 0.0
        for i in range(pos + 1, len(chain)):
            M = self.model.jointPlacements[chain[i]]
            total += float(_perp(b, np.asarray(M.translation)))
            b, u = np.asarray(M.rotation).T @ b, self.axis[chain[i]]
            if self.kind[chain[i]] == "P":
                total += float(_perp(b, u)) * self.qmax[chain[i]]
            elif np.linalg.norm(np.cross(b, u)) >= _PARALLEL:  # tracking ends: |P⊥ S v| ≤ |v|
                rest = sum(np.linalg.norm(np.asarray(self.model.jointPlacements[c].translation))
                           + (self.qmax[c] if self.kind[c] == "P" else 0.0) for c in chain[i + 1:])
                return total + rest + float(np.max(np.linalg.norm(PJ, axis=1))) + r
        return total + float(np.max(_perp(b, PJ))) + r

    def axis_distances(self, g, placed) -> np.ndarray:
        """``e``: per chain joint of body ``g``, the max distance from its axis to the body at a
        configuration (``placed``: its joint and body placements). ``|x − o|² − ((x − o)·u)²`` is
        expanded into products; +1e-12 m² absorbs their rounding (coordinates below ~20 m)."""
        P, r, chain, _, _ = self.bodies[g]
        (JR, Jt), (BR, Bt) = placed[0], placed[1]
        X = P @ BR[g].T + Bt[g]                                                 # points, world frame
        O, U = Jt[chain], np.matmul(JR[chain], self.A[chain][:, :, None])[:, :, 0]  # noqa: E741 (joints' origins, axes)
        sq = (np.sum(X * X, axis=1)[None, :] - 2.0 * (O @ X.T) + np.sum(O * O, axis=1)[:, None]
              - (U @ X.T - np.sum(O * U, axis=1)[:, None]) ** 2)
        return np.sqrt(np.maximum(sq.max(axis=1), 0.0) + 1e-12) + r

    def bound(self, k, pair, dq, ta, tb, e=None, ell=1.0) -> float:
        """Λ of pair ``k`` on ``[ta, tb]``: global, or local with axis distances ``e`` (per body)."""
        total = 0.0
        for side, g in enumerate(pair):
            _, _, chain, G, dofs = self.bodies[g]
            acc = 0.0  # in the local bound: ℓ·Σ w_i|Δq_i| over the joints below the current one
            for pos in reversed(self.below[k][side]):
                w = G[pos] if e is None or self.kind[chain[pos]] == "P" else min(G[pos], e[side][pos] + acc)
                acc += w * ell * dq[dofs[pos]]
            total += acc / ell
        return total * (tb - ta)


class _Segment:
    """Placements along one segment by ``t`` (kinematics once per ``t``), and 2. the coal queries."""

    def __init__(self, world, qa, qb, tools):
        self.world, self.qa, self.dq, self.tools, self.placed, self.e = world, qa, qb - qa, tools, {}, {}
        self.dq_abs = np.abs(self.dq)

    def at(self, t, q=None):
        """``((joint rotations, origins), (body rotations, origins), body transforms)`` at ``q(t)``."""
        if q is not None or t not in self.placed:
            model, gm, data, gdata = self.tools[:4]
            pin.forwardKinematics(model, data, self.qa + t * self.dq if q is None else q)
            pin.updateGeometryPlacements(model, data, gm, gdata)
            placed = tuple((np.array([M.rotation for M in Ms]), np.array([M.translation for M in Ms]))
                           for Ms in (data.oMi, gdata.oMg)) + ([coal.Transform3s(M) for M in gdata.oMg],)
            if q is not None:
                return placed
            self.placed[t] = placed
        return self.placed[t]

    def query(self, k, placed, margin, break_distance):
        """coal's collision query of pair ``k``: ``(in collision, lb)``."""
        geoms, request, result, functors, counter = self.tools[4:]
        a, b = self.world.pair_indices[k]
        fn = functors.get(k) or functors.setdefault(k, coal.ComputeCollision(geoms[a], geoms[b]))
        request.security_margin, request.break_distance = margin, break_distance
        result.clear()  # a stale contact would make the query return at once
        fn(placed[2][a], placed[2][b], request, result)
        counter[0] += 1
        return result.isCollision(), float(result.distance_lower_bound)

    def at_least(self, k, t, eta) -> bool:
        """The pair's distance at ``q(t)`` is ≥ ``eta`` [m] (docstring, 2)."""
        if eta <= 0.0:
            return True
        hit, lb = self.query(k, self.at(t), _MARGIN, eta)
        D = lb + _MARGIN
        return not hit and D - _GJK_TOL * (1.0 + abs(D)) - _ROUND >= eta


def _tools(world):
    model, gm = world.model, world.collision_model
    req = coal.CollisionRequest()
    req.gjk_tolerance, req.gjk_max_iterations = _GJK_TOL, _GJK_ITERATIONS
    req.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
    req.gjk_variant, req.gjk_convergence_criterion = coal.GJKVariant.DefaultGJK, coal.GJKConvergenceCriterion.Default
    req.gjk_convergence_criterion_type = coal.GJKConvergenceCriterionType.Relative
    req.enable_contact, req.num_max_contacts = False, 1
    return (model, gm, model.createData(), pin.GeometryData(gm), [go.geometry for go in gm.geometryObjects], req,
            coal.CollisionResult(), {}, [0])


def _static_contact(world, tools) -> str | None:
    """The world's static parts of different owners (a robot's base and an obstacle, two robots'
    bases) are no pair, so no entry covers them: they must be apart, checked here with this
    module's own query (margin ``_MARGIN``), unless the user disabled the pair. (Two obstacles in
    contact change nothing: neither moves nor is a robot.)"""
    geoms, request, result, _, counter = tools[4:]
    disabled = {frozenset(p) for p in world.disabled_pairs}
    static = [b for b in world.bodies if b.joint == 0]
    gos = world.collision_model.geometryObjects
    for i, a in enumerate(static):
        for b in static[i + 1:]:
            if a.owner == b.owner or frozenset((a.name, b.name)) in disabled:
                continue
            request.security_margin, request.break_distance = _MARGIN, 0.0
            result.clear()
            coal.collide(geoms[a.index], coal.Transform3s(gos[a.index].placement), geoms[b.index],
                         coal.Transform3s(gos[b.index].placement), request, result)
            counter[0] += 1
            if result.isCollision():
                return (f"the world's static bodies {a.name!r} and {b.name!r} are in contact: they never move, no "
                        "entry covers them, and every configuration collides")
    return None


def _halfspace_extent(world) -> str | None:
    """A half-space is a box in the world's geometry (ompl_exact.halfspace): the replay against
    the box is one against the half-space only while no body can reach past the box's extent."""
    try:
        world.check_halfspace_extents()
    except OmplExactError as exc:
        return f"a half-space's stand-in box is not the half-space everywhere the bodies reach: {exc}"
    return None


def verify(world, certificate, *, path=None, progress=None) -> VerifyResult:
    """Check every claim of ``certificate`` against ``world`` (module docstring); the first failing
    check is reported, never raised.

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        certificate: a :class:`~ompl_exact.PathCertificate`.
        path: optional (n, nq) configurations [rad | m]: the certificate must be of this path, bit
            for bit, else it is refused.
        progress: called as ``progress(done, total)`` after every segment.

    Raises:
        InvalidTypeError: ``certificate`` is not a certificate.
        InvalidArgumentError: ``path`` is not an array of configurations.
    """
    c, t0 = certificate, time.perf_counter()
    missing = [a for a in ("free", "path", "pairs", "clearance", "strict", "margins", "strict_clearance", "entries",
                           "segment_clearance", "witness", "fingerprint") if not hasattr(c, a)]
    if missing:
        raise InvalidTypeError(f"verify needs a PathCertificate, got {type(c).__name__} (no {', '.join(missing)})")
    given = None
    if path is not None:
        try:
            given = np.array([np.asarray(q, dtype=float) for q in path], dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidArgumentError(f"path must be a list of configurations of equal length (numbers), got "
                                       f"{type(path).__name__} ({exc})") from None
    tools, counts, own = _tools(world), {"segments": 0, "entries": 0}, []

    def result(ok, reason=None, segment=None, pair=None, interval=None, **claims):
        return VerifyResult(ok, bool(c.free), reason, segment, pair, interval, seconds=time.perf_counter() - t0,
                            distance_queries=tools[-1][0], **counts, **claims)

    names, model, n_pairs = world.pairs, world.model, len(world.pairs)
    try:
        Q = np.asarray(c.path, float)
        why = _world_mismatch(c.fingerprint, world_fingerprint(world, c.margins, c.strict_clearance))
        margins, s = np.asarray(c.margins, float), np.asarray(c.strict_clearance, float)
        pairs = [tuple(p) for p in c.pairs]
    except (TypeError, ValueError) as exc:
        return result(False, f"the certificate is malformed ({exc})")
    if given is not None and not (given.shape == Q.shape and np.array_equal(given, Q)):
        return result(False, f"the certificate is for another path (shape {Q.shape}"
                      + (", different values)" if given.shape == Q.shape else f"; the path given: {given.shape})"))
    if why:
        return result(False, why)
    why = _settings_mismatch(pairs, names, c.clearance, c.strict, margins, s) or _static_contact(world, tools) \
        or _halfspace_extent(world)
    if why:
        return result(False, why)
    delta, strict = float(c.clearance), bool(c.strict)
    lo, hi = np.asarray(model.lowerPositionLimit) - LIMIT_SLACK, np.asarray(model.upperPositionLimit) + LIMIT_SLACK
    if Q.ndim != 2 or Q.shape[1] != model.nq or len(Q) < 2:
        return result(False, f"path must be (n >= 2, {model.nq}) configurations, got shape {Q.shape}")
    bad = np.argwhere(~((Q >= lo) & (Q <= hi)))  # NaN too
    if len(bad):
        i, j = bad[0]
        return result(False, f"path[{i}][{j}] = {Q[i, j]!r} is outside its limits [{lo[j]!r}, {hi[j]!r}]", int(i))
    if not isinstance(c.free, (bool, np.bool_)):
        return result(False, f"free must be true or false, got {c.free!r}")
    w = c.witness
    n_proven = len(Q) - 1 if c.free else getattr(w, "segment", None)
    if c.free and w is not None:
        return result(False, "a free certificate has no witness")
    if not c.free and not (isinstance(n_proven, int) and not isinstance(n_proven, bool)
                           and 0 <= n_proven < len(Q) - 1):
        return result(False, f"the witness segment {n_proven!r} is not a segment of the path")
    n_entries = len(c.entries) if isinstance(c.entries, (list, tuple)) else None
    if n_entries != n_proven:
        return result(False, f"{n_entries} segments of entries; the certificate's claim needs {n_proven}")
    try:
        claimed = np.asarray(c.segment_clearance, float)
    except (TypeError, ValueError) as exc:
        return result(False, f"segment_clearance is malformed ({exc})")
    if claimed.shape != (n_proven,):
        return result(False, f"segment_clearance must be one number per proven segment ({n_proven}), got "
                      f"shape {claimed.shape}")
    s2 = (2.0 * s).tolist()
    # Not strict: the checker's claim at every configuration it evaluated (module docstring).
    floor = [-math.inf if strict else m - evaluated_slack(m) for m in margins.tolist()]
    motion = _MOTION.get(world, (None, None))
    if motion[0] != world.revision:
        _MOTION[world] = motion = (world.revision, _Motion(world))
    motion = motion[1]

    def replay(seg, rows, upto):
        """Entries of one segment covering ``[0, upto]`` for every pair: ``(failure, bound, Λ_max)``,
        failure ``(reason, pair index, interval)`` or ``None``; bound = min (η_a + η_b − Λ)/2."""
        try:
            rows = np.asarray(rows, float).reshape(-1, 8)
        except (TypeError, ValueError):
            return ("entries must be rows of 8 numbers", None, None), None, None
        if not np.isfinite(rows).all() or not np.isin(rows[:, 0], np.arange(n_pairs)).all():
            return (f"entries must be finite and name pairs 0..{n_pairs - 1}", None, None), None, None
        rows = rows[np.lexsort((rows[:, 1], rows[:, 0]))]
        starts, proven, bound, lmax = np.searchsorted(rows[:, 0], np.arange(n_pairs + 1)), set(), math.inf, 0.0
        for k, pair in enumerate(world.pair_indices):
            end = 0.0
            for _, ta, tb, lam, rt, rl, ea, eb in rows[starts[k]:starts[k + 1]].tolist():
                counts["entries"] += 1
                iv, why = (ta, tb), None
                if not 0.0 <= ta < tb <= 1.0:
                    why = f"interval [{ta!r}, {tb!r}] is empty or not within [0, 1]"
                elif ta > end:
                    iv, why = (end, ta), f"[{end!r}, {ta!r}] is covered by no entry"
                else:
                    L = motion.bound(k, pair, seg.dq_abs, ta, tb)
                    if 0.0 <= rt <= 1.0 and L > 0.0:  # the local bound about q(ref_t)
                        e = [seg.e[rt, g] if (rt, g) in seg.e else seg.e.setdefault(
                            (rt, g), motion.axis_distances(g, seg.at(rt))) for g in pair]
                        L = min(L, motion.bound(k, pair, seg.dq_abs, ta, tb, e, max(rl, abs(ta - rt), abs(tb - rt))))
                    if lam < L - _ROUND * (1.0 + L):
                        why = f"recorded λ = {lam!r} m is below the verifier's motion bound {L!r} m"
                    elif not L < ea + eb - s2[k]:
                        why = f"(★) fails: λ = {L!r} m is not below η_a + η_b − 2s = {ea + eb - s2[k]!r} m"
                    elif not min(ea, eb) >= floor[k]:
                        why = (f"η = {min(ea, eb)!r} m is below the margin less the slack, {floor[k]!r} m: the "
                               f"non-strict claim (every evaluated configuration at least that far from contact) "
                               f"fails there")
                    for t, eta in ((ta, ea), (tb, eb)):
                        if why is None and (k, t, eta) not in proven:  # neighbours share an end
                            if not seg.at_least(k, t, eta):
                                why = f"η = {eta!r} m at t = {t!r} is not a lower bound: coal finds the pair closer"
                            proven.add((k, t, eta))
                    lmax = max(lmax, float(L))
                if why is not None:
                    return (why, k, iv), None, None
                end, bound = max(end, tb), min(bound, float(0.5 * (ea + eb - L)))
            if end < upto:
                return (f"[{end!r}, {upto!r}] is covered by no entry", k, (end, upto)), None, None
        return None, bound, lmax

    for i, rows in enumerate(c.entries):
        seg = _Segment(world, Q[i], Q[i + 1], tools)
        fail, bound, lmax = replay(seg, rows, 1.0)
        if fail is not None:
            return result(False, fail[0], i, None if fail[1] is None else names[fail[1]], fail[2])
        if not claimed[i] <= bound + _ROUND * (1.0 + lmax):
            return result(False, f"segment_clearance {float(claimed[i])!r} m is above this verifier's bound "
                          f"{bound!r} m for the segment", i)
        own.append(bound)
        counts["segments"] = i + 1
        if progress is not None:
            progress(i + 1, len(c.entries))
    settings = {"clearance": delta, "strict": strict, "segment_clearance": tuple(own)}
    if c.free:
        low = min(own, default=math.inf)
        return result(True, clearance_bound=low if math.isfinite(low) else None, **settings)
    # The witness: a (pseudo-)collision at the point of the path it names, past a proven-free prefix.
    i = n_proven
    try:
        k, q, t = names.index(tuple(w.pair)), np.asarray(w.q, float), float(w.t)
        bound, t_free = float(w.distance_bound), None if w.t_free is None else float(w.t_free)
        rows = np.asarray(getattr(w, "entries", ()), float).reshape(-1, 8)
    except (ValueError, TypeError, AttributeError) as exc:
        return result(False, f"the witness is malformed ({exc})", i)
    seg = _Segment(world, Q[i], Q[i + 1], tools)
    on_segment = q.shape == (model.nq,) and 0.0 <= t <= 1.0 and np.allclose(q, seg.qa + t * seg.dq, 0, 1e-9)
    if not on_segment:
        return result(False, f"the witness q is not the point t = {t!r} of its segment", i, names[k])
    if not (math.isfinite(bound) and 0.0 <= bound <= margins[k]):
        return result(False, f"the witness's distance_bound {bound!r} m is not in [0, the pair's margin "
                      f"{float(margins[k])!r} m]", i, names[k])
    if not seg.query(k, seg.at(t), bound + _ROUND, 0.0)[0]:
        return result(False, f"the witness is no collision: coal finds the pair farther than {bound!r} m",
                      i, names[k], (t, t))
    if t_free is None:
        if t != 0.0 or len(rows):
            return result(False, "a witness without a proven-free prefix (t_free null) must be its segment's start "
                          f"(t = 0) and carry no entries; got t = {t!r}, {len(rows)} entries", i, names[k])
    else:
        if not (0.0 <= t_free <= t and t - t_free <= FIRST_COLLISION_TOLERANCE):
            return result(False, f"t_free = {t_free!r} must satisfy 0 <= t_free <= t = {t!r} <= t_free + "
                          f"{FIRST_COLLISION_TOLERANCE!r}", i, names[k])
        fail, _, _ = replay(seg, rows, t_free)
        if fail is not None:
            return result(False, "the witness's free prefix: " + fail[0], i,
                          None if fail[1] is None else names[fail[1]], fail[2])
        if t_free == 0.0 and i == 0:  # [0, 0]: the path's start, proven by no earlier segment
            start = margins - np.array([evaluated_slack(m) for m in margins])
            for kk in range(n_pairs):
                if not seg.at_least(kk, 0.0, start[kk]):
                    return result(False, f"t_free = 0 claims the path's start free, but coal does not find the pair "
                                  f"{float(start[kk])!r} m apart there", i, names[kk], (0.0, 0.0))
    return result(True, witness_segment=i, witness_t=t, witness_pair=names[k], witness_distance_bound=bound,
                  t_free=t_free, **settings)


def _settings_mismatch(pairs, names, clearance, strict, margins, s) -> str | None:
    """Why the certificate's pair list and per-pair settings are not what its ``clearance`` and
    ``strict`` imply on this world (``None``: they are)."""
    if pairs != list(names):
        k = next((k for k, (a, b) in enumerate(zip(pairs, names)) if a != b), min(len(pairs), len(names)))
        return (f"pairs differ from this world's: {len(pairs)} pairs, this world has {len(names)}" if k == min(
            len(pairs), len(names)) else f"pairs differ from this world's: pair {k} is {pairs[k]!r}, here {names[k]!r}")
    if not isinstance(strict, (bool, np.bool_)):
        return f"strict must be true or false, got {strict!r}"
    if isinstance(clearance, (bool, np.bool_)) or not isinstance(clearance, (int, float, np.floating)) or not (
            math.isfinite(clearance) and clearance >= 0.0):
        return f"clearance must be a finite number >= 0 [m], got {clearance!r}"
    d = float(clearance)
    m, sk = (d + MARGIN_FLOOR, d) if strict else (max(d, MARGIN_FLOOR), 0.0)
    rule = "δ + 10 µm" if strict else "max(δ, 10 µm)"
    for what, have, want, how in (("margins", margins, m, rule), ("strict_clearance", s, sk, "δ" if strict else "0")):
        if have.shape != (len(names),):
            return f"{what} must be {len(names)} numbers (one per pair), got shape {have.shape}"
        off = np.flatnonzero(have != want)
        if len(off):
            k = int(off[0])
            return (f"{what} must be what clearance = {d!r} m, strict = {bool(strict)} imply for every pair: {how} = "
                    f"{want!r} m; pair {k} {names[k]} has {float(have[k])!r}")
    return None
