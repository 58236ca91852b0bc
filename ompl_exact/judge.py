"""An independent judge of segments and paths: contact or not, without the certificate.

The test-suite's oracle and every "really collision-free" / "in contact" figure in README and
``results/`` come from here, never from the checker that produced or certified a verdict. The
judge shares with the checker only the world's Pinocchio/coal objects; everything else is its own:

* pair set: the world's pairs, or — for tests that must catch a pair the world drops — its own:
  every pair of bodies on different joints, and of static bodies of different owners (an obstacle
  and a robot's base link: they never move apart, so a contact there is one at every configuration),
  minus an explicit list of excluded name pairs;
* motion bound: the crude one of the paper's §2 joint by joint, ``|ṗ| ≤ Σ_k R_{b,k} |Δq_k|`` over
  the joints ``k`` of the body's chain, with ``R_{b,k}`` the distance from joint ``k``'s origin to
  the body bounded by the joint offsets below ``k`` plus the body's coal bounding sphere
  (prismatic travel added; 1 for a prismatic ``k``) — no axis projections, no hull points, no
  pair masks;
* distances: coal's exact ``distance`` query per pair (not the collision traversal, no margin);
  a point-cloud obstacle (:meth:`~ompl_exact.CollisionWorld.add_point_cloud`) is judged by its
  *points* (``clouds="points"``, each a tetrahedron of edge 1 µm around it,
  :func:`~ompl_exact.pointcloud.point_markers`), not by the voxels the checker certifies
  against — or, with ``clouds="voxels"``, by the world's voxel mesh (a collision verdict against a
  cloud is a contact with its voxels, which is what a witness is then checked against);
* sampling: per pair, conservative advancement — from ``t`` step by ``max(d(t), spacing) / rate``
  where ``rate`` bounds how fast the pair's distance can change. Where ``d >= spacing`` no contact
  can hide between samples; closer, the samples are spaced so that no point of either body moves
  more than ``spacing`` between them.

So the judge can miss only a graze shallower than ``spacing`` between two dense samples: it is a
falsifier for "free" verdicts, as dense sampling is. Choose ``spacing`` below the thinnest
obstacle (a quarter of it, say): a missed contact would have to cut through less than that.
A judgement of *contact* means some sample had exact distance ``<= contact`` (default 0); the
smallest distance seen is reported too, which answers "closer than δ" — a different claim.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from .errors import InvalidArgumentError
from .pointcloud import point_markers

__all__ = ["Judge", "Judgement", "CLOUD_MODES"]

#: What a point-cloud obstacle is judged by: its points, or the checker's voxel mesh.
CLOUD_MODES = ("points", "voxels")


@dataclass(frozen=True)
class Judgement:
    """What the judge saw.

    Attributes:
        collides: True when some sample had exact distance <= the contact threshold.
        t: segment parameter of that sample (or of the closest one when free).
        pair: body names of that pair.
        min_distance: smallest exact distance sampled [m].
        samples: exact-distance evaluations made.
        segment: for paths, the segment index of ``t``.
    """

    collides: bool
    t: float | None
    pair: tuple[str, str] | None
    min_distance: float
    samples: int
    segment: int | None = None


class Judge:
    """Independent contact judge for one world (see the module docstring).

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        spacing: sample spacing near contact [m] (> 0).
        excluded: ``None`` to judge the world's pairs; otherwise the judge's own pair set is every
            pair of bodies on different joints and of static bodies of different owners, except
            these name pairs (explicit, e.g. a robot's adjacent and SRDF-disabled links read from
            its files).
        clouds: ``"points"`` (default) judges a point-cloud obstacle by its points, ``"voxels"`` by
            the world's voxel mesh (see the module docstring).
    """

    def __init__(self, world, spacing: float = 2.5e-4, excluded: Iterable[Iterable[str]] | None = None,
                 clouds: str = "points"):
        if not (isinstance(spacing, (int, float)) and math.isfinite(spacing) and spacing > 0):
            raise InvalidArgumentError(f"spacing must be a finite number > 0 [m], got {spacing!r}")
        if clouds not in CLOUD_MODES:
            raise InvalidArgumentError(f"clouds must be one of {', '.join(CLOUD_MODES)}, got {clouds!r}")
        self.world = world
        self.spacing = float(spacing)
        self.model = world.model
        self.gm = world.collision_model
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(self.gm)
        geoms = self.gm.geometryObjects
        if excluded is None:
            self.pairs = list(world.pair_indices)
        else:
            skip = {frozenset(p) for p in excluded}
            owner = {b.name: (b.owner, b.joint) for b in world.bodies}

            def judged(a, b) -> bool:  # different joints, or static parts of different owners
                (oa, ja), (ob, jb) = owner[a], owner[b]
                return (ja != jb or (ja == 0 and oa != ob)) and frozenset((a, b)) not in skip

            self.pairs = [(i, j) for i in range(len(geoms)) for j in range(i + 1, len(geoms))
                          if judged(geoms[i].name, geoms[j].name)]
        self.names = [(geoms[i].name, geoms[j].name) for i, j in self.pairs]
        # The judge's own geometry per body: the world's, but a cloud's points for a cloud.
        clouds_by_name = world.point_clouds if clouds == "points" else {}
        self.geometries = [point_markers(clouds_by_name[go.name].points) if go.name in clouds_by_name
                           else go.geometry for go in geoms]
        self.chains = [self._chain(go) for go in geoms]
        self._request = coal.DistanceRequest()
        self._result = coal.DistanceResult()
        self._q: np.ndarray | None = None

    def _chain(self, go) -> tuple[list[int], np.ndarray]:
        """Velocity indices of the joints moving the body and, per joint, its weight [m per rad, or
        1 for a prismatic joint] in the speed bound (see :meth:`speed_bound`)."""
        g = go.geometry
        g.computeLocalAABB()  # includes a primitive's swept-sphere inflation
        # r: bound on the distance from the current joint's origin to any point of the body. It
        # starts at the body's own joint (its coal bounding sphere placed in that joint's frame)
        # and grows, one joint up, by the offset of the joint just left (and its travel, if
        # prismatic): the chain of origins between them is that long at most.
        r = float(np.linalg.norm(go.placement.act(np.asarray(g.aabb_center))) + g.aabb_radius)
        dofs, weights = [], []
        j = int(go.parentJoint)
        while j != 0:
            prismatic = self.model.joints[j].shortname().startswith("JointModelP")
            dofs.append(self.model.joints[j].idx_v)
            # revolute (unit axis through its origin): |ω × (p − o)| ≤ r |q̇|; prismatic: |q̇|
            weights.append(1.0 if prismatic else r)
            r += float(np.linalg.norm(self.model.jointPlacements[j].translation))
            if prismatic:
                i = self.model.joints[j].idx_q
                r += max(abs(self.model.lowerPositionLimit[i]), abs(self.model.upperPositionLimit[i]))
            j = self.model.parents[j]
        return dofs, np.array(weights, dtype=float)

    def speed_bound(self, geometry: int, dq_abs: np.ndarray) -> float:
        """Bound [m per unit of the segment parameter t] on the speed of every point of the
        collision geometry with index ``geometry`` along a segment with ``|Δq| = dq_abs``."""
        dofs, weights = self.chains[geometry]
        return float(weights @ dq_abs[dofs]) if dofs else 0.0

    def _rate(self, k: int, dq_abs: np.ndarray) -> float:
        """Bound on |d/dt distance| of pair ``k`` on a segment with |Δq| = ``dq_abs``."""
        return sum(self.speed_bound(g, dq_abs) for g in self.pairs[k])

    def pair_distance(self, k: int, q) -> float:
        """coal's exact distance [m] of the judge's pair ``k`` at ``q``."""
        q = np.asarray(q, dtype=float)
        if self._q is None or not np.array_equal(self._q, q):
            pin.forwardKinematics(self.model, self.data, q)
            pin.updateGeometryPlacements(self.model, self.data, self.gm, self.gdata)
            self._q = q.copy()
        i, j = self.pairs[k]
        self._result.clear()
        coal.distance(self.geometries[i], coal.Transform3s(self.gdata.oMg[i]),
                      self.geometries[j], coal.Transform3s(self.gdata.oMg[j]), self._request, self._result)
        return float(self._result.min_distance)

    def distance(self, q) -> tuple[float, tuple[str, str] | None]:
        """Exact minimum distance [m] over the judge's pairs at ``q`` and the closest pair."""
        best, pair = math.inf, None
        for k in range(len(self.pairs)):
            d = self.pair_distance(k, q)
            if d < best:
                best, pair = d, self.names[k]
        return best, pair

    def check(self, qa, qb, spacing: float | None = None, contact: float = 0.0) -> Judgement:
        """Judge the straight segment ``[qa, qb]`` (``spacing`` overrides the judge's)."""
        step_floor = self.spacing if spacing is None else float(spacing)
        qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
        dq = qb - qa
        dq_abs = np.abs(dq)
        samples = 0
        best = (math.inf, None, None)
        for k in range(len(self.pairs)):
            rate = self._rate(k, dq_abs)
            t = 0.0
            while True:
                d = self.pair_distance(k, qb if t >= 1.0 else qa + t * dq)
                samples += 1
                if d < best[0]:
                    best = (d, min(t, 1.0), self.names[k])
                if d <= contact:
                    return Judgement(True, min(t, 1.0), self.names[k], d, samples)
                if t >= 1.0 or rate == 0.0:
                    break
                t = min(1.0, t + max(d, step_floor) / rate)
        return Judgement(False, best[1], best[2], best[0], samples)

    def path(self, path: Sequence[object], spacing: float | None = None, contact: float = 0.0) -> Judgement:
        """Judge a piecewise-linear path; stops at the first contact."""
        qs = [np.asarray(q, dtype=float) for q in path]
        if len(qs) == 1:
            d, pair = self.distance(qs[0])
            return Judgement(d <= contact, 0.0, pair, d, len(self.pairs), 0)
        best, samples = None, 0
        for s in range(len(qs) - 1):
            j = self.check(qs[s], qs[s + 1], spacing, contact)
            samples += j.samples
            if best is None or j.min_distance < best.min_distance or j.collides:
                best = Judgement(j.collides, j.t, j.pair, j.min_distance, 0, s)
            if j.collides:
                break
        return Judgement(best.collides, best.t, best.pair, best.min_distance, samples, best.segment)
