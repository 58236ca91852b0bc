"""Serial revolute linkages built in code (the paper's planar chain, §3.3, and skinny 20-DOF arms).

Link ``i`` runs from joint ``i`` to joint ``i+1`` along the local x axis; joint ``i+1`` sits at
``(length, 0, 0)`` in joint ``i``'s frame and rotates about ``axes[i+1]``. Link bodies are thin
prisms (``sides``-gon cross-section, 4·sides − 4 triangles: 16 for a pentagon, as the paper's
320-triangle 20-link arms), the same prisms as convex solids, or exact primitives.

``"prism"`` is a triangle mesh: coal measures distances between its *surface* and the other body,
through a bounding-volume traversal of both meshes. ``"convex"`` is the solid the closed prism
bounds, a ``coal.ConvexBase`` of the same 2·sides vertices, queried by GJK. The solid contains the
surface, so its distance to anything is at most the surface's and a segment proven free for the
convex link is free for the mesh link as well. The two agree except when one body lies wholly inside
the other without the surfaces meeting (then the solid collides and the surface does not).
Convex links are cheaper against large meshes: on ``tori``, where the link–torus pairs dominate,
smoothing runs ~1.8× faster with the same shortcuts taken (results/RESULTS.md, Table 5 notes).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import coal
import numpy as np
import pinocchio as pin

from .errors import InvalidArgumentError
from .geometry import as_placement, mesh

__all__ = ["linkage", "prism", "convex_prism", "LINK_SHAPES"]

#: Link shapes of :func:`linkage` (module docstring).
LINK_SHAPES = ("prism", "convex", "capsule", "box")


def prism(length: float, radius: float, sides: int = 5) -> coal.BVHModelOBBRSS:
    """A closed prism along +x from 0 to ``length`` [m], circumradius ``radius`` [m]."""
    if sides < 3:
        raise InvalidArgumentError(f"a prism needs at least 3 sides, got {sides}")
    ang = 2 * math.pi * np.arange(sides) / sides
    ring = np.stack([np.zeros(sides), radius * np.cos(ang), radius * np.sin(ang)], axis=1)
    V = np.vstack([ring, ring + [length, 0.0, 0.0]])
    F = []
    for i in range(sides):
        j = (i + 1) % sides
        F += [[i, j, sides + j], [i, sides + j, sides + i]]
    for i in range(1, sides - 1):
        F += [[0, i + 1, i], [sides, sides + i, sides + i + 1]]
    return mesh(V, np.array(F))


def convex_prism(length: float, radius: float, sides: int = 5) -> coal.ConvexBase:
    """The solid of :func:`prism` as a coal convex (its 2·``sides`` vertices) [m]."""
    points = coal.StdVec_Vec3s()
    for v in prism(length, radius, sides).vertices():
        points.append(np.asarray(v, dtype=float))
    # The hull keeps its triangles (the viewer draws them; GJK uses the points and neighbours).
    return coal.ConvexBase.convexHull(points, True, None)


def linkage(n_links: int, *, length: float = 1.0, radius: float = 0.02, axes: str | Sequence[str] = "z",
            limits: tuple[float, float] = (-math.pi, math.pi), shape: str = "prism", sides: int = 5,
            base: object = None, name: str = "link") -> tuple[pin.Model, pin.GeometryModel]:
    """A serial chain of ``n_links`` revolute joints as Pinocchio model + collision geometry.

    Args:
        n_links: number of links = number of joints (>= 1).
        length: link length [m].
        radius: link cross-section radius [m].
        axes: joint axes, one letter per joint from ``x``, ``y``, ``z`` (a single letter repeats;
            a shorter string repeats cyclically, e.g. ``"zy"`` alternates).
        limits: joint limits [rad] for every joint.
        shape: ``"prism"`` (triangle mesh), ``"convex"`` (the same prism as a convex solid,
            see the module docstring), ``"capsule"`` or ``"box"`` (coal primitives).
        base: placement of joint 1 in the world.
        name: link/joint name stem: joints ``{name}_joint{i}``, links ``{name}{i}``.

    Returns:
        ``(model, collision_model)``; pass them to :meth:`CollisionWorld.from_model`.
    """
    if not isinstance(n_links, int) or n_links < 1:
        raise InvalidArgumentError(f"n_links must be a positive integer, got {n_links!r}")
    if not (length > 0 and radius > 0):
        raise InvalidArgumentError(f"length and radius must be > 0 [m], got {length!r}, {radius!r}")
    lo, hi = float(limits[0]), float(limits[1])
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InvalidArgumentError(f"limits must be finite with lower < upper, got {limits!r}")
    seq = list(axes)
    if not seq or any(a not in "xyz" for a in seq):
        raise InvalidArgumentError(f"axes must be letters among x, y, z, got {axes!r}")
    joint_types = {"x": pin.JointModelRX, "y": pin.JointModelRY, "z": pin.JointModelRZ}
    if shape not in LINK_SHAPES:
        raise InvalidArgumentError(f"unknown link shape {shape!r}; valid choices: {', '.join(LINK_SHAPES)}")
    model = pin.Model()
    geom = pin.GeometryModel()
    parent = 0
    for i in range(n_links):
        placement = as_placement(base) if i == 0 else pin.SE3(np.eye(3), np.array([length, 0.0, 0.0]))
        jt = joint_types[seq[i % len(seq)]]()
        jid = model.addJoint(parent, jt, placement, f"{name}_joint{i + 1}",
                             np.array([1e3]), np.array([1e3]), np.array([lo]), np.array([hi]))
        inertia = pin.Inertia.FromCylinder(0.1, radius, length)
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        model.addJointFrame(jid)
        fid = model.addFrame(pin.Frame(f"{name}{i + 1}", jid, pin.SE3.Identity(), pin.FrameType.BODY))
        if shape == "prism":
            g, M = prism(length, radius, sides), pin.SE3.Identity()
        elif shape == "convex":
            g, M = convex_prism(length, radius, sides), pin.SE3.Identity()
        elif shape == "capsule":
            # coal capsules run along z: rotate onto x and centre on the link.
            R = pin.utils.rotate("y", math.pi / 2)
            g, M = coal.Capsule(radius, length), pin.SE3(R, np.array([length / 2, 0.0, 0.0]))
        else:
            g, M = coal.Box(length, 2 * radius, 2 * radius), pin.SE3(np.eye(3), np.array([length / 2, 0.0, 0.0]))
        geom.addGeometryObject(pin.GeometryObject(f"{name}{i + 1}", jid, fid, M, g))
        parent = jid
    return model, geom
