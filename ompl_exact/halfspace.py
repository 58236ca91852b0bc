"""Half-spaces (floors, walls) as obstacles: a box that agrees with the half-space where bodies go.

A half-space is ``H = {x : n·x ≤ d}`` (coal's ``Halfspace`` convention: unit normal ``n``
pointing out of the solid, offset ``d`` [m]; a floor at z = 0 is ``n = (0, 0, 1), d = 0``). The
world stores it as a box ``K ⊆ H`` (:func:`stand_in_box`): top face on the plane, centred under
the anchor ``c = d·n`` (the world origin's projection on the plane), half sides ``E`` along the
plane and depth ``E``, ``E`` being the half-space's *extent* [m]. Every part of the checker —
η through coal's box queries, both backends, the broad phase, :func:`ompl_exact.verify`, the
judge — then sees a bounded convex body, and nothing else needs to know about half-spaces.

Where it is exact: for every point ``x`` with ``|x − c| ≤ E``, ``dist(x, K) = dist(x, H)`` and
``x ∈ K ⇔ x ∈ H``. Inside ``H``: ``x``'s depth ``d − n·x`` and its distance along the plane from
``c`` are both at most ``|x − c| ≤ E``, so ``x ∈ K``. Outside: the closest point of ``H`` is the
projection ``p`` of ``x`` on the plane, ``|p − c| ≤ |x − c| ≤ E``, so ``p`` is on ``K``'s top
face and ``dist(x, K) ≤ |x − p| = dist(x, H) ≤ dist(x, K)`` (``K ⊆ H``). So distances, contacts
and every bound agree for a body that stays within the ball ``B(c, E)``.

That it stays there is checked, not assumed (:func:`reach_radius`): a body's points are at most
``R`` from the world origin at *every* configuration within the joint limits, with ``R`` the sum
over its chain of each joint's offset from its parent (the base placement included) and travel
(prismatic: the larger limit; planar and free-flyer bases: the translation limits), plus the
body's container radius about its joint. The world refuses to check (:class:`~ompl_exact.errors.
InvalidGeometryError` naming the body and the extent it needs) unless ``|c| + R ≤ E`` for every
moving body paired with the half-space and every static part of a robot. Past that extent the
stand-in would stop being the half-space, so a larger ``extent`` is asked for instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from .errors import InvalidArgumentError, UnsupportedModelError

__all__ = ["Halfspace", "DEFAULT_EXTENT", "check_halfspace", "stand_in_box", "reach_radius", "joint_travel"]

#: Default extent E [m] of a half-space's stand-in box: a cell of 20 m across around the origin.
DEFAULT_EXTENT = 10.0

#: Largest extent accepted [m]: coal's queries against a box this large still round far below the
#: checker's 1 nm slack (coordinates up to 1e4 m round at ~1e-12 m).
MAX_EXTENT = 1e4


@dataclass(frozen=True)
class Halfspace:
    """A half-space obstacle as the world keeps it.

    Attributes:
        name: body name.
        normal: unit outward normal ``n`` (world frame).
        offset: ``d`` [m]: the solid is ``{x : n·x ≤ d}``.
        extent: the stand-in box's ``E`` [m] (module docstring).
    """

    name: str
    normal: tuple[float, float, float]
    offset: float
    extent: float

    @property
    def anchor(self) -> np.ndarray:
        """``c = d·n`` [m]: the world origin's projection on the plane, the box's top centre."""
        return self.offset * np.asarray(self.normal)


def check_halfspace(name: str, normal: object, offset: object, extent: object) -> Halfspace:
    """A validated :class:`Halfspace` ``{x : normal·x ≤ offset}``, normal and offset both divided
    by the normal's length (the same set, with a unit normal).

    Raises:
        InvalidArgumentError: a normal that is not 3 finite numbers of positive length, an offset
            that is not a finite number, an extent not in ``(0, MAX_EXTENT]`` [m].
    """
    try:
        n = np.array(normal, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        n = np.zeros(0)
    if n.shape != (3,) or not np.all(np.isfinite(n)) or not np.linalg.norm(n) > 1e-12:
        raise InvalidArgumentError(f"half-space {name!r}: normal must be 3 finite numbers of non-zero length, "
                                   f"got {normal!r}")
    for what, value, ok in (("offset", offset, lambda x: True),
                            ("extent", extent, lambda x: 0 < x <= MAX_EXTENT)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or not ok(float(value)):
            valid = "a finite number [m]" if what == "offset" else f"a number in (0, {MAX_EXTENT:g}] [m]"
            raise InvalidArgumentError(f"half-space {name!r}: {what} must be {valid}, got {value!r}")
    norm = float(np.linalg.norm(n))
    # {n·x ≤ d} is {(n/|n|)·x ≤ d/|n|}: both scaled, the same set.
    return Halfspace(name, tuple(float(x) for x in n / norm), float(offset) / norm, float(extent))


def stand_in_box(h: Halfspace) -> tuple[coal.Box, pin.SE3]:
    """The box ``K`` and its world placement (module docstring): sides ``2E × 2E × E``, local z
    along ``n``, top face on the plane, centred under the anchor."""
    n = np.asarray(h.normal)
    # Any right-handed frame with z = n (the box is symmetric about its z axis' square).
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(a, n)
    x /= np.linalg.norm(x)
    y = np.cross(n, x)
    R = np.column_stack([x, y, n])
    E = h.extent
    return coal.Box(2.0 * E, 2.0 * E, E), pin.SE3(R, h.anchor - 0.5 * E * n)


def joint_travel(model: pin.Model, j: int) -> float:
    """Bound [m] on how far joint ``j`` moves its child frame's origin from its rest placement,
    over the joint limits.

    Raises:
        UnsupportedModelError: a joint kind with no such bound here (naming it).
    """
    jm = model.joints[j]
    kind = jm.shortname()
    lo = np.asarray(model.lowerPositionLimit[jm.idx_q:jm.idx_q + jm.nq], dtype=float)
    hi = np.asarray(model.upperPositionLimit[jm.idx_q:jm.idx_q + jm.nq], dtype=float)
    big = np.maximum(np.abs(lo), np.abs(hi))
    if kind.startswith(("JointModelR", "JointModelSpherical")):  # rotations about the joint origin
        return 0.0
    if kind.startswith("JointModelP") and not kind.startswith("JointModelPlanar"):
        return float(big[0])
    if kind == "JointModelPlanar":  # q = (x, y, cos θ, sin θ)
        return float(np.linalg.norm(big[:2]))
    if kind in ("JointModelFreeFlyer", "JointModelTranslation"):  # q starts with (x, y, z)
        return float(np.linalg.norm(big[:3]))
    raise UnsupportedModelError(f"joint {model.names[j]!r} ({kind}): no bound on its travel, which a half-space "
                                "obstacle needs (ompl_exact.halfspace)")


def reach_radius(model: pin.Model, joint: int, hull: tuple[np.ndarray, float]) -> float:
    """Bound [m] on the distance from the world origin of every point of a body on ``joint``, at
    every configuration within the limits; ``hull = (P, r)``: its container in the joint frame
    (:meth:`ompl_exact.CollisionWorld.hull`). Non-finite limits give ``inf``."""
    P, r = hull
    R = float(np.max(np.linalg.norm(np.asarray(P, dtype=float), axis=1))) + float(r) if len(P) else float(r)
    j = int(joint)
    while j != 0:
        R += float(np.linalg.norm(np.asarray(model.jointPlacements[j].translation))) + joint_travel(model, j)
        j = int(model.parents[j])
    return R
