r"""Motion bounds λ: how far any point of a body can travel along a c-space segment (paper §3.3).

Setting
-------
The configuration moves linearly, ``q(t) = qa + t (qb − qa)``, ``t ∈ [0, 1]``, so every joint
velocity is constant: ``q̇_k = Δq_k``. Every joint is 1-DOF revolute or prismatic (fixed joints
are merged into links by Pinocchio). Both endpoints are within the joint limits (widened by
``constants.LIMIT_TOLERANCE``, the slack validation admits), hence so is the whole segment (the
limits form a box, which is convex).

Velocity of a point
-------------------
A point ``p`` of a body attached to joint ``J`` moves with velocity

    ṗ = Σ_{k ∈ chain(J)} ( ω_k × (p − o_k) ) Δq_k      (revolute k: unit axis ω_k through o_k)
      + Σ_{k ∈ chain(J)}   u_k Δq_k                     (prismatic k: unit axis u_k)

where ``chain(J)`` are the joints from the root down to ``J``. ``|ω_k × (p − o_k)|`` is the
distance from ``p`` to the axis of joint ``k``. With ``E_k`` an upper bound on that distance over
all points of the body and all configurations within the limits, the triangle inequality gives
``|ṗ| ≤ Σ_k w_k |Δq_k|`` with ``w_k = E_k`` (revolute) or ``1`` (prismatic), and integrating over
``t``:

    length of the curve traced by p  ≤  λ(qa, qb) = Σ_k w_k |qb_k − qa_k|.

No Jacobian is evaluated; ``w`` is precomputed once per world. λ is linear in ``|Δq|``: halving
a sub-segment halves λ, so the checker computes ``W·|Δq|`` once per segment and scales it.

Axis distance bound E_k
-----------------------
Let the chain from ``k`` down to ``J`` be ``k = c0, c1, …, cn = J``. In the frame of ``c0``
(rotating with joint ``k`` itself, which does not change distances to its own axis ``a``),

    p − o_k = t1 + R1 S1 ( t2 + R2 S2 ( … ( tn + Rn Sn y ) ) ),      y = M_g x,

with ``(Ri, ti)`` the fixed placement of joint ``ci`` in its parent, ``Si`` its motion, and
``y`` the body point in the frame of ``J`` (``M_g`` the body placement, ``x`` in the geometry).
We bound ``|P⊥_a (p − o_k)|`` (``P⊥_a`` = projection orthogonal to ``a``) level by level,
keeping the axis expressed in the current frame, ``b = Riᵀ a``:

* ``|P⊥ (ti + Ri Si v)| ≤ |P⊥_a ti| + |P⊥_b Si v|`` (triangle inequality; rotations preserve the
  projection norm once the axis is rotated with them);
* if joint ``ci`` is revolute about an axis parallel to ``b``, ``Si`` commutes with ``P⊥_b`` and
  preserves norms: the axis keeps being tracked one level down (UR shoulder/elbow/wrist-1 axes);
* if ``ci`` is prismatic along ``u``, ``|P⊥_b (v + u q)| ≤ |P⊥_b v| + |P⊥_b u| · max|q|`` over
  its limits, and tracking continues;
* otherwise (revolute about a non-parallel axis) we fall back to ``|P⊥_b Si v| ≤ |v| ≤ D_i``,
  with ``D_i`` a bound on the distance from ``o_{ci}`` to the body's points:
  ``D_n = max |y|``, ``D_{i-1} = |ti| + D_i`` (+ ``max|q|`` for a prismatic ``ci``).

If tracking reaches ``J`` the last term is ``max_y |P⊥_b y|``. The maxima over the body use its
hull (:func:`ompl_exact.geometry.hull_points`): the body lies in ``conv(P) ⊕ ball(r)`` and both
``|P⊥ y|`` and ``|y|`` are convex, so their maximum is at most ``max over P + r``.

For the paper's planar chain of unit links (all axes parallel) this gives exactly
``E_j = i − j + 1`` for the end point of link ``i``: λ_i = Σ_{j≤i} (i − j + 1)|Δq_j| (§3.3).

Pairs of moving bodies
----------------------
The certificate λ_i + λ_j < η_a + η_b only needs curve lengths measured in *some* rigid frame in
which both bodies are described: if the bodies touch at ``t_c`` at point ``x``, the two points
that meet at ``x`` were at least ``η_a`` apart at ``qa``, so they travel at least ``η_a``
together from ``qa`` to ``t_c`` and ``η_b`` from ``t_c`` to ``qb`` — distances are the same in
every frame. Measuring in the frame of the deepest common ancestor joint ``c`` of the two bodies,
joints at and above ``c`` move both bodies rigidly and contribute nothing; joints below ``c``
contribute with the same ``E`` (distances to an axis do not depend on the frame). The pair
bound is therefore ``W_pair = w_i·[k below c] + w_j·[k below c]``, always ≤ λ_i + λ_j. A static
obstacle has ``c`` = universe: nothing is excluded.

Strict clearance (paper §5, eq. 3)
----------------------------------
If the pair came closer than δ at some ``t``, points ``p_i, p_j`` with ``|p_i(t) − p_j(t)| < δ``
give ``η_a ≤ L_i[0,t] + L_j[0,t] + δ`` and ``η_b ≤ L_i[t,1] + L_j[t,1] + δ``; so
``λ < η_a + η_b − 2δ`` proves clearance > δ along the whole segment. This is the paper's eq. (3)
without the dilated-hull curve lengths λ^r (our argument does not need them, so it is tighter).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .constants import LIMIT_TOLERANCE, PARALLEL_TOLERANCE
from .errors import UnsupportedModelError

__all__ = ["MotionBounds", "joint_axis", "point_weights", "body_weights"]

_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]), "Z": np.array([0.0, 0.0, 1.0])}


def joint_axis(model: pin.Model, joint: int) -> tuple[str, np.ndarray]:
    """(``"revolute"`` | ``"prismatic"``, unit axis in the joint frame) of a 1-DOF joint."""
    jm = model.joints[joint]
    name = jm.shortname()
    if name in ("JointModelRX", "JointModelRY", "JointModelRZ"):
        return "revolute", _AXES[name[-1]]
    if name in ("JointModelPX", "JointModelPY", "JointModelPZ"):
        return "prismatic", _AXES[name[-1]]
    if name == "JointModelRevoluteUnaligned":
        a = np.asarray(jm.extract().axis, dtype=float)
        return "revolute", a / np.linalg.norm(a)
    if name == "JointModelPrismaticUnaligned":
        a = np.asarray(jm.extract().axis, dtype=float)
        return "prismatic", a / np.linalg.norm(a)
    raise UnsupportedModelError(f"joint {model.names[joint]!r} of type {name} has no motion bound")


def _perp_norm(axis: np.ndarray, v: np.ndarray) -> np.ndarray:
    """|P⊥_axis v| for a unit axis and points v (k, 3) or (3,)."""
    along = v @ axis
    sq = np.einsum("...i,...i->...", v, v) - along * along
    return np.sqrt(np.maximum(sq, 0.0))


def _max_abs_range(model: pin.Model, joint: int) -> float:
    """max |q| of a prismatic joint [m] over the configurations the world accepts: its limits
    widened by ``LIMIT_TOLERANCE`` (validation admits states that far outside, see constants)."""
    i = model.joints[joint].idx_q
    return float(max(abs(model.lowerPositionLimit[i]), abs(model.upperPositionLimit[i]))) + LIMIT_TOLERANCE


def _chain(model: pin.Model, joint: int) -> list[int]:
    """Joint indices from the first moving joint down to ``joint`` (universe excluded)."""
    out = []
    j = joint
    while j != 0:
        out.append(j)
        j = model.parents[j]
    return out[::-1]


def _axis_distance_bound(model: pin.Model, chain: list[int], pos: int, points: np.ndarray, radius: float) -> float:
    """E for joint ``chain[pos]``: bound on the distance from its axis to the body points.

    ``points`` are in the frame of the last joint of ``chain`` (the body's joint).
    """
    kind, a = joint_axis(model, chain[pos])
    assert kind == "revolute"
    total = 0.0
    b = a
    for i in range(pos + 1, len(chain)):
        ci = chain[i]
        M = model.jointPlacements[ci]
        R, t = np.asarray(M.rotation), np.asarray(M.translation)
        total += float(_perp_norm(b, t))
        b = R.T @ b
        kind_i, u = joint_axis(model, ci)
        if kind_i == "prismatic":
            total += float(_perp_norm(b, u)) * _max_abs_range(model, ci)
            continue
        if np.linalg.norm(np.cross(b, u)) < PARALLEL_TOLERANCE:
            continue  # rotation about an axis parallel to b: projection norm preserved
        return total + _origin_distance_bound(model, chain, i, points, radius)
    return total + float(np.max(_perp_norm(b, points))) + radius


def _origin_distance_bound(model: pin.Model, chain: list[int], pos: int, points: np.ndarray, radius: float) -> float:
    """D for joint ``chain[pos]``: bound on |p − o| over body points and configurations."""
    d = float(np.max(np.linalg.norm(points, axis=1))) + radius
    for i in range(len(chain) - 1, pos, -1):
        ci = chain[i]
        d += float(np.linalg.norm(np.asarray(model.jointPlacements[ci].translation)))
        if joint_axis(model, ci)[0] == "prismatic":
            d += _max_abs_range(model, ci)
    return d


def point_weights(model: pin.Model, joint: int, points: np.ndarray, radius: float = 0.0) -> np.ndarray:
    """Weights ``w`` (nv,) with ``λ = w·|Δq|`` for the set ``conv(points) ⊕ ball(radius)``.

    Args:
        joint: Pinocchio joint the points move with (0 = static: all weights zero).
        points: (k, 3) points in that joint's frame [m].
        radius: [m].
    """
    P = np.atleast_2d(np.asarray(points, dtype=float))
    w = np.zeros(model.nv)
    chain = _chain(model, joint)
    for pos, k in enumerate(chain):
        kind, _ = joint_axis(model, k)
        iv = model.joints[k].idx_v
        w[iv] = 1.0 if kind == "prismatic" else _axis_distance_bound(model, chain, pos, P, radius)
    return w


def body_weights(model: pin.Model, geometry_model: pin.GeometryModel,
                 hulls: Sequence[tuple[np.ndarray, float]]) -> np.ndarray:
    """Weights of every geometry object, (n_geoms, nv); ``hulls`` in parent-joint frames."""
    W = np.zeros((geometry_model.ngeoms, model.nv))
    for g, go in enumerate(geometry_model.geometryObjects):
        P, r = hulls[g]
        W[g] = point_weights(model, int(go.parentJoint), P, r)
    return W


@dataclass(frozen=True)
class MotionBounds:
    """Precomputed λ weights of a world's bodies and collision pairs.

    Attributes:
        body: (n_bodies, nv) weights; ``λ_body = body @ |Δq|`` in [m] (Δq in [rad] / [m]).
        pair: (n_pairs, nv) weights of the pair bound (common-ancestor joints excluded).
    """

    body: np.ndarray
    pair: np.ndarray

    @classmethod
    def from_world(cls, world) -> "MotionBounds":
        model, gm = world.model, world.collision_model
        hulls = [world.hull(g) for g in range(gm.ngeoms)]
        Wb = body_weights(model, gm, hulls)
        pairs = world.pair_indices
        Wp = np.zeros((len(pairs), model.nv))
        for p, (i, j) in enumerate(pairs):
            ji, jj = int(gm.geometryObjects[i].parentJoint), int(gm.geometryObjects[j].parentJoint)
            below = _below_common_ancestor(model, ji, jj)
            Wp[p] = (Wb[i] + Wb[j]) * below
        Wb.setflags(write=False)
        Wp.setflags(write=False)
        return cls(Wb, Wp)

    def pair_bounds(self, qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
        """λ of every pair on [qa, qb] in [m]."""
        return self.pair @ np.abs(np.asarray(qb) - np.asarray(qa))

    def body_bounds(self, qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
        """λ of every body on [qa, qb] in [m] (bound on any of its points' curve length)."""
        return self.body @ np.abs(np.asarray(qb) - np.asarray(qa))


def _below_common_ancestor(model: pin.Model, ja: int, jb: int) -> np.ndarray:
    """Mask (nv,) of the joints strictly below the deepest common ancestor of ``ja`` and ``jb``."""
    ca, cb = _chain(model, ja), _chain(model, jb)
    common = 0
    for x, y in zip(ca, cb):
        if x != y:
            break
        common = x
    mask = np.zeros(model.nv)
    for chain in (ca, cb):
        seen = common == 0
        for k in chain:
            if seen:
                mask[model.joints[k].idx_v] = 1.0
            elif k == common:
                seen = True
    return mask
