"""Geometry helpers: coal meshes from numpy or files, rigid placements, and hull points.

Everything the collision world stores is a coal ``CollisionGeometry``. Triangle meshes are always
``coal.BVHModelOBBRSS``: OBBRSS is the bounding-volume type whose collision traversal honours the
security margin (kIOS ignores it, coal issue #755), which the distance lower bound of
:mod:`ompl_exact.distance` relies on. Units are metres throughout.

:func:`hull_points` returns, for any supported geometry, points ``P`` and a radius ``r`` such
that the geometry is contained in ``conv(P) ⊕ ball(r)``. The motion bounds
(:mod:`ompl_exact.motion`) only need the maximum of convex functions (distances to a point or an
axis) over the geometry, and the maximum of a convex function over that set is attained at
``max over P + r``: this is what makes the bounds hold for *every* point of the body, not only
for sampled ones (paper §3.3: "one of the vertices of a convex bounding polyhedron ... traces a
curve segment that is not shorter than the curve segments traced by any point").
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from .errors import InvalidArgumentError, InvalidGeometryError, ModelFileError

__all__ = [
    "mesh",
    "load_mesh",
    "as_placement",
    "hull_points",
    "swept_sphere_radius",
    "triangle_count",
    "is_mesh",
]


def mesh(vertices: np.ndarray, triangles: np.ndarray) -> coal.BVHModelOBBRSS:
    """Build a coal triangle mesh (OBBRSS bounding-volume hierarchy) from numpy arrays.

    Args:
        vertices: ``(n, 3)`` vertex positions in [m], finite.
        triangles: ``(m, 3)`` integer vertex indices, each in ``[0, n)``; ``m >= 1``.

    Returns:
        A ready-to-use ``coal.BVHModelOBBRSS`` (local AABB computed).
    """
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(triangles)
    if V.ndim != 2 or V.shape[1] != 3 or V.shape[0] < 3:
        raise InvalidGeometryError(f"vertices must have shape (n>=3, 3), got {V.shape}")
    if not np.all(np.isfinite(V)):
        bad = np.argwhere(~np.isfinite(V))[0]
        raise InvalidGeometryError(f"vertices contain a non-finite value at index {tuple(bad)}")
    if F.ndim != 2 or F.shape[1] != 3 or F.shape[0] < 1:
        raise InvalidGeometryError(f"triangles must have shape (m>=1, 3), got {F.shape}")
    if not np.issubdtype(F.dtype, np.integer):
        if not np.all(np.equal(np.mod(F, 1), 0)):
            raise InvalidGeometryError("triangles must hold integer vertex indices")
    F = F.astype(np.int64)
    if F.min() < 0 or F.max() >= V.shape[0]:
        raise InvalidGeometryError(
            f"triangle indices must lie in [0, {V.shape[0]}), got range [{F.min()}, {F.max()}]"
        )
    m = coal.BVHModelOBBRSS()
    m.beginModel(int(F.shape[0]), int(V.shape[0]))
    m.addVertices(V)
    m.addTriangles(F)
    m.endModel()
    # Without this call coal leaves aabb_local inverted (min > max), see dependencies notes.
    m.computeLocalAABB()
    return m


def load_mesh(path: str | os.PathLike, scale: float | np.ndarray = 1.0) -> coal.BVHModelOBBRSS:
    """Load a mesh file (STL, OBJ, DAE, ... through coal's assimp loader) as an OBBRSS BVH.

    Args:
        path: mesh file.
        scale: uniform scale factor or per-axis ``(3,)`` factors (e.g. 1e-3 for files in [mm]).

    Raises:
        ModelFileError: the file does not exist or cannot be read as a triangle mesh.
    """
    p = Path(path)
    if not p.is_file():
        raise ModelFileError("mesh file not found:", p)
    s = np.broadcast_to(np.asarray(scale, dtype=np.float64), (3,)).copy()
    if not np.all(np.isfinite(s)) or np.any(s <= 0):
        raise InvalidArgumentError(f"mesh scale must be positive and finite, got {scale!r}")
    try:
        loaded = coal.MeshLoader(coal.BV_OBBRSS).load(str(p), s)
    except Exception as exc:  # coal raises a bare Exception with assimp's message
        raise ModelFileError("cannot load mesh", p, str(exc).strip()) from exc
    if not isinstance(loaded, coal.BVHModelOBBRSS) or loaded.num_tris < 1:
        raise ModelFileError("mesh file holds no triangles:", p)
    loaded.computeLocalAABB()
    return loaded


def as_placement(placement: object) -> pin.SE3:
    """Normalise a rigid placement to ``pinocchio.SE3``.

    Accepts a ``pin.SE3``, a ``(4, 4)`` homogeneous matrix, a translation ``(3,)`` in [m], or a
    pair ``(rotation (3, 3), translation (3,))``. ``None`` means identity.
    """
    if placement is None:
        return pin.SE3.Identity()
    if isinstance(placement, pin.SE3):
        R, t = np.asarray(placement.rotation), np.asarray(placement.translation)
    elif isinstance(placement, tuple) and len(placement) == 2:
        R, t = np.asarray(placement[0], float), np.asarray(placement[1], float)
    else:
        a = np.asarray(placement, dtype=float)
        if a.shape == (4, 4):
            if not np.allclose(a[3], [0, 0, 0, 1]):
                raise InvalidArgumentError(f"homogeneous placement must end with [0,0,0,1], got {a[3]}")
            R, t = a[:3, :3], a[:3, 3]
        elif a.shape == (3,):
            R, t = np.eye(3), a
        else:
            raise InvalidArgumentError(
                "placement must be a pin.SE3, a (4,4) matrix, a (3,) translation or "
                f"(rotation, translation); got an array of shape {a.shape}"
            )
    if R.shape != (3, 3) or t.shape != (3,):
        raise InvalidArgumentError(f"placement rotation must be (3,3) and translation (3,), got {R.shape}, {t.shape}")
    if not (np.all(np.isfinite(R)) and np.all(np.isfinite(t))):
        raise InvalidArgumentError(f"placement must be finite; got rotation\n{R}\nand translation {t}")
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
        raise InvalidArgumentError(f"placement rotation is not a proper rotation matrix:\n{R}")
    return pin.SE3(np.array(R, dtype=float), np.array(t, dtype=float))


def is_mesh(geometry: coal.CollisionGeometry) -> bool:
    """True for triangle meshes (BVH models)."""
    return isinstance(geometry, coal.BVHModelBase)


def triangle_count(geometry: coal.CollisionGeometry) -> int:
    """Number of triangles of a mesh geometry, 0 for primitives."""
    return int(geometry.num_tris) if is_mesh(geometry) else 0


def hull_points(geometry: coal.CollisionGeometry) -> tuple[np.ndarray, float]:
    """Points ``P`` (k, 3) and radius ``r`` [m] with ``geometry ⊆ conv(P) ⊕ ball(r)`` (local frame).

    Exact containers where cheap: mesh vertices; box corners; sphere = centre ⊕ r;
    capsule = axis segment ⊕ r; cylinder and cone ⊆ axis segment ⊕ radius (a capsule around
    them); convex = its points. Anything else falls back to the corners of coal's local AABB.
    A primitive's swept-sphere radius (coal inflates the shape by it in every query) is added to
    ``r``: the body coal checks is the inflated one.
    """
    P, r = _core_hull(geometry)
    return P, r + swept_sphere_radius(geometry)


def swept_sphere_radius(geometry: coal.CollisionGeometry) -> float:
    """coal's swept-sphere inflation of a primitive [m] (0 for meshes, which have none)."""
    get = getattr(geometry, "getSweptSphereRadius", None)
    if get is None:
        return 0.0
    r = float(get())
    if not (math.isfinite(r) and r >= 0.0):
        raise InvalidGeometryError(f"{type(geometry).__name__} has swept-sphere radius {r!r}; must be finite and >= 0")
    return r


def _core_hull(g: coal.CollisionGeometry) -> tuple[np.ndarray, float]:
    """Container of the shape without its swept-sphere inflation."""
    if isinstance(g, coal.BVHModelBase):
        V = np.array(g.vertices(), dtype=float, copy=True)
        if V.shape[0] == 0:
            raise InvalidGeometryError("empty mesh")
        return V, 0.0
    if isinstance(g, coal.Box):
        h = np.asarray(g.halfSide, dtype=float)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
        return signs * h, 0.0
    if isinstance(g, coal.Sphere):
        return np.zeros((1, 3)), float(g.radius)
    if isinstance(g, (coal.Capsule, coal.Cylinder, coal.Cone)):
        hl = float(g.halfLength)
        return np.array([[0.0, 0.0, -hl], [0.0, 0.0, hl]]), float(g.radius)
    if isinstance(g, coal.ConvexBase):
        pts = np.array([np.asarray(p) for p in g.points()], dtype=float) if callable(getattr(g, "points", None)) else None
        if pts is not None and pts.ndim == 2 and pts.shape[0] > 0:
            return pts, 0.0
    # coal's local AABB already contains the swept sphere for the shapes we tried (box,
    # ellipsoid); hull_points adds it again, which only loosens λ — not knowing it for every
    # shape, counting it twice is the safe side.
    g.computeLocalAABB()
    lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))) or np.any(lo > hi):
        raise InvalidGeometryError(f"geometry {type(g).__name__} has no finite bounding box (planes and half-spaces cannot move)")
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    return corners, 0.0
