"""Point clouds as obstacles: the occupied voxels' faces as one OBBRSS mesh, and why η holds.

A depth scan is a set of points ``X`` [m]. :func:`voxel_grid` puts every point in a closed cube
(a *voxel*) of a regular grid of edge ``resolution`` [m]; :func:`voxel_mesh` is the surface ``M``
made of *every* face of every occupied voxel (a face between two occupied voxels once). The world
stores ``M`` as an ordinary OBBRSS mesh (:meth:`ompl_exact.CollisionWorld.add_point_cloud`), so
η, the static checks, the compiled core, the Python reference and :func:`ompl_exact.verify` treat
it like any other mesh obstacle. Why certifying against ``M`` certifies against the points:

1. *Points in voxels.* ``X ⊆ V``, the union of the occupied voxels, checked with the very floats
   the mesh vertices are (:func:`voxel_grid` moves a point to the neighbouring voxel when
   rounding put it outside its own). So ``dist(B, X) ≥ dist(B, V)`` for every body ``B``.
2. *Faces, internal ones included.* Let ``C`` be a connected part of a body with
   ``dist(C, M) > 0``. ``C`` misses every voxel's boundary; if it met a voxel ``v`` it would lie
   in ``v``'s interior (``C ∩ int v`` and ``C \\ v`` are disjoint open parts of ``C``, so one is
   empty). An open cube of edge ``h`` holds no two points ``√3·h`` apart, so a ``C`` of diameter
   ``≥ √3·h`` misses ``V``, and then its closest point of ``V`` is on a voxel face:
   ``dist(C, V) = dist(C, M)``. :meth:`~ompl_exact.CollisionWorld.cloud_small_parts` lists the
   bodies paired with a cloud that have a smaller part (:func:`body_parts_diameter`); for those
   the bound rests on the world's surface convention for meshes narrowed to a single voxel: such
   a part strictly inside one occupied voxel, touching none of its faces, is not seen. (UR5's
   ``wrist_3_link`` has 9 mm pins; at 1 cm they are listed. Where such a pin sits inside its
   link's closed shell — the usual case — the voxel would have to lie wholly inside that shell,
   which is the existing convention for a robot mesh.)
   Parts of one rigid body at most ``g =`` :data:`JOIN_GAP` apart count as one: if one lies in
   ``int v``, the other has a point within ``g`` of ``v``, so it is in ``int v`` too or
   ``dist(B, M) ≤ g`` — and a free verdict proves ``dist(B, M) > MIN_MARGIN > g``. For the same
   reason a part need only be ``√3·(h − 2g)`` across: farther than ``g`` from ``v``'s faces, it
   lies in ``v`` shrunk by ``g``.
   Dropping the internal faces would only leave the outer boundary, and a body wholly inside a
   thick occupied region (a filled scan of a solid) would then not count as a contact.
3. Together: ``η ≤ dist(B, M) = dist(B, V) ≤ dist(B, X)``. The price is conservatism: a body is
   kept up to one voxel diagonal ``√3·h`` farther from the points than needed (1.7 cm at 1 cm).

The collision world's own convention stays: meshes are surfaces (so is ``M``), and a robot mesh
is the surface of its link. The point *set* is what :class:`ompl_exact.judge.Judge` judges
against (:func:`point_markers`: every point as a tetrahedron of edge ``1e-6`` m around it, so the
judge's distance is within a micrometre below the exact distance to the points).

coal's OcTree (``COAL_HAS_OCTOMAP``) was not used: η's argument (:mod:`ompl_exact.distance`) is
made for coal's OBBRSS traversal with a security margin, and an octree traversal's lower bound
would need its own proof and its own path through both backends, while a mesh needs neither.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import coal
import numpy as np

from .errors import InvalidArgumentError, InvalidGeometryError
from .geometry import mesh

__all__ = ["PointCloud", "MAX_VOXELS", "MARKER_SIZE", "JOIN_GAP", "voxel_grid", "voxel_mesh", "point_markers",
           "body_parts_diameter", "check_points"]

#: Occupied voxels one cloud may have: the mesh has up to 12 triangles per voxel, and coal builds
#: about 1M triangles in 3 s and 440 MB (shared/notes/dependencies.md).
MAX_VOXELS = 200_000

#: Parts of a mesh at most this far apart [m] count as one part (module docstring, 2): below
#: :data:`~ompl_exact.constants.MIN_MARGIN`, the least distance a free verdict proves.
JOIN_GAP = 1e-6

#: Edge [m] of the tetrahedron the judge puts around every point (:func:`point_markers`).
MARKER_SIZE = 1e-6


@dataclass(frozen=True)
class PointCloud:
    """A point-cloud obstacle as the world keeps it.

    Attributes:
        name: body name.
        points: ``(n, 3)`` points [m] in the cloud's frame (the body's placement is that frame).
        resolution: voxel edge ``h`` [m].
        origin: grid origin [m] (cloud frame): voxel ``(i, j, k)`` is ``origin + h·[i, i+1] × ...``.
        voxels: ``(m, 3)`` integer indices of the occupied voxels.
    """

    name: str
    points: np.ndarray
    resolution: float
    origin: np.ndarray
    voxels: np.ndarray

    @property
    def min_part_diameter(self) -> float:
        """Smallest diameter [m] a connected part of a body paired with this cloud must have
        (module docstring, 2): the diagonal ``√3·(h − 2g)`` of a voxel shrunk by ``g =``
        :data:`JOIN_GAP` — a part farther than ``g`` from every face of a voxel it is inside of
        lies in that smaller cube."""
        return math.sqrt(3.0) * (self.resolution - 2.0 * JOIN_GAP)


def check_points(points: object, resolution: object, name: str) -> tuple[np.ndarray, float]:
    """``(points as an (n, 3) float array, resolution)`` after validation.

    Raises:
        InvalidGeometryError: points not an ``(n >= 1, 3)`` array of finite numbers.
        InvalidArgumentError: resolution not a finite number > 0 [m], or too many voxels.
    """
    if isinstance(resolution, bool) or not isinstance(resolution, (int, float)) or \
            not math.isfinite(resolution) or not resolution > 0:
        raise InvalidArgumentError(f"point cloud {name!r}: resolution must be a finite number > 0 [m] (the voxel "
                                   f"edge), got {resolution!r}")
    try:
        P = np.array(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidGeometryError(
            f"point cloud {name!r}: points must be an (n, 3) array of numbers [m]: {exc}") from None
    if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] < 1:
        raise InvalidGeometryError(f"point cloud {name!r}: points must have shape (n >= 1, 3), got {P.shape}")
    if not np.all(np.isfinite(P)):
        i = int(np.argwhere(~np.isfinite(P))[0][0])
        raise InvalidGeometryError(f"point cloud {name!r}: points[{i}] = {P[i].tolist()} is not finite")
    return P, float(resolution)


def voxel_grid(points: np.ndarray, resolution: float, name: str = "cloud") -> tuple[np.ndarray, np.ndarray]:
    """``(origin (3,), voxels (m, 3) int64)``: the occupied voxels of a grid of edge ``resolution``.

    Every point ``p`` lies in its voxel ``i`` in the floats the mesh is made of:
    ``origin + i·h ≤ p ≤ origin + (i + 1)·h`` per axis (:func:`_corner` computes both sides).

    Raises:
        InvalidArgumentError: more than :data:`MAX_VOXELS` voxels (use a coarser resolution).
    """
    h = float(resolution)
    origin = np.floor(points.min(axis=0) / h) * h - h  # one voxel of room below the smallest point
    idx = np.floor((points - origin) / h).astype(np.int64)
    # Rounding can put a point just outside the cube its index names; move it to the neighbour
    # that holds it (a point on a face is in both, either will do).
    for _ in range(3):
        lo, hi = _corner(origin, idx, h), _corner(origin, idx + 1, h)
        below, above = points < lo, points > hi
        if not (below.any() or above.any()):
            break
        idx = idx - below.astype(np.int64) + above.astype(np.int64)
    lo, hi = _corner(origin, idx, h), _corner(origin, idx + 1, h)
    if np.any(points < lo) or np.any(points > hi):  # pragma: no cover - two rounding steps never needed
        raise InvalidGeometryError(f"point cloud {name!r}: a point could not be placed in a voxel")
    voxels = np.unique(idx, axis=0)
    if len(voxels) > MAX_VOXELS:
        raise InvalidArgumentError(f"point cloud {name!r}: {len(voxels)} occupied voxels at resolution {h:g} m; at "
                                   f"most {MAX_VOXELS} (use a coarser resolution or crop the cloud)")
    return origin, voxels


def _corner(origin: np.ndarray, idx: np.ndarray, h: float) -> np.ndarray:
    """Lattice point ``idx`` in metres — the one expression both the voxel test and the mesh use."""
    return origin + idx.astype(np.float64) * h


# The 4 corners (unit offsets) of a voxel's lower face normal to each axis, counter-clockwise.
_FACE_CORNERS = {
    0: np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]]),
    1: np.array([[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]]),
    2: np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]),
}


def voxel_mesh(origin: np.ndarray, voxels: np.ndarray, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices (n, 3) [m], triangles (m, 3))``: every face of every occupied voxel, once.

    A face is named by its axis and its lower lattice corner; voxel ``v`` has the faces
    ``(axis, v)`` and ``(axis, v + e_axis)``. Vertices are the lattice points used, each once.
    """
    base = voxels.min(axis=0)
    span = voxels.max(axis=0) - base + 3  # lattice points run to max + 2 (a face's far corner)

    def key(idx: np.ndarray) -> np.ndarray:  # one int64 per lattice point: 1-D uniques are fast
        rel = idx - base
        return (rel[..., 0] * span[1] + rel[..., 1]) * span[2] + rel[..., 2]

    def unkey(k: np.ndarray) -> np.ndarray:
        return np.stack([k // (span[1] * span[2]), (k // span[2]) % span[1], k % span[2]], axis=-1) + base

    quads = []
    for axis in range(3):
        e = np.zeros(3, dtype=np.int64)
        e[axis] = 1
        f = unkey(np.unique(np.concatenate([key(voxels), key(voxels + e)])))
        quads.append(f[:, None, :] + _FACE_CORNERS[axis][None, :, :])  # (F, 4, 3)
    corners = key(np.concatenate(quads))
    lattice, inverse = np.unique(corners.reshape(-1), return_inverse=True)
    quad = inverse.reshape(-1, 4)
    triangles = np.concatenate([quad[:, [0, 1, 2]], quad[:, [0, 2, 3]]]).astype(np.int64)
    return _corner(origin, unkey(lattice), float(resolution)), triangles


def point_markers(points: np.ndarray, size: float = MARKER_SIZE) -> coal.BVHModelOBBRSS:
    """The points as one mesh of tetrahedra of edge about ``size`` [m], each containing its point:
    the judge's stand-in for the point set (its exact distance is at most ``size`` below the
    exact distance to the points, never above it)."""
    P = np.asarray(points, dtype=np.float64)
    # A regular-ish tetrahedron around the origin whose hull contains it (centroid at 0).
    T = size * np.array([[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]]) / math.sqrt(8.0)
    V = (P[:, None, :] + T[None, :, :]).reshape(-1, 3)
    base = 4 * np.arange(len(P), dtype=np.int64)[:, None]
    F = np.concatenate([base + np.array([0, 1, 2]), base + np.array([0, 3, 1]), base + np.array([0, 2, 3]),
                        base + np.array([1, 3, 2])])
    return mesh(V, F)


def body_parts_diameter(geometry: coal.CollisionGeometry) -> float:
    """A lower bound [m] on the diameter of the smallest connected part of a body.

    Primitives and convexes are connected: their own diameter (box diagonal, ``2r``, the larger of
    ``2r`` and the length for capsules/cylinders/cones, the longest edge of a triangle, the points'
    spread for convexes). Meshes: the parts are the components of triangles that share a vertex
    (vertices welded by position, as files often repeat them), each bounded below by the largest
    distance between two of its vertices along a coordinate axis or from its first vertex.
    """
    g = geometry
    if isinstance(g, coal.Box):
        return float(2.0 * np.linalg.norm(np.asarray(g.halfSide, dtype=float)))
    if isinstance(g, coal.Sphere):
        return 2.0 * float(g.radius)
    if isinstance(g, (coal.Capsule, coal.Cylinder, coal.Cone)):
        return max(2.0 * float(g.radius), 2.0 * float(g.halfLength))
    if isinstance(g, coal.Ellipsoid):
        return 2.0 * float(np.max(np.asarray(g.radii, dtype=float)))
    if isinstance(g, coal.TriangleP):
        P = np.array([np.asarray(g.a), np.asarray(g.b), np.asarray(g.c)], dtype=float)
        return _spread(P)
    if isinstance(g, coal.ConvexBase):
        return _spread(np.array([np.asarray(p) for p in g.points()], dtype=float))
    if isinstance(g, coal.BVHModelBase):
        V = np.array(g.vertices(), dtype=float).reshape(-1, 3)
        F = np.array([[g.tri_indices(i)[k] for k in range(3)] for i in range(g.num_tris)], dtype=np.int64)
        return min(_spread(V[part]) for part in _groups(V, F))
    raise InvalidGeometryError(f"no part diameter for a {type(g).__name__}")


def _spread(P: np.ndarray) -> float:
    """max(largest axis extent, largest distance from P[0]) ≤ the diameter of any set holding P."""
    if len(P) < 2:
        return 0.0
    return float(max(np.max(P.max(axis=0) - P.min(axis=0)), np.max(np.linalg.norm(P - P[0], axis=1))))


def _groups(V: np.ndarray, F: np.ndarray) -> list[np.ndarray]:
    """Vertex index sets of the mesh's parts: triangle components (:func:`_components`) joined
    when coal's exact mesh distance between them is at most :data:`JOIN_GAP` (module docstring)."""
    parts = _components(V, F)
    if len(parts) == 1:
        return parts
    in_part = np.full(len(V), -1)
    for k, part in enumerate(parts):
        in_part[part] = k
    meshes = []
    for k, part in enumerate(parts):
        tris = F[in_part[F[:, 0]] == k]
        remap = np.full(len(V), -1)
        remap[part] = np.arange(len(part))
        meshes.append(mesh(V[part], remap[tris]))
    parent = list(range(len(parts)))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    identity = coal.Transform3s()
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    for a in range(len(parts)):
        for b in range(a + 1, len(parts)):
            if find(a) == find(b):
                continue
            result.clear()
            coal.distance(meshes[a], identity, meshes[b], identity, request, result)
            if result.min_distance <= JOIN_GAP:
                parent[find(b)] = find(a)
    roots = [find(k) for k in range(len(parts))]
    return [np.concatenate([parts[k] for k in range(len(parts)) if roots[k] == r]) for r in sorted(set(roots))]


def _components(V: np.ndarray, F: np.ndarray) -> list[np.ndarray]:
    """Vertex index sets of the triangle components (triangles sharing a welded vertex)."""
    _, weld = np.unique(V, axis=0, return_inverse=True)
    weld = weld.reshape(-1)
    parent = np.arange(weld.max() + 1)

    def find(x: int) -> int:
        root = x
        while parent[root] != root:
            root = parent[root]
        while parent[x] != root:
            parent[x], x = root, parent[x]
        return root

    for a, b, c in weld[F]:
        ra, rb, rc = find(a), find(b), find(c)
        parent[rb] = ra
        parent[find(rc)] = ra
    used = np.unique(weld[F].reshape(-1))
    roots = np.array([find(int(x)) for x in used])
    out = []
    for r in np.unique(roots):
        welded = used[roots == r]
        out.append(np.nonzero(np.isin(weld, welded))[0])
    return out
