"""An independent oracle for segment verdicts: conservative advancement with exact distances.

It shares nothing with the checker under test except the world's Pinocchio/coal objects:

* motion bound: a deliberately crude one of its own, the paper's §2 ``ρ·d(q, q')`` with the L1
  metric: every point of a body is within ``R_b`` of every joint origin on its chain, where
  ``R_b`` sums the norms of all joint offsets from the root plus the body's coal bounding sphere
  (``aabb_center``/``aabb_radius``) — no axis projections, no hull points, no pair masks;
* distances: coal's exact ``distance`` query per pair (not the collision traversal);
* sampling: per pair, step from ``t`` by ``max(d(t), floor) / rate`` where ``rate`` bounds how
  fast the pair's distance can change. Where ``d ≥ floor`` no collision can hide between
  samples (conservative advancement); closer than ``floor`` the samples are dense, spaced so no
  point moves more than ``floor`` between them.

Verdict: ``collision`` if some sample has exact distance ``<= contact`` (default 0), else
``free``. The oracle can miss only a graze deeper than nothing and shallower than ``floor``
between dense samples, i.e. it is a falsifier for "free" verdicts, as dense sampling is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin


@dataclass
class OracleVerdict:
    collides: bool
    t: float | None
    pair: tuple[str, str] | None
    min_distance: float
    samples: int


class Oracle:
    def __init__(self, world):
        self.world = world
        self.model = world.model
        self.gm = world.collision_model
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(self.gm)
        self.pairs = world.pair_indices
        self.names = world.pairs
        self.radius = np.array([self._reach(go) for go in self.gm.geometryObjects])
        self.chains = [self._chain_dofs(int(go.parentJoint)) for go in self.gm.geometryObjects]
        self.req = coal.DistanceRequest()
        self.res = coal.DistanceResult()

    def _chain_dofs(self, joint: int) -> list[int]:
        out = []
        while joint != 0:
            out.append(self.model.joints[joint].idx_v)
            joint = self.model.parents[joint]
        return out

    def _reach(self, go) -> float:
        """Bound on the distance from any joint origin of the body's chain to any of its points."""
        g = go.geometry
        g.computeLocalAABB()
        centre = go.placement.act(np.asarray(g.aabb_center))
        r = float(np.linalg.norm(centre) + g.aabb_radius)
        j = int(go.parentJoint)
        while j != 0:
            r += float(np.linalg.norm(self.model.jointPlacements[j].translation))
            idx = self.model.joints[j].idx_q
            if self.model.joints[j].shortname().startswith("JointModelP"):
                r += max(abs(self.model.lowerPositionLimit[idx]), abs(self.model.upperPositionLimit[idx]))
            j = self.model.parents[j]
        return r

    def _rate(self, k: int, dq_abs: np.ndarray) -> float:
        i, j = self.pairs[k]
        rate = 0.0
        for g in (i, j):
            dofs = self.chains[g]
            if dofs:
                # revolute: |ω×(p−o)| ≤ R; prismatic: 1 ≤ R as well since R ≥ range ≥ ... use max(R, 1)
                rate += max(self.radius[g], 1.0) * float(dq_abs[dofs].sum())
        return rate

    def _pair_distance(self, k: int, q: np.ndarray) -> float:
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.gm, self.gdata)
        i, j = self.pairs[k]
        self.res.clear()
        coal.distance(self.gm.geometryObjects[i].geometry, coal.Transform3s(self.gdata.oMg[i]),
                      self.gm.geometryObjects[j].geometry, coal.Transform3s(self.gdata.oMg[j]),
                      self.req, self.res)
        return float(self.res.min_distance)

    def check(self, qa, qb, floor: float = 2.5e-4, contact: float = 0.0) -> OracleVerdict:
        qa, qb = np.asarray(qa, float), np.asarray(qb, float)
        dq = qb - qa
        dq_abs = np.abs(dq)
        samples = 0
        best = math.inf
        for k in range(len(self.pairs)):
            rate = self._rate(k, dq_abs)
            t = 0.0
            while True:
                q = qb if t >= 1.0 else qa + t * dq
                d = self._pair_distance(k, q)
                samples += 1
                best = min(best, d)
                if d <= contact:
                    return OracleVerdict(True, min(t, 1.0), self.names[k], d, samples)
                if t >= 1.0 or rate == 0.0:
                    break
                t = min(1.0, t + max(d, floor) / rate)
        return OracleVerdict(False, None, None, best, samples)
