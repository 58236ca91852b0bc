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

:data:`SHAPES` is the shape switch, stated once for Python: per supported coal type, the
compiled core's shape code, the numbers it rebuilds the shape from, and that container.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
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
    "SHAPES",
    "ShapeKind",
    "shape_kind",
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

    Units: STL and OBJ carry none (numbers are taken as metres, times ``scale``). A COLLADA (DAE)
    file's ``<asset><unit meter="..."/>`` is applied, as MoveIt's mesh loader does (coal's loader
    ignores it): a file in millimetres (``meter="0.001"``) loads in metres, then times ``scale``.

    Args:
        path: mesh file.
        scale: uniform scale factor or per-axis ``(3,)`` factors (e.g. 1e-3 for STL files in [mm]).

    Raises:
        ModelFileError: the file does not exist, is not a file, or cannot be read as a triangle
            mesh (empty, no triangles, a format assimp does not read), naming the file.
        InvalidArgumentError: a scale that is not positive and finite.
    """
    p = Path(path)
    if not p.exists():
        raise ModelFileError("mesh file not found:", p)
    if not p.is_file():
        raise ModelFileError("mesh path is not a file:", p)
    try:
        s = np.broadcast_to(np.asarray(scale, dtype=np.float64), (3,)).copy()
    except (TypeError, ValueError):
        raise InvalidArgumentError(f"mesh scale must be a number or 3 numbers, got {scale!r}") from None
    if not np.all(np.isfinite(s)) or np.any(s <= 0):
        raise InvalidArgumentError(f"mesh scale must be positive and finite, got {scale!r}")
    if p.suffix.lower() == ".dae":
        s = s * _collada_unit(p)
    try:
        loaded = coal.MeshLoader(coal.BV_OBBRSS).load(str(p), s)
    except Exception as exc:  # coal raises a bare Exception with assimp's message
        raise ModelFileError("cannot load mesh", p, _loader_message(str(exc))) from exc
    if not isinstance(loaded, coal.BVHModelOBBRSS) or loaded.num_tris < 1:
        raise ModelFileError("mesh file holds no triangles:", p)
    loaded.computeLocalAABB()
    return loaded


def _loader_message(text: str) -> str:
    """The part of coal's loader error that says what is wrong (it also names its own source
    file, function and line)."""
    lines = [ln.strip() for ln in text.strip().splitlines() if ln.strip()]
    for i, ln in enumerate(lines):
        if ln.startswith("message:"):
            rest = [ln[len("message:"):].strip()] + [x for x in lines[i + 1:] if not x.startswith("Hint")]
            return "; ".join(x for x in rest if x)
    return lines[0] if lines else "unknown error"


def _collada_unit(path: Path) -> float:
    """The ``meter`` attribute of a COLLADA file's ``<asset><unit>`` (1.0 when absent or unreadable:
    assimp then reports what is wrong with the file)."""
    import xml.etree.ElementTree as ET  # noqa: PLC0415 (only DAE files need it)

    try:
        for _, el in ET.iterparse(path, events=("start",)):
            tag = el.tag.rsplit("}", 1)[-1]
            if tag == "unit":
                value = float(el.get("meter", "1"))
                if not (np.isfinite(value) and value > 0):
                    raise ModelFileError("COLLADA unit is not a positive number:", path, el.get("meter", ""))
                return value
            if tag in ("library_geometries", "library_visual_scenes"):
                break
    except (ET.ParseError, ValueError, OSError):
        return 1.0
    return 1.0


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


# ---------------------------------------------------------------------- the shape switch
#: Box and ellipsoid corners, unit half-sizes.
_CORNERS = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])


def _vertices(g) -> np.ndarray:
    V = np.array(g.vertices(), dtype=float, copy=True).reshape(-1, 3)
    if V.shape[0] == 0:
        raise InvalidGeometryError("empty mesh")
    return V


def _points(g) -> np.ndarray:
    return np.array([np.asarray(p) for p in g.points()], dtype=float).reshape(-1, 3)


def _corners(g) -> np.ndarray:
    return np.array([np.asarray(g.a), np.asarray(g.b), np.asarray(g.c)], dtype=float)


def _axis(g) -> np.ndarray:
    return np.array([[0.0, 0.0, -float(g.halfLength)], [0.0, 0.0, float(g.halfLength)]])


@dataclass(frozen=True)
class ShapeKind:
    """What the package needs of one kind of coal geometry.

    Attributes:
        code: the compiled core's shape code (``enum class Shape`` in ``_core/core.hpp``).
        params: the numbers the core rebuilds the shape from (``_core/world.cpp``, make_geometry)
            [m]; meshes and convexes are rebuilt from their container's points instead.
        container: ``(P, r)`` with the geometry inside ``conv(P) ⊕ ball(r)``, its own frame [m].
        from_points: the core rebuilds it from ``P`` (mesh vertices, convex points).
    """

    code: int
    params: Callable[[coal.CollisionGeometry], list[float]]
    container: Callable[[coal.CollisionGeometry], tuple[np.ndarray, float]]
    from_points: bool = False


#: The shape switch, stated once for Python (the core's is ``make_geometry`` in ``world.cpp``),
#: keyed by coal type. Containers are exact where cheap: mesh vertices; box corners; sphere =
#: centre ⊕ r; capsule = axis segment ⊕ r; cylinder and cone ⊆ axis segment ⊕ radius (a capsule
#: around them); ellipsoid ⊆ its box; triangle and convex = their points.
SHAPES: dict[type, ShapeKind] = {
    coal.BVHModelBase: ShapeKind(0, lambda g: [], lambda g: (_vertices(g), 0.0), True),
    coal.Box: ShapeKind(1, lambda g: (2.0 * np.asarray(g.halfSide, dtype=float)).tolist(),
                        lambda g: (_CORNERS * np.asarray(g.halfSide, dtype=float), 0.0)),
    coal.Sphere: ShapeKind(2, lambda g: [float(g.radius)], lambda g: (np.zeros((1, 3)), float(g.radius))),
    coal.Capsule: ShapeKind(3, lambda g: [float(g.radius), 2.0 * float(g.halfLength)],
                            lambda g: (_axis(g), float(g.radius))),
    coal.Cylinder: ShapeKind(4, lambda g: [float(g.radius), 2.0 * float(g.halfLength)],
                             lambda g: (_axis(g), float(g.radius))),
    coal.Cone: ShapeKind(5, lambda g: [float(g.radius), 2.0 * float(g.halfLength)],
                         lambda g: (_axis(g), float(g.radius))),
    coal.Ellipsoid: ShapeKind(6, lambda g: np.asarray(g.radii, dtype=float).tolist(),
                              lambda g: (_CORNERS * np.asarray(g.radii, dtype=float), 0.0)),
    coal.ConvexBase: ShapeKind(7, lambda g: [], lambda g: (_points(g), 0.0), True),
    coal.TriangleP: ShapeKind(8, lambda g: _corners(g).reshape(-1).tolist(), lambda g: (_corners(g), 0.0)),
}


def shape_kind(geometry: coal.CollisionGeometry) -> ShapeKind:
    """The :data:`SHAPES` entry of ``geometry``.

    Raises:
        InvalidGeometryError: a type the checker cannot bound, or a primitive inflated by coal's
            swept-sphere radius (refused where geometries enter a world,
            :func:`ompl_exact.models.check_geometry`; nothing here accounts for it).
    """
    for kind, shape in SHAPES.items():
        if isinstance(geometry, kind):
            get = getattr(geometry, "getSweptSphereRadius", None)
            if get is not None and float(get()) != 0.0:
                raise InvalidGeometryError(f"{type(geometry).__name__} has swept-sphere radius {float(get())!r}; "
                                           "only 0 is supported (inflate the primitive itself)")
            return shape
    raise InvalidGeometryError(f"geometry {type(geometry).__name__} cannot be bounded; supported: "
                               f"{', '.join(t.__name__ for t in SHAPES)}")


def hull_points(geometry: coal.CollisionGeometry) -> tuple[np.ndarray, float]:
    """Points ``P`` (k, 3) and radius ``r`` [m] with ``geometry ⊆ conv(P) ⊕ ball(r)`` (local
    frame): the container of :data:`SHAPES`."""
    return shape_kind(geometry).container(geometry)
