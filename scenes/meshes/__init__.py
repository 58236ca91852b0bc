"""Procedural triangle meshes for the obstacle geometry of the paper's benchmark scenes.

Schwarzer, Saha & Latombe ("Exact Collision Checking of Robot Paths", section 4) evaluate their
segment checker on scenes whose difficulty comes from the obstacles: thin tori (Fig. 1), a thin rod
carried by the robot (Fig. 2), wire cages (Fig. 6), a machine tool, a workshop and a car body with
tens of thousands of triangles (Fig. 7), and stacks of thin lattices (Fig. 8).  The original CAD
models are not available, so this module rebuilds comparable geometry procedurally: same kind of
thinness, same order of triangle counts, so that BVH traversal cost and the "easy to miss thin
obstacle" effect are both reproduced.

Robots are NOT built here (they come from URDF models elsewhere); only the fixed obstacles and the
tools a robot carries (welding gun, thin rod) are.

Conventions
-----------
* Units are metres (lengths) and radians (angles) unless a parameter name says ``_deg``.
* z is up; scene parts stand on the floor plane z = 0 unless stated otherwise.
* Everything is pure numpy and deterministic: there is no randomness at all, so the same arguments
  always give byte-identical ``vertices`` / ``triangles`` arrays (benchmarks must be repeatable).
* Triangles are oriented counter-clockwise seen from outside (right-hand normal points outward) for
  every closed solid; open shells (the car body) are oriented with normals pointing away from the
  enclosed space.  Scene parts are unions of closed solids that may interpenetrate (like a welded
  wire mesh); they are meant for collision/distance queries, not for boolean operations.

Scene parts at their default arguments (triangles; paper's count in brackets)
--------------------------------------------------------------------------------
* ``torus_obstacle()``   6,300   [6,300 each, Fig. 1]
* ``thin_rod()``            28   [Fig. 2]
* ``cage()``             1,480   [Fig. 6; wires 3 mm, 0.2 m gaps]
* ``welding_gun()``        812   [Fig. 6(b), 7(a)]
* ``machine_tool()``    34,666   [34,171, Fig. 7(a)]
* ``workshop()``        73,598   [74,681, Fig. 7(b)]
* ``car_body()``        19,752   [19,668, Fig. 7(c)]
* ``lattice_stack()``    2,016   [Fig. 8; three 5 x 5-hole grids]

Convert to coal with ``m = coal.BVHModelOBBRSS(); m.beginModel(mesh.n_triangles, mesh.n_vertices);
m.addVertices(mesh.vertices); m.addTriangles(mesh.triangles); m.endModel(); m.computeLocalAABB()``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ompl_exact.errors import InvalidGeometryError, InvalidTypeError

__all__ = [
    "Mesh",
    "merge",
    "box",
    "cylinder",
    "torus",
    "revolve",
    "polyline_tube",
    "thin_rod",
    "cage_wire_axes",
    "cage",
    "torus_obstacle",
    "lattice",
    "lattice_stack",
    "welding_gun",
    "welding_gun_tip",
    "machine_tool",
    "workshop",
    "car_body",
    "WORKSHOP_FREE_RADIUS",
    "WORKSHOP_FREE_HEIGHT",
    "WORKSHOP_BASE_RADIUS",
    "WORKSHOP_BASE_HEIGHT",
]

_TWO_PI = 2.0 * np.pi


# ----------------------------------------------------------------------------------------------
# Mesh container
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Mesh:
    """An immutable indexed triangle mesh.

    Attributes
    ----------
    vertices : np.ndarray, shape (n, 3), float64
        Vertex positions in metres.
    triangles : np.ndarray, shape (m, 3), int64
        Vertex indices of each triangle, counter-clockwise seen from outside.

    Both arrays are copied on construction and made read-only, so a Mesh can be shared freely
    (e.g. cached scene geometry) without anyone mutating it behind the cache's back.
    ``eq=False`` because element-wise array comparison has no single truth value.
    """

    vertices: np.ndarray
    triangles: np.ndarray

    def __post_init__(self) -> None:
        v = np.array(self.vertices, dtype=np.float64, copy=True)
        if v.size == 0:
            v = v.reshape(0, 3)
        if v.ndim != 2 or v.shape[1] != 3:
            raise InvalidGeometryError(f"vertices must have shape (n, 3), got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise InvalidGeometryError("vertices must be finite")
        t_in = np.asarray(self.triangles)
        if t_in.size == 0:
            t = np.zeros((0, 3), dtype=np.int64)
        else:
            if not np.issubdtype(t_in.dtype, np.integer):
                raise InvalidTypeError(f"triangles must be an integer array, got dtype {t_in.dtype}")
            t = np.array(t_in, dtype=np.int64, copy=True)
        if t.ndim != 2 or t.shape[1] != 3:
            raise InvalidGeometryError(f"triangles must have shape (m, 3), got {t.shape}")
        if t.size and (t.min() < 0 or t.max() >= v.shape[0]):
            raise InvalidGeometryError("triangle indices out of range [0, n_vertices)")
        v = np.ascontiguousarray(v)
        t = np.ascontiguousarray(t)
        v.setflags(write=False)
        t.setflags(write=False)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "triangles", t)

    @property
    def n_triangles(self) -> int:
        """Number of triangles (the paper's complexity measure)."""
        return int(self.triangles.shape[0])

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return int(self.vertices.shape[0])

    def transformed(self, rotation=None, translation=(0.0, 0.0, 0.0)) -> Mesh:
        """Return a copy moved by the rigid transform ``x -> rotation @ x + translation``.

        Parameters
        ----------
        rotation : array-like (3, 3) or None
            Proper rotation matrix (orthonormal, det +1); None means identity.  Reflections are
            rejected because they would silently turn the triangles inside out.
        translation : array-like (3,)
            Translation in metres.
        """
        t = _vec3(translation, "translation")
        if rotation is None:
            return Mesh(self.vertices + t, self.triangles)
        r = np.asarray(rotation, dtype=np.float64)
        if r.shape != (3, 3) or not np.all(np.isfinite(r)):
            raise InvalidGeometryError("rotation must be a finite 3x3 matrix")
        if not np.allclose(r.T @ r, np.eye(3), atol=1e-9) or np.linalg.det(r) <= 0.0:
            raise InvalidGeometryError("rotation must be a proper rotation matrix (orthonormal, det +1)")
        return Mesh(self.vertices @ r.T + t, self.triangles)


def merge(*meshes: Mesh) -> Mesh:
    """Concatenate meshes into one Mesh (vertex indices are offset; geometry is not fused).

    ``merge()`` with no argument gives an empty mesh.  Units are those of the inputs (metres).
    """
    for m in meshes:
        if not isinstance(m, Mesh):
            raise InvalidTypeError(f"merge() takes Mesh arguments, got {type(m).__name__}")
    if not meshes:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    offsets = np.cumsum([0] + [m.n_vertices for m in meshes[:-1]])
    v = np.concatenate([m.vertices for m in meshes], axis=0)
    t = np.concatenate([m.triangles + o for m, o in zip(meshes, offsets, strict=True)], axis=0)
    return Mesh(v, t)


# ----------------------------------------------------------------------------------------------
# Small geometric helpers (private)
# ----------------------------------------------------------------------------------------------


def _vec3(v, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InvalidGeometryError(f"{name} must be 3 finite numbers, got {v!r}")
    return a


def _positive(x, name: str) -> float:
    x = float(x)
    if not np.isfinite(x) or x <= 0.0:
        raise InvalidGeometryError(f"{name} must be a positive finite number, got {x!r}")
    return x


def _count(n, name: str, minimum: int) -> int:
    if int(n) != n or int(n) < minimum:
        raise InvalidGeometryError(f"{name} must be an integer >= {minimum}, got {n!r}")
    return int(n)


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if n < 1e-15:
        raise InvalidGeometryError("zero-length direction")
    return v / n


def _perp_frame(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors e1, e2 with (e1, e2, d) right-handed orthonormal.

    The helper axis is the world axis least aligned with d, chosen by a fixed rule so that the
    same direction always gives the same frame (determinism).
    """
    d = _unit(d)
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(d)))] = 1.0
    e1 = _unit(np.cross(helper, d))
    e2 = np.cross(d, e1)
    return e1, e2


def _rot(axis, angle: float) -> np.ndarray:
    """Rotation matrix about ``axis`` by ``angle`` radians (Rodrigues)."""
    k = _unit(np.asarray(axis, dtype=np.float64))
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * kx + (1.0 - np.cos(angle)) * (kx @ kx)


def _rz(angle: float) -> np.ndarray:
    return _rot((0.0, 0.0, 1.0), angle)


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Minimal rotation taking unit vector a to unit vector b (a, b not antiparallel)."""
    c = np.cross(a, b)
    s = float(np.linalg.norm(c))
    cosang = float(np.clip(np.dot(a, b), -1.0, 1.0))
    if s < 1e-15:
        return np.eye(3)
    return _rot(c / s, float(np.arctan2(s, cosang)))


def _frame_to(axis) -> np.ndarray:
    """Rotation whose third column is ``axis`` (so local +z maps to axis)."""
    d = _unit(np.asarray(axis, dtype=np.float64))
    e1, e2 = _perp_frame(d)
    return np.column_stack([e1, e2, d])


def _ring_faces(a: int, b: int, n: int) -> np.ndarray:
    """Quads between two rings of n vertices starting at indices a and b (wrapping).

    Orientation follows the grid rule used throughout: normal = d(around) x d(a->b).
    """
    k = np.arange(n, dtype=np.int64)
    k1 = (k + 1) % n
    t1 = np.stack([a + k, a + k1, b + k1], axis=1)
    t2 = np.stack([a + k, b + k1, b + k], axis=1)
    return np.concatenate([t1, t2], axis=0)


def _grid_faces(nu: int, nv: int, wrap_u: bool, wrap_v: bool) -> np.ndarray:
    """Triangles of a (nu x nv) vertex grid indexed ``i * nv + j`` (i along u, j along v).

    Each quad is split along the same diagonal; the normal is d/du x d/dv.
    """
    iu = np.arange(nu if wrap_u else nu - 1, dtype=np.int64)
    jv = np.arange(nv if wrap_v else nv - 1, dtype=np.int64)
    i, j = np.meshgrid(iu, jv, indexing="ij")
    i = i.ravel()
    j = j.ravel()
    i1 = (i + 1) % nu
    j1 = (j + 1) % nv
    a = i * nv + j
    b = i1 * nv + j
    c = i1 * nv + j1
    d = i * nv + j1
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)], axis=0)


def _fan(start: int, n: int, reverse: bool) -> np.ndarray:
    """Fan triangulation of a convex n-gon (vertices start..start+n-1) from its first vertex.

    A fan from a polygon vertex (rather than from an added centre point) keeps every vertex on
    the polygon, so a tube's vertices all lie exactly at its radius.
    """
    k = np.arange(1, n - 1, dtype=np.int64)
    if reverse:
        return np.stack([np.full_like(k, start), start + k + 1, start + k], axis=1)
    return np.stack([np.full_like(k, start), start + k, start + k + 1], axis=1)


def _signed_volume(v: np.ndarray, t: np.ndarray) -> float:
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _box_lh(lo, hi) -> Mesh:
    """Axis-aligned box from its low and high corners (metres)."""
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    return box(hi - lo, (lo + hi) / 2.0)


def _placed(mesh: Mesh, position, yaw: float) -> Mesh:
    return mesh.transformed(_rz(yaw), position)


# ----------------------------------------------------------------------------------------------
# Primitives
# ----------------------------------------------------------------------------------------------


def box(size, center=(0.0, 0.0, 0.0)) -> Mesh:
    """Axis-aligned closed box, 8 vertices and 12 triangles.

    Parameters
    ----------
    size : (3,) full edge lengths along x, y, z in metres (all > 0).
    center : (3,) centre of the box in metres.
    """
    s = _vec3(size, "size")
    if np.any(s <= 0.0):
        raise InvalidGeometryError(f"box size must be positive, got {s}")
    c = _vec3(center, "center")
    bits = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=np.float64)
    v = c + (bits - 0.5) * s
    # Corner i has x-bit i&1, y-bit i&2, z-bit i&4; quads listed CCW seen from outside.
    quads = np.array(
        [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]],
        dtype=np.int64,
    )
    t = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]], axis=0)
    return Mesh(v, t)


def cylinder(p0, p1, radius: float, segments: int = 8, caps: bool = True) -> Mesh:
    """Tube of circular cross-section between two points, in any direction.

    Parameters
    ----------
    p0, p1 : (3,) axis end points in metres (distinct).
    radius : tube radius in metres; every vertex lies exactly at this distance from the axis.
    segments : number of sides of the polygonal cross-section (>= 3).
    caps : close both ends (fan-triangulated flat caps) so the tube is a watertight solid.

    Returns 2*segments triangles without caps, 4*segments - 4 with caps.
    """
    a = _vec3(p0, "p0")
    b = _vec3(p1, "p1")
    r = _positive(radius, "radius")
    n = _count(segments, "segments", 3)
    axis = b - a
    if np.linalg.norm(axis) < 1e-12:
        raise InvalidGeometryError("cylinder end points coincide")
    e1, e2 = _perp_frame(axis)
    th = _TWO_PI * np.arange(n) / n
    ring = r * (np.cos(th)[:, None] * e1 + np.sin(th)[:, None] * e2)
    v = np.concatenate([a + ring, b + ring], axis=0)
    faces = [_ring_faces(0, n, n)]
    if caps:
        faces += [_fan(0, n, reverse=True), _fan(n, n, reverse=False)]
    return Mesh(v, np.concatenate(faces, axis=0))


def torus(
    major_radius: float,
    minor_radius: float,
    n_major: int,
    n_minor: int,
    center=(0.0, 0.0, 0.0),
    axis=(0.0, 0.0, 1.0),
) -> Mesh:
    """Closed torus: 2 * n_major * n_minor triangles.

    Parameters
    ----------
    major_radius : distance from the centre to the tube axis in metres.
    minor_radius : tube radius in metres (0 < minor_radius < major_radius).
    n_major : segments around the symmetry axis (>= 3).
    n_minor : segments around the tube (>= 3).
    center : (3,) centre in metres.
    axis : (3,) symmetry axis (the ring lies in the plane normal to it).
    """
    big = _positive(major_radius, "major_radius")
    small = _positive(minor_radius, "minor_radius")
    if small >= big:
        raise InvalidGeometryError("minor_radius must be smaller than major_radius")
    nu = _count(n_major, "n_major", 3)
    nv = _count(n_minor, "n_minor", 3)
    u = _TWO_PI * np.arange(nu) / nu
    w = _TWO_PI * np.arange(nv) / nv
    uu, ww = np.meshgrid(u, w, indexing="ij")
    rho = big + small * np.cos(ww)
    local = np.stack([rho * np.cos(uu), rho * np.sin(uu), small * np.sin(ww)], axis=-1).reshape(-1, 3)
    # d/du x d/dw points away from the tube axis for this parametrisation.
    t = _grid_faces(nu, nv, True, True)
    return Mesh(local, t).transformed(_frame_to(axis), center)


def revolve(profile, segments: int = 32, base=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0)) -> Mesh:
    """Closed solid of revolution (turned parts: spindles, nozzles, bottles, knobs).

    Parameters
    ----------
    profile : sequence of (r, h) pairs in metres: radius from the axis (>= 0) and height along the
        axis.  End points with r > 0 are closed by flat discs; r == 0 is allowed only at the two
        ends (poles).  Either direction of traversal is accepted.  Consecutive points must differ.
    segments : number of sides around the axis (>= 3).
    base : (3,) point on the axis where h = 0, in metres.
    axis : (3,) direction of increasing h.
    """
    p = np.asarray(profile, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2 or not np.all(np.isfinite(p)):
        raise InvalidGeometryError("profile must be a sequence of at least two finite (r, h) pairs")
    n = _count(segments, "segments", 3)
    if np.any(p[:, 0] < 0.0):
        raise InvalidGeometryError("profile radii must be >= 0")
    # Closing the ends with a disc is the same as extending the profile to the axis.
    if p[0, 0] > 0.0:
        p = np.vstack([[0.0, p[0, 1]], p])
    if p[-1, 0] > 0.0:
        p = np.vstack([p, [0.0, p[-1, 1]]])
    if len(p) < 3 or np.any(p[1:-1, 0] <= 0.0):
        raise InvalidGeometryError("profile must leave the axis, and may touch it only at its ends")
    if np.any(np.linalg.norm(np.diff(p, axis=0), axis=1) < 1e-12):
        raise InvalidGeometryError("consecutive profile points coincide")
    th = _TWO_PI * np.arange(n) / n
    ct, st = np.cos(th), np.sin(th)
    rings = p[1:-1]
    ring_v = np.stack(
        [rings[:, 0:1] * ct, rings[:, 0:1] * st, np.broadcast_to(rings[:, 1:2], (len(rings), n))], axis=-1
    ).reshape(-1, 3)
    pole0 = np.array([[0.0, 0.0, p[0, 1]]])
    pole1 = np.array([[0.0, 0.0, p[-1, 1]]])
    v = np.concatenate([pole0, ring_v, pole1], axis=0)
    nr = len(rings)
    k = np.arange(n, dtype=np.int64)
    k1 = (k + 1) % n
    faces = [np.stack([np.zeros(n, dtype=np.int64), 1 + k1, 1 + k], axis=1)]
    for i in range(nr - 1):
        faces.append(_ring_faces(1 + i * n, 1 + (i + 1) * n, n))
    last = 1 + (nr - 1) * n
    pole_last = 1 + nr * n
    faces.append(np.stack([last + k, last + k1, np.full(n, pole_last, dtype=np.int64)], axis=1))
    t = np.concatenate(faces, axis=0)
    # The grid rule gives outward normals when the profile runs "up the outside"; a profile given
    # the other way round produces a negative volume, which a flip of every triangle repairs.
    if _signed_volume(v, t) < 0.0:
        t = t[:, ::-1]
    return Mesh(v, np.ascontiguousarray(t)).transformed(_frame_to(axis), base)


def _fillet_polyline(points: np.ndarray, bend_radius: float, bend_segments: int) -> np.ndarray:
    """Replace every corner of a polyline by a circular arc of the given radius.

    Real pipes and torch necks are bent, not mitred; sampling the arc keeps each mitre joint of the
    tube small so the tube stays a valid (non self-intersecting) solid.
    """
    d = np.diff(points, axis=0)
    lengths = np.linalg.norm(d, axis=1)
    dirs = d / lengths[:, None]
    out = [points[0]]
    tangent = np.zeros(len(points))  # tangent length used at each corner
    for k in range(1, len(points) - 1):
        a, b = dirs[k - 1], dirs[k]
        cosphi = float(np.clip(np.dot(a, b), -1.0, 1.0))
        phi = float(np.arccos(cosphi))
        if phi < 1e-9:
            continue
        if phi > np.pi - 1e-6:
            raise InvalidGeometryError("polyline reverses direction; cannot bend it")
        tangent[k] = bend_radius * np.tan(phi / 2.0)
    for k in range(len(lengths)):
        if tangent[k] + tangent[k + 1] > lengths[k] + 1e-12:
            raise InvalidGeometryError(
                f"polyline segment {k} (length {lengths[k]:.4g} m) is too short for bend radius "
                f"{bend_radius:.4g} m"
            )
    for k in range(1, len(points) - 1):
        if tangent[k] == 0.0:
            out.append(points[k])
            continue
        a, b = dirs[k - 1], dirs[k]
        phi = float(np.arccos(np.clip(np.dot(a, b), -1.0, 1.0)))
        t1 = points[k] - a * tangent[k]
        inward = _unit(b - a * np.dot(a, b))
        centre = t1 + bend_radius * inward
        kaxis = _unit(np.cross(a, b))
        for s in np.linspace(0.0, phi, bend_segments + 1):
            out.append(centre + _rot(kaxis, s) @ (t1 - centre))
    out.append(points[-1])
    out = np.asarray(out)
    # Drop points that coincide with their predecessor (arc ends meeting segment ends exactly).
    keep = np.concatenate([[True], np.linalg.norm(np.diff(out, axis=0), axis=1) > 1e-12])
    return out[keep]


def polyline_tube(
    points,
    radius: float,
    segments: int = 8,
    bend_radius: float = 0.0,
    bend_segments: int = 6,
) -> Mesh:
    """Thin closed tube of constant radius along a polyline (pipes, hoses, torch necks).

    Parameters
    ----------
    points : (k, 3) polyline vertices in metres, k >= 2, consecutive points distinct.
    radius : tube radius in metres.
    segments : sides of the polygonal cross-section (>= 3).
    bend_radius : if > 0, every corner is replaced by a circular arc of this centre-line radius
        in metres (must exceed ``radius``), sampled with ``bend_segments`` pieces.  With 0 the
        corners are mitred (fine for gentle bends).
    bend_segments : pieces per arc when ``bend_radius`` > 0.

    The cross-section frame is parallel-transported along the path (no twist) and the rings at
    the corners lie in the mitre (bisector) planes, so consecutive rings share exact straight
    generators.  Both ends are closed by flat caps; all vertices lie at ``radius`` from the path.
    Raises InvalidGeometryError (a ValueError) when a bend is too sharp for the radius (the tube would fold on itself).
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 2 or not np.all(np.isfinite(p)):
        raise InvalidGeometryError("points must be a (k, 3) array of finite coordinates with k >= 2")
    r = _positive(radius, "radius")
    n = _count(segments, "segments", 3)
    if np.any(np.linalg.norm(np.diff(p, axis=0), axis=1) < 1e-12):
        raise InvalidGeometryError("consecutive polyline points coincide")
    if bend_radius:
        rb = _positive(bend_radius, "bend_radius")
        if rb <= r:
            raise InvalidGeometryError("bend_radius must exceed the tube radius")
        p = _fillet_polyline(p, rb, _count(bend_segments, "bend_segments", 1))
    seg = np.diff(p, axis=0)
    dirs = seg / np.linalg.norm(seg, axis=1)[:, None]
    e1, e2 = _perp_frame(dirs[0])
    th = _TWO_PI * np.arange(n) / n
    ct, st = np.cos(th)[:, None], np.sin(th)[:, None]
    rings = [p[0] + r * (ct * e1 + st * e2)]
    for k in range(1, len(p) - 1):
        d_in, d_out = dirs[k - 1], dirs[k]
        if np.dot(d_in, d_out) < -0.5:
            raise InvalidGeometryError(f"bend at polyline point {k} exceeds 120 degrees")
        c = ct * e1 + st * e2
        normal = _unit(d_in + d_out)
        # Slide each circle point along the incoming direction onto the bisector plane.
        shift = -r * (c @ normal) / float(np.dot(d_in, normal))
        rings.append(p[k] + r * c + shift[:, None] * d_in)
        rot = _rotation_between(d_in, d_out)
        e1, e2 = rot @ e1, rot @ e2
    rings.append(p[-1] + r * (ct * e1 + st * e2))
    rings = np.asarray(rings)
    gen = np.einsum("kij,kj->ki", np.diff(rings, axis=0), dirs)
    if np.any(gen <= 1e-9):
        raise InvalidGeometryError("tube folds on itself: bend too sharp for this radius / segment length")
    nk = len(rings)
    faces = [_ring_faces(i * n, (i + 1) * n, n) for i in range(nk - 1)]
    faces += [_fan(0, n, reverse=True), _fan((nk - 1) * n, n, reverse=False)]
    return Mesh(rings.reshape(-1, 3), np.concatenate(faces, axis=0))


def _prism(profile_xy, z0: float, z1: float) -> Mesh:
    """Closed prism of a convex (star-shaped about its centroid) profile between heights z0 < z1."""
    q = np.asarray(profile_xy, dtype=np.float64)
    area2 = np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1])
    if area2 < 0.0:
        q = q[::-1]  # make it counter-clockwise so the side walls face outward
    n = len(q)
    c = q.mean(axis=0)
    bottom = np.column_stack([q, np.full(n, z0)])
    top = np.column_stack([q, np.full(n, z1)])
    v = np.concatenate([bottom, top, [[c[0], c[1], z0], [c[0], c[1], z1]]], axis=0)
    k = np.arange(n, dtype=np.int64)
    k1 = (k + 1) % n
    cb, ctp = 2 * n, 2 * n + 1
    faces = [
        _ring_faces(0, n, n),
        np.stack([np.full(n, cb), k1, k], axis=1),
        np.stack([np.full(n, ctp), n + k, n + k1], axis=1),
    ]
    return Mesh(v, np.concatenate(faces, axis=0))


def _rounded_rect(sx: float, sy: float, r: float, n_corner: int, cx: float = 0.0, cy: float = 0.0):
    """Counter-clockwise outline of a rectangle with rounded corners (fillet radius r)."""
    if not 0.0 < r < min(sx, sy) / 2.0:
        raise InvalidGeometryError("corner radius must be positive and below half the smaller side")
    hx, hy = sx / 2.0 - r, sy / 2.0 - r
    pts = []
    for q, (ox, oy) in enumerate([(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)]):
        a = np.linspace(q * np.pi / 2, (q + 1) * np.pi / 2, n_corner + 1)
        pts.append(np.column_stack([cx + ox + r * np.cos(a), cy + oy + r * np.sin(a)]))
    return np.concatenate(pts, axis=0)


def _rounded_block(lo, hi, r: float, n_corner: int) -> Mesh:
    """Box whose four vertical edges are filleted with radius r (cast/welded machine parts)."""
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    prof = _rounded_rect(hi[0] - lo[0], hi[1] - lo[1], r, n_corner, (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2)
    return _prism(prof, lo[2], hi[2])


def _plate_with_holes(xs, ys, solid: np.ndarray, thickness: float) -> Mesh:
    """Watertight plate on a rectilinear grid: cell (i, j) is material where ``solid[i, j]``.

    The plate spans z in [0, thickness].  Top/bottom faces and the walls of every hole share the
    grid vertices, so there are no T-junctions and every edge belongs to exactly two triangles --
    provided no two holes touch only at a corner (callers guarantee that).
    """
    xs = np.asarray(xs, dtype=np.float64)
    ys = np.asarray(ys, dtype=np.float64)
    nx, ny = len(xs), len(ys)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    layer = np.column_stack([gx.ravel(), gy.ravel()])
    v = np.concatenate(
        [np.column_stack([layer, np.zeros(nx * ny)]), np.column_stack([layer, np.full(nx * ny, thickness)])]
    )
    top = nx * ny

    def vid(i, j, lay):
        return lay * top + i * ny + j

    ci, cj = np.nonzero(solid)
    a, b, c, d = vid(ci, cj, 1), vid(ci + 1, cj, 1), vid(ci + 1, cj + 1, 1), vid(ci, cj + 1, 1)
    faces = [np.stack([a, b, c], 1), np.stack([a, c, d], 1)]
    a, b, c, d = vid(ci, cj, 0), vid(ci + 1, cj, 0), vid(ci + 1, cj + 1, 0), vid(ci, cj + 1, 0)
    faces += [np.stack([a, c, b], 1), np.stack([a, d, c], 1)]
    pad = np.zeros((solid.shape[0] + 2, solid.shape[1] + 2), dtype=bool)
    pad[1:-1, 1:-1] = solid
    # Walls at x = xs[i] between padded cells (i, j) [left] and (i + 1, j) [right].
    left, right = pad[:-1, 1:-1], pad[1:, 1:-1]
    for mask, sign in ((left & ~right, 1), (right & ~left, -1)):
        i, j = np.nonzero(mask)
        q = [vid(i, j, 0), vid(i, j + 1, 0), vid(i, j + 1, 1), vid(i, j, 1)]  # normal +x
        if sign < 0:
            q = q[::-1]
        faces += [np.stack([q[0], q[1], q[2]], 1), np.stack([q[0], q[2], q[3]], 1)]
    # Walls at y = ys[j] between padded cells (i, j) [below] and (i, j + 1) [above].
    below, above = pad[1:-1, :-1], pad[1:-1, 1:]
    for mask, sign in ((below & ~above, 1), (above & ~below, -1)):
        i, j = np.nonzero(mask)
        q = [vid(i + 1, j, 0), vid(i, j, 0), vid(i, j, 1), vid(i + 1, j, 1)]  # normal +y
        if sign < 0:
            q = q[::-1]
        faces += [np.stack([q[0], q[1], q[2]], 1), np.stack([q[0], q[2], q[3]], 1)]
    t = np.concatenate(faces, axis=0).astype(np.int64)
    # Remove grid vertices that only sit inside holes (keeps the BVH vertex buffer tight).
    used, inverse = np.unique(t, return_inverse=True)
    return Mesh(v[used], inverse.reshape(t.shape).astype(np.int64))


def _panel(size_u: float, size_v: float, thickness: float, openings=()) -> Mesh:
    """Flat panel [0, size_u] x [0, size_v] x [0, thickness] with rectangular openings.

    ``openings`` are (u0, u1, v0, v1) rectangles in panel coordinates (metres); they must lie
    inside the panel and must not touch each other.
    """
    us = {0.0, float(size_u)}
    vs = {0.0, float(size_v)}
    for u0, u1, v0, v1 in openings:
        if not (0.0 < u0 < u1 < size_u and 0.0 < v0 < v1 < size_v):
            raise InvalidGeometryError(f"opening {(u0, u1, v0, v1)} is not strictly inside the panel")
        us.update((float(u0), float(u1)))
        vs.update((float(v0), float(v1)))
    us = np.array(sorted(us))
    vs = np.array(sorted(vs))
    cu = (us[:-1] + us[1:]) / 2.0
    cv = (vs[:-1] + vs[1:]) / 2.0
    solid = np.ones((len(cu), len(cv)), dtype=bool)
    for u0, u1, v0, v1 in openings:
        solid &= ~(((cu > u0) & (cu < u1))[:, None] & ((cv > v0) & (cv < v1))[None, :])
    return _plate_with_holes(us, vs, solid, thickness)


def _placed_panel(origin, e_u, e_v, size_u, size_v, thickness, openings=()) -> Mesh:
    """Panel whose local u, v axes map to world directions e_u, e_v (thickness along e_u x e_v)."""
    e_u = _unit(np.asarray(e_u, dtype=np.float64))
    e_v = _unit(np.asarray(e_v, dtype=np.float64))
    rot = np.column_stack([e_u, e_v, np.cross(e_u, e_v)])
    return _panel(size_u, size_v, thickness, openings).transformed(rot, origin)


# ----------------------------------------------------------------------------------------------
# Simple scene parts: rod, cage, tori, lattices, welding gun
# ----------------------------------------------------------------------------------------------


def thin_rod(length: float = 1.0, radius: float = 0.005, segments: int = 8) -> Mesh:
    """Long thin closed rod along +z from the origin (the tool carried in the paper's Fig. 2).

    Parameters
    ----------
    length : rod length in metres (from z = 0 to z = length).
    radius : rod radius in metres.
    segments : sides of the cross-section.  4*segments - 4 triangles (28 by default).
    """
    return cylinder((0.0, 0.0, 0.0), (0.0, 0.0, _positive(length, "length")), radius, segments, caps=True)


def _cage_divisions(size, spacing: float):
    s = _vec3(size, "size")
    if np.any(s <= 0.0):
        raise InvalidGeometryError("cage size must be positive")
    sp = _positive(spacing, "spacing")
    # Use a whole number of gaps per side so wires sit on the corners; the actual pitch is
    # size / n, the closest to ``spacing`` that fits (equal to it for the defaults).
    n = np.maximum(1, np.round(s / sp).astype(int))
    return s, n


def cage_wire_axes(size=(1.6, 1.6, 1.4), spacing: float = 0.2, roof: bool = True) -> np.ndarray:
    """Axis segments of the wires of :func:`cage`, shape (k, 2, 3), metres.

    Order: vertical wires (around the perimeter), then the horizontal rings (four straight wires
    per height, bottom to top), then the roof grid (x-direction wires, then y-direction wires).
    ``cage()`` builds wire i from ``axes[i]``, so vertices ``[i*2*segments, (i+1)*2*segments)``
    of the cage mesh belong to wire i (useful to model each wire as a separate obstacle, as the
    paper does, or to check radii).
    """
    s, n = _cage_divisions(size, spacing)
    hx, hy, h = s[0] / 2.0, s[1] / 2.0, s[2]
    xs = np.linspace(-hx, hx, n[0] + 1)
    ys = np.linspace(-hy, hy, n[1] + 1)
    # Perimeter posts counter-clockwise, each corner once.
    posts = (
        [(x, -hy) for x in xs[:-1]]
        + [(hx, y) for y in ys[:-1]]
        + [(x, hy) for x in xs[::-1][:-1]]
        + [(-hx, y) for y in ys[::-1][:-1]]
    )
    axes = [((x, y, 0.0), (x, y, h)) for (x, y) in posts]
    for z in np.linspace(0.0, h, n[2] + 1)[1:]:
        axes += [
            ((-hx, -hy, z), (hx, -hy, z)),
            ((hx, -hy, z), (hx, hy, z)),
            ((hx, hy, z), (-hx, hy, z)),
            ((-hx, hy, z), (-hx, -hy, z)),
        ]
    if roof:
        axes += [((-hx, y, h), (hx, y, h)) for y in ys[1:-1]]
        axes += [((x, -hy, h), (x, hy, h)) for x in xs[1:-1]]
    return np.asarray(axes, dtype=np.float64)


def cage(
    size=(1.6, 1.6, 1.4),
    spacing: float = 0.2,
    wire_radius: float = 0.003,
    segments: int = 6,
    roof: bool = True,
) -> Mesh:
    """Box-shaped wire cage around the origin (paper Fig. 6), one merged Mesh.

    Parameters
    ----------
    size : (3,) cage extent in metres: x and y centred on the origin, z from the floor (0) up.
    spacing : wire pitch in metres (gap between wire axes); each side is divided into a whole
        number of gaps (round(side / spacing)).  A robot at the origin works inside and can
        reach out through the gaps.
    wire_radius : wire radius in metres (default 3 mm); must be below spacing / 4 so gaps stay open.
    segments : sides of each wire's cross-section.
    roof : add a roof grid with the same pitch.

    Wires are closed cylinders that interpenetrate at crossings, like welded mesh.  Each wire has
    4*segments - 4 triangles; the default cage has 74 wires (1,480 triangles).  See
    :func:`cage_wire_axes` for the wire layout.
    """
    r = _positive(wire_radius, "wire_radius")
    if r >= spacing / 4.0:
        raise InvalidGeometryError("wire_radius must be below spacing / 4")
    axes = cage_wire_axes(size, spacing, roof)
    return merge(*[cylinder(a, b, r, segments, caps=True) for a, b in axes])


def torus_obstacle(
    major_radius: float = 0.25,
    minor_radius: float = 0.01,
    n_major: int = 105,
    n_minor: int = 30,
    center=(0.0, 0.0, 0.0),
    axis=(0.0, 0.0, 1.0),
) -> Mesh:
    """Thin torus obstacle of the paper's Fig. 1 (6,300 triangles at the defaults).

    Parameters
    ----------
    major_radius : ring radius in metres (0.25 m).
    minor_radius : tube radius in metres (1 cm: thin, so coarse sampling misses it).
    n_major, n_minor : tessellation; 2 * n_major * n_minor triangles (105 * 30 * 2 = 6,300).
    center : (3,) centre in metres.
    axis : (3,) symmetry axis; default z, so a linkage standing on the floor threads through it.
    """
    return torus(major_radius, minor_radius, n_major, n_minor, center, axis)


def lattice(
    width: float = 1.0,
    height: float = 1.0,
    holes=(5, 5),
    bar_width: float = 0.03,
    thickness: float = 0.01,
    center=(0.0, 0.0, 0.0),
) -> Mesh:
    """Thin flat grid (plate with rectangular holes) in a horizontal plane, paper Fig. 8.

    Parameters
    ----------
    width : extent along x in metres.
    height : extent along y in metres (the plate lies in the xy plane).
    holes : (nx, ny) number of holes along x and y.
    bar_width : width of the bars between and around the holes in metres.  Hole size is
        (width - (nx + 1) * bar_width) / nx along x (likewise along y); it must be positive.
    thickness : plate thickness along z in metres.
    center : (3,) centre of the plate in metres (the plate spans center.z +- thickness / 2).

    The plate is one watertight solid (not overlapping bars).  Triangles:
    4*((2nx+1)(2ny+1) - nx*ny) + 8*nx*ny + 4*(2nx+1) + 4*(2ny+1); 672 for the defaults.
    """
    w = _positive(width, "width")
    h = _positive(height, "height")
    nx, ny = (_count(holes[0], "holes[0]", 1), _count(holes[1], "holes[1]", 1))
    b = _positive(bar_width, "bar_width")
    t = _positive(thickness, "thickness")
    c = _vec3(center, "center")
    hole_x = (w - (nx + 1) * b) / nx
    hole_y = (h - (ny + 1) * b) / ny
    if hole_x <= 0.0 or hole_y <= 0.0:
        raise InvalidGeometryError("bars too wide: no room left for the holes")

    def coords(n, hole, extent):
        steps = np.tile([b, hole], n)
        return np.concatenate([[0.0], np.cumsum(np.append(steps, b))]) - extent / 2.0

    xs, ys = coords(nx, hole_x, w), coords(ny, hole_y, h)
    i, j = np.meshgrid(np.arange(2 * nx + 1), np.arange(2 * ny + 1), indexing="ij")
    solid = ~((i % 2 == 1) & (j % 2 == 1))
    plate = _plate_with_holes(xs, ys, solid, t)
    return plate.transformed(None, c - np.array([0.0, 0.0, t / 2.0]))


def lattice_stack(
    levels=(0.3, 0.6, 0.9),
    width: float = 1.0,
    height: float = 1.0,
    holes=(5, 5),
    bar_width: float = 0.03,
    thickness: float = 0.01,
    offsets=None,
) -> Mesh:
    """Several parallel horizontal lattices (paper Fig. 8), merged into one Mesh.

    Parameters
    ----------
    levels : heights z in metres of the plates' mid-planes.
    width, height, holes, bar_width, thickness : as in :func:`lattice` (metres).
    offsets : optional per-level (dx, dy) shifts in metres, so that holes of successive grids
        need not line up (a threaded linkage then has to bend).  Default: all centred on the z axis.
    """
    levels = [float(z) for z in levels]
    if not levels:
        raise InvalidGeometryError("levels must not be empty")
    if offsets is None:
        offsets = [(0.0, 0.0)] * len(levels)
    if len(offsets) != len(levels):
        raise InvalidGeometryError("offsets must have one (dx, dy) per level")
    plates = [
        lattice(width, height, holes, bar_width, thickness, (float(dx), float(dy), z))
        for z, (dx, dy) in zip(levels, offsets, strict=True)
    ]
    return merge(*plates)


_NOZZLE_LENGTH = 0.058  # m, gas nozzle + protruding contact tip, from the end of the neck
_WIRE_STICK_OUT = 0.015  # m, welding wire beyond the contact tip (the tool centre point)


def _welding_gun_geometry(torch_length, bend_deg, tube_radius):
    tl = _positive(torch_length, "torch_length")
    tr = _positive(tube_radius, "tube_radius")
    bend = np.deg2rad(float(bend_deg))
    if not 0.0 <= bend < np.deg2rad(90.0):
        raise InvalidGeometryError("bend_deg must be in [0, 90)")
    mount_top = 0.13  # flange + insulator + collision sensor + clamp stack height
    straight = 0.55 * tl
    tail = tl - straight
    bend_radius = max(4.0 * tr, 0.04)
    if bend > 0 and bend_radius * np.tan(bend / 2.0) > min(straight, tail) - 1e-3:
        raise InvalidGeometryError("torch_length too short for the bend")
    p0 = np.array([0.0, 0.0, mount_top - 0.02])  # the neck starts inside the clamp block
    corner = np.array([0.0, 0.0, mount_top + straight])
    direction = np.array([np.sin(bend), 0.0, np.cos(bend)])
    end = corner + tail * direction
    return p0, corner, end, direction, bend_radius


def welding_gun(
    torch_length: float = 0.30,
    bend_deg: float = 45.0,
    tube_radius: float = 0.01,
    segments: int = 16,
) -> Mesh:
    """Arc-welding gun in the tool's local frame (paper Fig. 6(b), 7(a)), ~800 triangles.

    The mount (robot flange side) is at the origin, face on the plane z = 0: a flange disc, an
    insulating block, a collision-sensor body and a clamp (z from 0 to 0.13 m).  The torch neck, a
    thin tube of ``tube_radius`` (default 10 mm), leaves the clamp along +z, bends by ``bend_deg``
    towards +x and ends in a tapered gas nozzle with a contact tip.  See :func:`welding_gun_tip`
    for the tool centre point.

    Parameters
    ----------
    torch_length : length of the neck centre line beyond the clamp, metres (straight + bent part).
    bend_deg : bend angle of the neck in degrees, [0, 90).
    tube_radius : radius of the neck tube in metres (8-12 mm is typical).
    segments : sides of the neck and nozzle cross-sections (mount parts use 2x this).
    """
    n = _count(segments, "segments", 6)
    p0, corner, end, direction, bend_radius = _welding_gun_geometry(torch_length, bend_deg, tube_radius)
    tr = float(tube_radius)
    parts = [
        cylinder((0, 0, 0), (0, 0, 0.012), 0.045, 2 * n),  # ISO flange adaptor
        box((0.07, 0.07, 0.03), (0.0, 0.0, 0.027)),  # insulating block
        cylinder((0, 0, 0.042), (0, 0, 0.09), 0.032, 2 * n),  # collision sensor
        box((0.05, 0.045, 0.04), (0.0, 0.0, 0.11)),  # torch clamp
    ]
    path = np.array([p0, corner, end]) if bend_deg > 0 else np.array([p0, end])
    parts.append(
        polyline_tube(path, tr, n, bend_radius=bend_radius if bend_deg > 0 else 0.0, bend_segments=8)
    )
    # Gas nozzle (tapered), then the protruding contact tip; profile in (r, h) along the end tangent.
    nozzle = [
        (tr * 1.05, -0.01),
        (tr * 1.35, 0.0),
        (tr * 1.35, 0.03),
        (tr * 0.85, 0.05),
        (0.0025, 0.05),
        (0.0025, _NOZZLE_LENGTH),
    ]
    parts.append(revolve(nozzle, n, base=end, axis=direction))
    return merge(*parts)


def welding_gun_tip(torch_length: float = 0.30, bend_deg: float = 45.0, tube_radius: float = 0.01):
    """Tool centre point of :func:`welding_gun` with the same arguments.

    Returns ``(point, direction)``: the wire tip in metres in the gun's local frame (contact tip
    end + 15 mm wire stick-out) and the unit direction in which the torch points there.
    """
    _, _, end, direction, _ = _welding_gun_geometry(torch_length, bend_deg, tube_radius)
    return end + (_NOZZLE_LENGTH + _WIRE_STICK_OUT) * direction, direction.copy()


# ----------------------------------------------------------------------------------------------
# Reusable detailed parts for the large scenes (private)
# ----------------------------------------------------------------------------------------------


def _bellows(lo, hi, axis: int, folds: int) -> Mesh:
    """Pleated way cover between corners lo and hi: alternating tall/short thin plates along axis."""
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    edges = np.linspace(lo[axis], hi[axis], 2 * folds + 1)
    parts = []
    for k in range(2 * folds):
        a, b = lo.copy(), hi.copy()
        a[axis], b[axis] = edges[k], edges[k + 1]
        if k % 2:
            # Recessed pleat (fold valley): narrower sideways and lower on top, but still resting
            # on the same base so the cover stays one continuous obstacle.
            inset = 0.15 * (hi - lo)
            for ax in range(3):
                if ax != axis:
                    if ax != 2:
                        a[ax] += inset[ax]
                    b[ax] -= inset[ax]
        parts.append(_box_lh(a, b))
    return merge(*parts)


def _servo_motor(flange_center, axis, seg: int, size: float = 0.13, length: float = 0.22) -> Mesh:
    """Servo motor: square flange, round body with fins-like steps, encoder cap and connector."""
    d = _unit(np.asarray(axis, dtype=np.float64))
    rot = _frame_to(d)
    c = np.asarray(flange_center, dtype=np.float64)
    r = 0.42 * size
    body = revolve(
        [
            (r * 0.9, 0.0),
            (r, 0.02),
            (r, 0.35 * length),
            (r * 0.95, 0.37 * length),
            (r, 0.39 * length),
            (r, 0.75 * length),
            (r * 0.95, 0.77 * length),
            (r, 0.79 * length),
            (r, length),
            (r * 0.8, length + 0.02),
            (r * 0.8, length + 0.05),
            (r * 0.6, length + 0.06),
        ],
        seg,
        base=c,
        axis=d,
    )
    flange = box((size, size, 0.02), (0, 0, -0.01)).transformed(rot, c)
    connector = cylinder(
        c + d * 0.6 * length + rot[:, 0] * r * 0.8,
        c + d * 0.6 * length + rot[:, 0] * (r + 0.05),
        0.018,
        max(8, seg // 2),
    )
    return merge(body, flange, connector)


def _handwheel(center, axis, radius: float, seg: int, spokes: int = 3) -> Mesh:
    """Handwheel: rim torus, hub, spokes and a revolving handle (machine tools, valves)."""
    d = _unit(np.asarray(axis, dtype=np.float64))
    c = np.asarray(center, dtype=np.float64)
    rot = _frame_to(d)
    rim_r = max(0.006, 0.08 * radius)
    parts = [
        torus(radius, rim_r, seg, max(6, seg // 3), c, d),
        cylinder(c - d * 0.02, c + d * 0.02, 0.25 * radius, max(8, seg // 2)),
    ]
    for k in range(spokes):
        a = _TWO_PI * k / spokes
        radial = rot[:, 0] * np.cos(a) + rot[:, 1] * np.sin(a)
        parts.append(cylinder(c + radial * 0.2 * radius, c + radial * (radius - 0.5 * rim_r), 0.6 * rim_r, 8))
    # Handle knob on the rim, sticking out along the axis.
    kp = c + rot[:, 0] * radius
    parts.append(
        revolve([(rim_r, 0.0), (1.5 * rim_r, 0.4 * radius), (rim_r, 0.8 * radius)], max(8, seg // 2), kp, d)
    )
    return merge(*parts)


def _pipe_run(points, radius: float, seg: int, bend_radius: float, flange_every: float = 0.0) -> Mesh:
    """Pipe along a polyline with real bends and optional flange pairs every ``flange_every`` m."""
    pts = np.asarray(points, dtype=np.float64)
    parts = [polyline_tube(pts, radius, seg, bend_radius=bend_radius, bend_segments=6)]
    if flange_every > 0:
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            d = b - a
            L = float(np.linalg.norm(d))
            d = d / L
            # Stay clear of the bends: flanges only where the pipe is straight.
            usable = L - 2.0 * bend_radius - 0.1
            if usable <= 0:
                continue
            count = int(usable // flange_every)
            for s in (np.arange(count) + 0.5) * (usable / max(count, 1)):
                p = a + d * (bend_radius + 0.05 + s)
                parts.append(cylinder(p - d * 0.012, p + d * 0.012, 1.7 * radius, seg))
    return merge(*parts)


def _pipe_clamp(center, pipe_axis, wall_normal, radius: float, seg: int) -> Mesh:
    """U-bolt pipe clamp: a bent rod around the pipe plus a base plate on the wall side."""
    c = np.asarray(center, dtype=np.float64)
    a = _unit(np.asarray(pipe_axis, dtype=np.float64))
    w = _unit(np.asarray(wall_normal, dtype=np.float64))  # from the pipe towards the wall
    s = np.cross(a, w)
    rr = radius + 0.006
    arc = [c + w * rr * 1.6 + s * rr]
    arc += [c + rr * (np.cos(t) * s - np.sin(t) * w) for t in np.linspace(0.0, np.pi, 9)]
    arc += [c + w * rr * 1.6 - s * rr]
    u = polyline_tube(np.array(arc), 0.004, 6)
    plate_c = c + w * (rr * 1.6 + 0.006)
    rot = np.column_stack([s, a, w])
    plate = box((2.8 * rr, 0.04, 0.012), (0, 0, 0)).transformed(rot, plate_c)
    return merge(u, plate)


def _loc_line_hose(points, seg: int, element: float = 0.022) -> Mesh:
    """Segmented coolant hose ("loc-line"): ball-and-socket elements spaced along a bent path."""
    path = _fillet_polyline(np.asarray(points, dtype=np.float64), 0.06, 8)
    d = np.diff(path, axis=0)
    L = np.linalg.norm(d, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(L)])
    prof = [
        (0.004, 0.0),
        (0.008, 0.002),
        (0.0095, 0.007),
        (0.009, 0.012),
        (0.0065, 0.016),
        (0.0055, 0.020),
        (0.0065, element + 0.002),
        (0.003, element + 0.003),
    ]
    parts = []
    for s in np.arange(0.0, cum[-1] - element, element):
        k = min(int(np.searchsorted(cum, s, side="right")) - 1, len(L) - 1)
        p = path[k] + d[k] / L[k] * (s - cum[k])
        parts.append(revolve(prof, seg, base=p, axis=d[k]))
    # Round nozzle at the end.
    parts.append(revolve([(0.006, 0.0), (0.004, 0.03), (0.002, 0.035)], seg, base=path[-1], axis=d[-1]))
    return merge(*parts)


def _drag_chain(points, width: float, link: float = 0.045) -> Mesh:
    """Cable drag chain: box links placed along a bent path, oriented along it."""
    path = _fillet_polyline(np.asarray(points, dtype=np.float64), 0.08, 10)
    d = np.diff(path, axis=0)
    L = np.linalg.norm(d, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(L)])
    parts = []
    for s in np.arange(0.0, cum[-1] - link, link):
        k = min(int(np.searchsorted(cum, s, side="right")) - 1, len(L) - 1)
        t = d[k] / L[k]
        p = path[k] + t * (s - cum[k] + 0.5 * link)
        side = np.array([0.0, 0.0, 1.0]) if abs(t[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        n = _unit(np.cross(t, side))
        b = np.cross(n, t)
        rot = np.column_stack([t, b, n])  # right-handed by construction (b = n x t)
        # Two side plates and a crossbar per link (the chain is open in the middle for cables).
        parts.append(box((0.95 * link, 0.03, 0.008), (0, 0, width / 2)).transformed(rot, p))
        parts.append(box((0.95 * link, 0.03, 0.008), (0, 0, -width / 2)).transformed(rot, p))
        parts.append(box((0.01, 0.008, width), (0, 0.012, 0)).transformed(rot, p))
    return merge(*parts)


def _tool_holder(tip, axis, seg: int, length: float = 0.16, cutter_r: float = 0.008) -> Mesh:
    """Taper tool holder with flange V-groove and a cutter, tip at ``tip`` pointing along -axis."""
    a = _unit(np.asarray(axis, dtype=np.float64))
    prof = [
        (cutter_r * 0.9, 0.0),
        (cutter_r, 0.003),
        (cutter_r, 0.045),
        (0.016, 0.05),
        (0.02, 0.085),
        (0.031, 0.09),
        (0.031, 0.097),
        (0.026, 0.101),
        (0.031, 0.105),
        (0.031, 0.112),
        (0.022, 0.115),
        (0.011, length - 0.012),
        (0.009, length - 0.012),
        (0.009, length),
    ]
    return revolve(prof, seg, base=tip, axis=a)


def _bolt_circle(center, axis, circle_r: float, n: int, head_r: float, head_h: float) -> Mesh:
    """Hexagon bolt heads on a bolt circle (flanges, chucks)."""
    c = np.asarray(center, dtype=np.float64)
    d = _unit(np.asarray(axis, dtype=np.float64))
    rot = _frame_to(d)
    heads = []
    for k in range(n):
        a = _TWO_PI * (k + 0.5) / n
        p = c + circle_r * (np.cos(a) * rot[:, 0] + np.sin(a) * rot[:, 1])
        heads.append(cylinder(p, p + d * head_h, head_r, 6))
    return merge(*heads)


def _levelling_foot(floor_point, seg: int) -> Mesh:
    """Machine levelling foot: pad, threaded stem and hexagon nut."""
    p = np.asarray(floor_point, dtype=np.float64)
    pad = revolve([(0.05, 0.0), (0.055, 0.01), (0.045, 0.025), (0.02, 0.03)], seg, base=p)
    stem = cylinder(p + (0, 0, 0.03), p + (0, 0, 0.09), 0.012, max(8, seg // 2))
    nut = cylinder(p + (0, 0, 0.05), p + (0, 0, 0.065), 0.022, 6)
    return merge(pad, stem, nut)


# ----------------------------------------------------------------------------------------------
# Machine tool (paper Fig. 7(a))
# ----------------------------------------------------------------------------------------------


def machine_tool(position=(0.7, 0.0, 0.0), yaw: float = 0.0, segments: int = 22) -> Mesh:
    """Vertical machining centre in a sheet-metal enclosure, ~34,000 triangles (paper: 34,171).

    Local frame (before placement): origin on the floor at the middle of the front face, +x points
    into the machine, y to its left, z up.  The enclosure spans x in [0, 1.83], |y| <= 1.14,
    z in [0, 2.3]; the control pendant and door handle stick out in front (x >= -0.31), the
    electrical cabinet behind (x <= 2.06), the coolant tank on the +y side (y <= 1.69) and the
    signal tower on the roof (z <= 2.71).  The front door opening (|y| < 0.55, 0.8 <= z <= 1.9)
    faces -x so a robot in front reaches the table (top at z = 0.87 m, x in [0.4, 1.0]) and the
    spindle through it.

    Parts: levelling feet, bed, linear guides and carriages, saddle, T-slot table with vice,
    workpiece and clamping kit, way bellows, column with ribs, spindle head with finned spindle
    motor, spindle, tool holder, coolant ring and two segmented coolant hoses, drag chain,
    20-pocket tool carousel, servo motors, enclosure panels (front with door opening, hatch and
    window, sides with windows, back, roof with vents), corner posts, a parked sliding door with
    window and handle, door rails, splash guards, a guard rail, a light bar, a control pendant on
    a swing arm, a signal tower, an electrical cabinet, and a coolant tank with pump and pipe.

    Parameters
    ----------
    position : (3,) world position of the local origin in metres (default: front face at x = 0.7 m,
        facing a robot standing at the origin).
    yaw : rotation about z in radians applied before the translation.
    segments : base tessellation of round parts (sides of a full circle).  The triangle count
        grows about linearly with it (34,666 at the default 22; 26k at 16, 49k at 32).
    """
    n = _count(segments, "segments", 8)
    n2 = max(8, n // 2)
    n4 = max(4, n // 4)
    parts: list[Mesh] = []
    add = parts.append

    # --- base: feet and bed -----------------------------------------------------------------
    for x in (0.35, 1.05, 1.65):
        for y in (-0.75, 0.75):
            add(_levelling_foot((x, y, 0.0), n))
    add(_rounded_block((0.25, -0.85, 0.09), (1.75, 0.85, 0.6), 0.05, n4))
    # Chip trough in front of the bed, sloping plates guiding chips to the conveyor.
    add(_box_lh((0.08, -0.85, 0.55), (0.25, 0.85, 0.58)))
    add(_box_lh((0.08, -0.85, 0.58), (0.1, 0.85, 0.7)))

    # --- X/Y axes: rails, carriages, saddle, table -----------------------------------------
    for y in (-0.35, 0.35):
        add(_box_lh((0.3, y - 0.015, 0.6), (1.2, y + 0.015, 0.63)))
        for x in (0.5, 0.85):
            add(_rounded_block((x - 0.05, y - 0.03, 0.615), (x + 0.05, y + 0.03, 0.645), 0.006, 3))
    add(_rounded_block((0.45, -0.45, 0.645), (0.95, 0.45, 0.745), 0.03, n4))
    for x in (0.55, 0.85):
        add(_box_lh((x - 0.015, -0.6, 0.745), (x + 0.015, 0.6, 0.76)))
    add(_box_lh((0.4, -0.65, 0.76), (1.0, 0.65, 0.84)))
    slot_w, rib_xs = 0.018, np.linspace(0.4, 1.0, 6)
    for xa, xb in zip(rib_xs[:-1], rib_xs[1:], strict=True):
        # T-slot table: raised ribs between the slots (the slots run along y).
        add(
            _box_lh(
                (xa + slot_w / 2 if xa > 0.4 else xa, -0.65, 0.84),
                (xb - slot_w / 2 if xb < 1.0 else xb, 0.65, 0.87),
            )
        )
    add(_bellows((0.3, -0.45, 0.6), (0.45, 0.45, 0.74), 0, 8))
    add(_bellows((0.95, -0.45, 0.6), (1.22, 0.45, 0.74), 0, 12))
    add(_bellows((0.5, -0.85, 0.66), (0.9, -0.65, 0.75), 1, 6))
    add(_bellows((0.5, 0.65, 0.66), (0.9, 0.85, 0.75), 1, 6))
    # Machine vise and a workpiece on the table.
    add(_box_lh((0.55, -0.25, 0.87), (0.85, 0.25, 0.93)))
    add(_box_lh((0.55, -0.25, 0.93), (0.85, -0.2, 0.99)))
    add(_box_lh((0.55, 0.05, 0.93), (0.85, 0.1, 0.99)))
    add(_box_lh((0.6, -0.2, 0.95), (0.8, 0.05, 1.02)))
    add(cylinder((0.7, 0.25, 0.9), (0.7, 0.4, 0.9), 0.01, n2))
    add(cylinder((0.62, 0.4, 0.9), (0.78, 0.4, 0.9), 0.008, n2))
    # Clamping kits: step blocks and studs along the slots.
    for k, y in enumerate((-0.5, -0.4, 0.4, 0.5)):
        add(_box_lh((0.45, y - 0.02, 0.87), (0.52, y + 0.02, 0.9 + 0.01 * k)))
        add(cylinder((0.88, y, 0.87), (0.88, y, 0.95), 0.008, n2))
        add(cylinder((0.88, y, 0.93), (0.88, y, 0.945), 0.016, 6))

    # --- column and Z axis --------------------------------------------------------------------
    add(_rounded_block((1.25, -0.45, 0.6), (1.7, 0.45, 2.15), 0.06, n4))
    for y in (-0.47, 0.47):
        for z in np.linspace(0.75, 2.0, 6):
            add(_box_lh((1.3, y - 0.02, z - 0.012), (1.68, y + 0.02, z + 0.012)))
    for y in (-0.3, 0.3):
        add(_box_lh((1.22, y - 0.018, 0.8), (1.25, y + 0.018, 2.1)))
    add(_servo_motor((1.47, 0.0, 2.15), (0, 0, 1), n))
    add(_servo_motor((0.3, 0.0, 0.67), (-1, 0, 0), n))
    add(_servo_motor((0.7, -0.85, 0.8), (0, -1, 0), n))
    # Column bellows above and below the head.
    add(_bellows((1.2, -0.22, 0.9), (1.25, 0.22, 1.35), 2, 10))

    # --- spindle head -------------------------------------------------------------------------
    add(_rounded_block((0.85, -0.25, 1.35), (1.22, 0.25, 1.85), 0.06, n4))
    add(_box_lh((1.18, -0.3, 1.38), (1.25, 0.3, 1.82)))  # carriage plate riding the column rails
    # Finned spindle motor on top of the head: many cooling fins, each a step of the profile.
    fins = [(0.09, 0.0), (0.1, 0.01)]
    for k in range(14):
        z = 0.02 + 0.018 * k
        fins += [(0.1, z), (0.125, z + 0.003), (0.125, z + 0.009), (0.1, z + 0.012)]
    fins += [(0.1, 0.28), (0.08, 0.3), (0.04, 0.31)]
    add(revolve(fins, 2 * n, base=(1.0, 0.0, 1.85)))
    # Spindle cartridge and nose below the head.
    add(
        revolve(
            [
                (0.0, 1.35),
                (0.1, 1.35),
                (0.1, 1.3),
                (0.085, 1.28),
                (0.085, 1.22),
                (0.06, 1.2),
                (0.04, 1.19),
                (0.0, 1.19),
            ],
            2 * n,
            base=(1.0, 0.0, 0.0),
        )
    )
    add(_bolt_circle((1.0, 0.0, 1.3), (0, 0, -1), 0.092, 8, 0.006, 0.006))
    add(_tool_holder((1.0, 0.0, 1.19 - 0.16 + 0.03), (0, 0, 1), n, length=0.16))
    # Coolant ring with nozzles around the spindle nose, and two loc-line hoses.
    add(torus(0.11, 0.01, 2 * n, n4 + 4, (1.0, 0.0, 1.24)))
    for k in range(6):
        a = _TWO_PI * k / 6
        p = np.array([1.0 + 0.11 * np.cos(a), 0.11 * np.sin(a), 1.24])
        add(cylinder(p, p + (-0.02 * np.cos(a), -0.02 * np.sin(a), -0.04), 0.004, 8))
    add(_loc_line_hose([(0.88, 0.2, 1.4), (0.88, 0.2, 1.3), (0.93, 0.12, 1.15), (0.98, 0.04, 1.08)], n2))
    add(_loc_line_hose([(0.88, -0.2, 1.4), (0.88, -0.2, 1.3), (0.93, -0.12, 1.15), (0.98, -0.04, 1.08)], n2))
    add(_drag_chain([(1.3, 0.5, 2.1), (1.3, 0.5, 1.95), (1.1, 0.3, 1.9), (1.1, 0.27, 1.75)], 0.06))

    # --- tool carousel beside the column ------------------------------------------------------
    cz, cx, cy = 1.95, 1.25, 0.76  # disc edge stays inside the side panel (y < 1.07)
    add(cylinder((cx, cy, cz), (cx, cy, cz + 0.03), 0.3, 2 * n))
    add(cylinder((cx, cy, cz + 0.03), (cx, cy, cz + 0.12), 0.06, n))
    add(_servo_motor((cx, cy, cz + 0.12), (0, 0, 1), n, size=0.1, length=0.15))
    add(_box_lh((1.3, 0.45, 1.97), (1.45, 0.6, 2.05)))  # bracket to the column
    for k in range(20):
        a = _TWO_PI * k / 20
        p = np.array([cx + 0.25 * np.cos(a), cy + 0.25 * np.sin(a), cz])
        # Pocket sleeve, then the holder hanging below it (cutter tip pointing down).
        add(cylinder(p + (0, 0, -0.03), p, 0.036, n2))
        add(_tool_holder(p + (0, 0, -0.03 - 0.16), (0, 0, 1), n2, length=0.16))

    # --- enclosure ----------------------------------------------------------------------------
    H, D, W = 2.3, 1.8, 2.2
    # Front panel (plane x in [0, 0.03]): door opening, chip-hatch, small inspection window.
    add(
        _placed_panel(
            (0.0, -W / 2, 0.0),
            (0, 1, 0),
            (0, 0, 1),
            W,
            H,
            0.03,
            [(0.55, 1.65, 0.8, 1.9), (1.8, 2.05, 0.15, 0.45), (1.8, 2.05, 1.2, 1.6)],
        )
    )
    # Side panels with windows (u along the wall, v up; the thickness points into the machine).
    add(_placed_panel((0.0, W / 2, 0.0), (1, 0, 0), (0, 0, 1), D, H, 0.03, [(0.4, 1.2, 1.0, 1.7)]))
    add(_placed_panel((D, -W / 2, 0.0), (-1, 0, 0), (0, 0, 1), D, H, 0.03, [(0.6, 1.4, 1.0, 1.7)]))
    add(_box_lh((D, -W / 2, 0.0), (D + 0.03, W / 2, H)))  # back panel
    vents = [
        (0.2 + 0.25 * i, 0.35 + 0.25 * i, 0.3 + 0.3 * j, 0.4 + 0.3 * j) for i in range(4) for j in range(6)
    ]
    add(_placed_panel((0.0, -W / 2, H - 0.03), (1, 0, 0), (0, 1, 0), 1.2, W, 0.03, vents))
    add(_box_lh((1.2, -W / 2, H - 0.03), (D, W / 2, H)))
    for x, y in ((-0.02, -W / 2), (-0.02, W / 2), (D + 0.02, -W / 2), (D + 0.02, W / 2)):
        add(_rounded_block((x - 0.04, y - 0.04, 0.0), (x + 0.04, y + 0.04, H + 0.02), 0.03, n4))
    # Sliding door parked to the left of the opening, on rails in front of the panel.
    add(_box_lh((-0.09, -W / 2, 1.93), (-0.01, W / 2, 1.98)))
    add(_box_lh((-0.09, -W / 2, 0.72), (-0.01, W / 2, 0.77)))
    add(_placed_panel((-0.06, 0.5, 0.77), (0, 1, 0), (0, 0, 1), 0.6, 1.16, 0.025, [(0.1, 0.5, 0.3, 0.9)]))
    add(
        polyline_tube(
            [(-0.06, 0.56, 1.1), (-0.12, 0.56, 1.1), (-0.12, 0.56, 1.5), (-0.06, 0.56, 1.5)], 0.012, n2, 0.03
        )
    )
    # Splash guards around the table and a guard rail along the opening's lower edge.
    add(_box_lh((0.05, -0.85, 0.75), (0.07, 0.85, 0.8)))
    for y in (-0.85, 0.83):
        add(_box_lh((0.07, y, 0.75), (1.2, y + 0.02, 1.0)))
    add(
        polyline_tube(
            [(0.0, -0.6, 0.8), (-0.12, -0.6, 0.85), (-0.12, 0.6, 0.85), (0.0, 0.6, 0.8)], 0.015, n2, 0.04
        )
    )
    # Interior LED light bar.
    add(cylinder((0.15, -0.8, 2.15), (0.15, 0.8, 2.15), 0.025, n2))

    # --- control pendant on a swing arm (front right) ----------------------------------------
    add(
        polyline_tube(
            [(0.02, -1.05, 2.0), (-0.1, -1.05, 2.0), (-0.1, -1.0, 1.75), (-0.15, -0.95, 1.6)], 0.025, n2, 0.06
        )
    )
    pend_rot = _rz(np.deg2rad(-15.0))
    pendant_c = np.array([-0.18, -0.9, 1.35])
    add(_rounded_block((-0.06, -0.22, -0.25), (0.06, 0.22, 0.25), 0.02, n4).transformed(pend_rot, pendant_c))
    add(box((0.01, 0.3, 0.22), (-0.065, 0.0, 0.1)).transformed(pend_rot, pendant_c))  # screen
    for i in range(4):
        for j in range(5):
            p = pend_rot @ np.array([-0.06, -0.16 + 0.08 * j, -0.05 - 0.045 * i]) + pendant_c
            add(cylinder(p, p + pend_rot @ np.array([-0.012, 0, 0]), 0.012, n2))
    estop = pend_rot @ np.array([-0.06, 0.16, -0.2]) + pendant_c
    add(
        revolve(
            [(0.015, 0.0), (0.015, 0.015), (0.03, 0.02), (0.03, 0.035), (0.02, 0.04)],
            n,
            estop,
            pend_rot @ (-1, 0, 0),
        )
    )
    add(
        _handwheel(pend_rot @ np.array([-0.06, -0.12, -0.2]) + pendant_c, pend_rot @ (-1, 0, 0), 0.035, n2, 3)
    )

    # --- signal tower, cabinet, chip conveyor ---------------------------------------------------
    tower = [(0.02, 0.0), (0.02, 0.1), (0.035, 0.1)]
    for k in range(4):
        z = 0.1 + 0.07 * k
        tower += [(0.035, z + 0.06), (0.033, z + 0.065), (0.035, z + 0.07)]
    tower += [(0.03, 0.4), (0.01, 0.41)]
    add(revolve(tower, n, base=(0.2, -0.95, H)))
    add(_rounded_block((1.83, -1.0, 0.0), (2.0, -0.2, 1.9), 0.02, n4))
    for z in (0.8, 1.2):
        add(
            polyline_tube(
                [(2.0, -0.25, z), (2.05, -0.25, z), (2.05, -0.25, z + 0.15), (2.0, -0.25, z + 0.15)],
                0.01,
                n2,
                0.025,
            )
        )
    for y in (-0.8, -0.45):
        add(cylinder((2.0, y, 1.6), (2.03, y, 1.6), 0.07, n))
        add(torus(0.06, 0.006, n, 6, (2.035, y, 1.6), (1, 0, 0)))
    # Coolant tank with pump beside the machine; its delivery pipe enters through the side window.
    add(_box_lh((0.3, 1.16, 0.0), (1.6, 1.45, 0.45)))
    add(_rounded_block((1.25, 1.16, 0.45), (1.55, 1.45, 0.8), 0.03, n4))
    add(_servo_motor((1.4, 1.45, 0.62), (0, 1, 0), n, size=0.12, length=0.18))
    add(_pipe_run([(0.9, 1.3, 0.45), (0.9, 1.3, 1.4), (0.9, 0.95, 1.4)], 0.02, n2, 0.06))
    mesh = merge(*parts)
    return _placed(mesh, _vec3(position, "position"), float(yaw))


# ----------------------------------------------------------------------------------------------
# Workshop (paper Fig. 7(b))
# ----------------------------------------------------------------------------------------------

# Free space kept for a robot standing at the origin (see workshop()).
WORKSHOP_FREE_RADIUS = 0.7  # m, horizontal, for all geometry below WORKSHOP_FREE_HEIGHT
WORKSHOP_FREE_HEIGHT = 2.5  # m
WORKSHOP_BASE_RADIUS = 1.0  # m, horizontal, for all geometry below WORKSHOP_BASE_HEIGHT
WORKSHOP_BASE_HEIGHT = 0.6  # m


def _frac(i: int, k: float) -> float:
    """Deterministic low-discrepancy value in [0, 1) used to vary item sizes without randomness."""
    return float((i * k) % 1.0)


def _bin(lo, hi, wall: float = 0.006) -> Mesh:
    """Open-top storage bin: bottom plate and four walls (five boxes)."""
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    return merge(
        _box_lh(lo, (hi[0], hi[1], lo[2] + wall)),
        _box_lh(lo, (lo[0] + wall, hi[1], hi[2])),
        _box_lh((hi[0] - wall, lo[1], lo[2]), hi),
        _box_lh((lo[0] + wall, lo[1], lo[2]), (hi[0] - wall, lo[1] + wall, hi[2])),
        _box_lh((lo[0] + wall, hi[1] - wall, lo[2]), (hi[0] - wall, hi[1], hi[2])),
    )


def _bottle(base, radius: float, height: float, seg: int) -> Mesh:
    """Bottle with shoulder, neck and screw cap (one revolved solid)."""
    r, h = radius, height
    prof = [
        (0.9 * r, 0.0),
        (r, 0.01 * h + 0.002),
        (r, 0.62 * h),
        (0.85 * r, 0.72 * h),
        (0.45 * r, 0.8 * h),
        (0.35 * r, 0.82 * h),
        (0.35 * r, 0.9 * h),
        (0.42 * r, 0.9 * h),
        (0.42 * r, h),
    ]
    return revolve(prof, seg, base=base)


def _paint_can(base, radius: float, height: float, seg: int) -> Mesh:
    """Paint can with rolled rims and a wire bail handle."""
    r, h = radius, height
    body = revolve(
        [
            (r, 0.0),
            (1.04 * r, 0.004),
            (r, 0.01),
            (r, h - 0.01),
            (1.04 * r, h - 0.004),
            (0.97 * r, h),
            (0.9 * r, h + 0.004),
        ],
        seg,
        base=base,
    )
    b = np.asarray(base, dtype=np.float64)
    bail = [b + (-1.05 * r, 0, 0.7 * h)]
    bail += [
        b + (-1.05 * r * np.cos(t), 0, h + 0.6 * r * np.sin(t)) for t in np.linspace(0.35, np.pi - 0.35, 7)
    ]
    bail += [b + (1.05 * r, 0, 0.7 * h)]
    return merge(body, polyline_tube(np.array(bail), 0.0015, 6))


def _cable_reel(center, axis, radius: float, width: float, seg: int) -> Mesh:
    """Cable reel: two flanges, a drum wound with cable (a few tori) and a hub."""
    c = np.asarray(center, dtype=np.float64)
    d = _unit(np.asarray(axis, dtype=np.float64))
    w = width / 2.0
    flange = [
        (radius, -w),
        (radius, -w + 0.01),
        (0.6 * radius, -w + 0.01),
        (0.6 * radius, w - 0.01),
        (radius, w - 0.01),
        (radius, w),
    ]
    parts = [revolve(flange, seg, base=c, axis=d)]
    turns = 4
    for k in range(turns):
        s = -w + 0.01 + (k + 0.5) * (2 * w - 0.02) / turns
        parts.append(torus(0.72 * radius, (2 * w - 0.02) / turns / 2.0 * 0.98, seg, 8, c + d * s, d))
    return merge(*parts)


def _tool_on_hook(p, kind: int, seg: int) -> Mesh:
    """A hand tool hanging on a pegboard hook at point p (board at larger x, tool hangs along -z)."""
    p = np.asarray(p, dtype=np.float64)
    hook = polyline_tube(np.array([p, p + (-0.05, 0, 0), p + (-0.06, 0, 0.02)]), 0.003, 6)
    q = p + (-0.04, 0.0, -0.01)
    if kind == 0:  # wrench
        tool = merge(
            box((0.006, 0.022, 0.2), q + (0, 0, -0.1)),
            cylinder(q + (-0.003, 0, -0.005), q + (0.003, 0, -0.005), 0.018, seg),
            cylinder(q + (-0.003, 0, -0.2), q + (0.003, 0, -0.2), 0.015, seg),
        )
    elif kind == 1:  # hammer
        tool = merge(
            revolve([(0.012, 0.0), (0.014, 0.12), (0.011, 0.28)], seg, q + (0, 0, -0.3)),
            box((0.03, 0.11, 0.03), q + (0, 0, -0.31)),
        )
    elif kind == 2:  # screwdriver
        tool = revolve(
            [
                (0.003, 0.0),
                (0.003, 0.1),
                (0.007, 0.1),
                (0.014, 0.11),
                (0.015, 0.19),
                (0.012, 0.21),
                (0.005, 0.215),
            ],
            seg,
            q + (0, 0, -0.215),
        )
    else:  # pliers: two crossed jaw/handle bars
        tool = merge(
            box((0.008, 0.02, 0.2), q + (0, 0, -0.1)).transformed(
                _rot((1, 0, 0), 0.12), q + (0, -0.012, 0) - _rot((1, 0, 0), 0.12) @ q
            ),
            box((0.008, 0.02, 0.2), q + (0, 0, -0.1)).transformed(
                _rot((1, 0, 0), -0.12), q + (0, 0.012, 0) - _rot((1, 0, 0), -0.12) @ q
            ),
        )
    return merge(hook, tool)


def _workbench(seg: int) -> Mesh:
    """Workbench, local frame: front edge at x = 0 (towards the robot), 0.7 m deep, |y| <= 1 m."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = [_box_lh((0.0, -1.0, 0.86), (0.7, 1.0, 0.9))]
    for x in (0.05, 0.6):
        for y in (-0.95, 0.9):
            parts.append(_box_lh((x, y, 0.025), (x + 0.05, y + 0.05, 0.86)))
            parts.append(_levelling_foot((x + 0.025, y + 0.025, 0.0), n2))
    for y in (-0.95, 0.9):
        parts.append(_box_lh((0.1, y, 0.12), (0.6, y + 0.05, 0.16)))
    parts.append(_box_lh((0.6, -0.9, 0.12), (0.65, 0.9, 0.16)))
    parts.append(_box_lh((0.3, -0.9, 0.16), (0.65, 0.9, 0.18)))
    # Drawer unit under the top with three drawers and bar handles.
    parts.append(_box_lh((0.02, 0.35, 0.62), (0.68, 0.9, 0.86)))
    for z0, z1 in ((0.625, 0.7), (0.705, 0.78), (0.785, 0.855)):
        parts.append(_box_lh((0.0, 0.36, z0), (0.02, 0.89, z1)))
        zc = (z0 + z1) / 2.0
        parts.append(
            polyline_tube(
                [(0.0, 0.55, zc), (-0.025, 0.55, zc), (-0.025, 0.7, zc), (0.0, 0.7, zc)], 0.005, n2, 0.012
            )
        )
    # Pegboard on two posts, with hanging tools.
    for y in (-0.98, 0.95):
        parts.append(_box_lh((0.66, y, 0.9), (0.7, y + 0.03, 1.75)))
    holes = [
        (0.05 + 0.1 * i, 0.07 + 0.1 * i, 0.06 + 0.09 * j, 0.08 + 0.09 * j)
        for i in range(20)
        for j in range(8)
    ]
    parts.append(_placed_panel((0.7, 1.0, 0.92), (0, -1, 0), (0, 0, 1), 2.0, 0.8, 0.015, holes))
    for k in range(12):
        parts.append(_tool_on_hook((0.7, -0.85 + 0.15 * k, 1.62 - 0.1 * (k % 2)), k % 4, n2))
    # Bench vice (front left): base, body, jaws, screw and T-handle.
    parts += [
        _rounded_block((0.08, -0.72, 0.9), (0.3, -0.52, 0.93), 0.02, 4),
        _box_lh((0.06, -0.68, 0.93), (0.3, -0.56, 1.0)),
        _box_lh((0.02, -0.7, 0.96), (0.06, -0.54, 1.04)),
        _box_lh((0.22, -0.7, 0.96), (0.26, -0.54, 1.04)),
        cylinder((-0.05, -0.62, 0.96), (0.06, -0.62, 0.96), 0.01, n2),
        cylinder((-0.05, -0.72, 0.96), (-0.05, -0.52, 0.96), 0.006, n2),
        revolve([(0.012, -0.01), (0.014, 0.0), (0.012, 0.012)], n2, (-0.05, -0.73, 0.96), (0, 1, 0)),
        revolve([(0.012, -0.01), (0.014, 0.0), (0.012, 0.012)], n2, (-0.05, -0.51, 0.96), (0, -1, 0)),
    ]
    # Bench grinder: motor along y, two wheels with guards and tool rests.
    parts.append(_rounded_block((0.3, -0.12, 0.9), (0.46, 0.02, 0.94), 0.02, 4))
    motor = [(0.07, -0.1), (0.075, -0.09)]
    for k in range(8):
        s = -0.08 + 0.02 * k
        motor += [(0.075, s), (0.08, s + 0.005), (0.08, s + 0.012), (0.075, s + 0.017)]
    motor += [(0.075, 0.09), (0.07, 0.1)]
    parts.append(revolve(motor, n, (0.38, -0.05, 1.02), (0, 1, 0)))
    for side in (-1, 1):
        yc = -0.05 + side * 0.17
        parts.append(cylinder((0.38, yc - 0.012, 1.02), (0.38, yc + 0.012, 1.02), 0.075, 2 * n))
        parts.append(cylinder((0.38, yc - 0.07 * side, 1.02), (0.38, yc, 1.02), 0.012, n2))
        parts.append(_box_lh((0.32, yc - 0.025, 1.1), (0.48, yc + 0.025, 1.11)))
        parts.append(_box_lh((0.46, yc - 0.025, 0.96), (0.47, yc + 0.025, 1.11)))
        parts.append(_box_lh((0.28, yc - 0.02, 0.99), (0.3, yc + 0.02, 1.0)))
    # Toolbox with handle and latches.
    parts += [
        _box_lh((0.3, 0.4, 0.9), (0.52, 0.85, 1.08)),
        _box_lh((0.295, 0.395, 1.08), (0.525, 0.855, 1.1)),
        polyline_tube(
            [(0.41, 0.5, 1.1), (0.41, 0.5, 1.15), (0.41, 0.75, 1.15), (0.41, 0.75, 1.1)], 0.008, n2, 0.02
        ),
        _box_lh((0.29, 0.48, 1.05), (0.3, 0.52, 1.09)),
        _box_lh((0.29, 0.73, 1.05), (0.3, 0.77, 1.09)),
    ]
    for k in range(3):
        parts.append(_paint_can((0.58, 0.05 + 0.13 * k, 0.9), 0.055, 0.12 + 0.02 * k, n))
    # Turned shaft workpiece lying along y.
    parts.append(
        revolve(
            [
                (0.02, 0.0),
                (0.02, 0.08),
                (0.03, 0.09),
                (0.03, 0.25),
                (0.025, 0.26),
                (0.025, 0.38),
                (0.018, 0.4),
            ],
            n,
            (0.14, -0.3, 0.93),
            (0, 1, 0),
        )
    )
    # Articulated bench lamp.
    parts.append(revolve([(0.07, 0.0), (0.07, 0.015), (0.03, 0.03), (0.015, 0.04)], n, (0.55, -0.85, 0.9)))
    parts.append(
        polyline_tube(
            [(0.55, -0.85, 0.93), (0.5, -0.85, 1.3), (0.3, -0.8, 1.45), (0.25, -0.78, 1.4)], 0.008, n2, 0.05
        )
    )
    parts.append(
        revolve(
            [(0.01, 0.0), (0.03, 0.02), (0.06, 0.08), (0.058, 0.085), (0.055, 0.085)],
            n,
            (0.25, -0.78, 1.42),
            (0, 0, -1),
        )
    )
    return merge(*parts)


def _shelf_unit(seg: int) -> Mesh:
    """Steel shelf, local frame: front at x = 0, 0.45 m deep, |y| <= 0.8 m, 2 m high, with items."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = []
    for x in (0.0, 0.41):
        for y in (-0.8, -0.02, 0.76):
            parts.append(_box_lh((x, y, 0.0), (x + 0.04, y + 0.04, 2.0)))
    levels = (0.08, 0.48, 0.88, 1.28, 1.68, 1.98)
    for z in levels:
        parts.append(_box_lh((0.0, -0.8, z), (0.45, 0.8, z + 0.02)))
        parts.append(_box_lh((-0.005, -0.8, z - 0.03), (0.0, 0.8, z + 0.02)))  # front lip
    # Diagonal back bracing (thin rods).
    for ya, yb in ((-0.78, -0.04), (0.02, 0.74)):
        parts.append(polyline_tube([(0.44, ya, 0.1), (0.44, yb, 1.0), (0.44, ya, 1.9)], 0.004, 6))
    # Items: a fixed pattern of boxes, bins, bottles, cans, reels and coils on each level.
    item = 0
    for lv, z in enumerate(levels[:-1]):
        top = z + 0.02
        clearance = levels[lv + 1] - top - 0.04
        y = -0.76
        while True:
            kind = (item * 7 + lv) % 6
            f = _frac(item, 0.618034)
            if kind == 0:  # cardboard box
                w, h, d = 0.15 + 0.15 * f, min(clearance, 0.12 + 0.2 * f), 0.3 + 0.1 * f
                if y + w > 0.76:
                    break
                parts.append(_box_lh((0.03, y, top), (0.03 + d, y + w, top + h)))
            elif kind == 1:  # open bin
                w, h = 0.18, min(clearance, 0.15)
                if y + w > 0.76:
                    break
                parts.append(_bin((0.02, y, top), (0.42, y + w, top + h)))
            elif kind == 2:  # bottles
                r = 0.035 + 0.015 * f
                w = 4 * r + 0.02
                if y + w > 0.76:
                    break
                for j in range(2):
                    parts.append(
                        _bottle((0.12 + 0.2 * j, y + r + 0.01, top), r, min(clearance, 0.22 + 0.08 * f), n2)
                    )
                    parts.append(
                        _bottle(
                            (0.12 + 0.2 * j, y + 3 * r + 0.01, top), r, min(clearance, 0.2 + 0.06 * f), n2
                        )
                    )
            elif kind == 3:  # paint cans
                r = 0.06
                w = 2 * r + 0.02
                if y + w > 0.76:
                    break
                parts.append(_paint_can((0.1, y + r + 0.01, top), r, min(clearance - 0.05, 0.16), n))
                parts.append(_paint_can((0.3, y + r + 0.01, top), r, min(clearance - 0.05, 0.12), n))
            elif kind == 4:  # cable reel standing on its rim
                rr = min(0.15, clearance / 2.0 - 0.005)
                w = 0.14
                if y + w > 0.76:
                    break
                parts.append(_cable_reel((0.22, y + w / 2, top + rr), (0, 1, 0), rr, 0.12, n))
            else:  # coils of hose lying flat
                w = 0.3
                if y + w > 0.76:
                    break
                for j in range(3):
                    parts.append(torus(0.12, 0.012, n, 8, (0.22, y + 0.15, top + 0.012 + 0.024 * j)))
            y += w + 0.02
            item += 1
    return merge(*parts)


def _drill_press(seg: int) -> Mesh:
    """Pillar drill, local frame: front (table edge) at x = 0, column at x = 0.38 m."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = [
        _rounded_block((0.05, -0.22, 0.0), (0.5, 0.22, 0.06), 0.04, 6),
        revolve([(0.07, 0.06), (0.06, 0.09), (0.045, 0.1)], n, (0.38, 0.0, 0.0)),
        cylinder((0.38, 0.0, 0.06), (0.38, 0.0, 1.7), 0.045, n),
        revolve([(0.06, 0.0), (0.06, 0.05), (0.05, 0.06)], n, (0.38, 0.0, 0.8)),
        _box_lh((0.17, -0.04, 0.82), (0.36, 0.04, 0.86)),
        revolve([(0.17, 0.0), (0.17, 0.025), (0.16, 0.03)], 2 * n, (0.17, 0.0, 0.86)),
        cylinder((0.43, 0.0, 0.83), (0.43, 0.15, 0.83), 0.008, n2),
        _rounded_block((0.12, -0.14, 1.3), (0.5, 0.14, 1.6), 0.05, 6),
        _rounded_block((0.1, -0.16, 1.6), (0.52, 0.16, 1.72), 0.08, 6),
        cylinder((0.2, 0.0, 1.12), (0.2, 0.0, 1.3), 0.035, n),
        revolve([(0.03, 0.0), (0.03, 0.05), (0.02, 0.09), (0.01, 0.1)], n, (0.2, 0.0, 1.12), (0, 0, -1)),
        cylinder((0.2, 0.0, 1.02), (0.2, 0.0, 0.95), 0.005, 8),
    ]
    fins = [(0.08, 0.0)]
    for k in range(10):
        s = 0.01 + 0.02 * k
        fins += [(0.08, s), (0.088, s + 0.004), (0.088, s + 0.012), (0.08, s + 0.016)]
    fins += [(0.08, 0.22), (0.05, 0.24)]
    parts.append(revolve(fins, n, (0.5, 0.0, 1.45), (1, 0, 0)))
    hub = np.array([0.25, 0.16, 1.42])
    parts.append(cylinder(hub - (0, 0.02, 0), hub + (0, 0.03, 0), 0.03, n))
    for k in range(3):
        a = _TWO_PI * k / 3 + 0.3
        tip = hub + (0.22 * np.cos(a), 0.03, 0.22 * np.sin(a))
        parts.append(cylinder(hub + (0, 0.03, 0), tip, 0.007, n2))
        parts.append(
            revolve([(0.012, 0.0), (0.018, 0.02), (0.014, 0.05), (0.006, 0.055)], n2, tip, tip - hub)
        )
    parts.append(_box_lh((0.1, 0.1, 1.35), (0.12, 0.18, 1.45)))  # switch box
    parts.append(cylinder((0.1, 0.12, 1.42), (0.09, 0.12, 1.42), 0.01, n2))
    return merge(*parts)


def _lathe(seg: int) -> Mesh:
    """Engine lathe, local frame: front at x = 0, spindle axis along y at x = 0.3, z = 1.12 m."""
    n, n2 = seg, max(8, seg // 2)
    zc, xc = 1.12, 0.3
    parts: list[Mesh] = [
        _rounded_block((0.1, -0.8, 0.0), (0.5, -0.45, 0.8), 0.03, 4),
        _rounded_block((0.1, 0.5, 0.0), (0.5, 0.8, 0.8), 0.03, 4),
        _box_lh((0.0, -0.8, 0.8), (0.55, 0.8, 0.83)),
        _box_lh((0.0, -0.8, 0.83), (0.01, 0.8, 0.88)),
        _box_lh((0.2, -0.75, 0.83), (0.45, 0.75, 1.0)),
        _box_lh((0.21, -0.75, 1.0), (0.24, 0.75, 1.02)),
        _box_lh((0.41, -0.75, 1.0), (0.44, 0.75, 1.02)),
        _rounded_block((0.15, -0.8, 0.83), (0.5, -0.45, 1.3), 0.04, 6),
        _box_lh((0.5, -0.45, 0.83), (0.52, 0.8, 1.4)),  # splash guard at the back
    ]
    # Chuck with three jaws and a turned workpiece.
    parts.append(
        revolve([(0.05, 0.0), (0.1, 0.01), (0.1, 0.07), (0.09, 0.08)], 2 * n, (xc, -0.45, zc), (0, 1, 0))
    )
    parts.append(_bolt_circle((xc, -0.37, zc), (0, 1, 0), 0.075, 6, 0.006, 0.005))
    for k in range(3):
        a = _TWO_PI * k / 3
        rot = _rot((0, 1, 0), a)
        parts.append(box((0.025, 0.04, 0.06), (0.0, 0.0, 0.06)).transformed(rot, (xc, -0.35, zc)))
    parts.append(
        revolve(
            [(0.025, 0.0), (0.025, 0.2), (0.02, 0.21), (0.02, 0.32), (0.015, 0.33)],
            n,
            (xc, -0.37, zc),
            (0, 1, 0),
        )
    )
    # Gearbox levers on the headstock front.
    for y, z in ((-0.72, 1.2), (-0.6, 1.2), (-0.72, 0.95), (-0.55, 0.95)):
        tip = np.array([0.07, y, z + 0.04])
        parts.append(cylinder((0.15, y, z), tip, 0.008, n2))
        parts.append(
            revolve([(0.01, 0.0), (0.016, 0.015), (0.012, 0.03), (0.005, 0.035)], n2, tip, (-1, 0, 0.5))
        )
    # Carriage, apron with handwheel, cross slide, compound and tool post.
    parts += [
        _box_lh((0.1, -0.1, 1.02), (0.45, 0.1, 1.06)),
        _box_lh((0.1, -0.15, 0.86), (0.2, 0.15, 1.02)),
        _box_lh((0.18, -0.06, 1.06), (0.42, 0.06, 1.1)),
        _box_lh((0.22, -0.05, 1.1), (0.34, 0.05, 1.13)),
        _box_lh((0.24, -0.04, 1.13), (0.3, 0.04, 1.19)),
        _box_lh((0.26, -0.12, 1.15), (0.28, -0.04, 1.17)),
        cylinder((0.42, 0.0, 1.08), (0.5, 0.0, 1.08), 0.008, n2),
    ]
    parts.append(_handwheel((0.08, -0.05, 0.94), (-1, 0, 0), 0.07, n, 3))
    parts.append(_handwheel((0.5, 0.0, 1.08), (1, 0, 0), 0.04, n2, 3))
    # Tailstock with quill and handwheel.
    parts += [
        _box_lh((0.2, 0.45, 1.02), (0.45, 0.7, 1.08)),
        _rounded_block((0.22, 0.47, 1.08), (0.38, 0.68, 1.18), 0.03, 4),
        cylinder((xc, 0.47, zc), (xc, 0.35, zc), 0.025, n),
        revolve([(0.02, 0.0), (0.005, 0.05)], n2, (xc, 0.35, zc), (0, -1, 0)),
    ]
    parts.append(_handwheel((xc, 0.73, zc), (0, 1, 0), 0.06, n, 3))
    # Lead screw and feed rod along the front of the bed.
    parts.append(cylinder((0.17, -0.45, 0.9), (0.17, 0.75, 0.9), 0.012, n2))
    parts.append(cylinder((0.17, -0.45, 0.86), (0.17, 0.75, 0.86), 0.01, n2))
    # Chuck guard (hinged cover) and work lamp.
    parts.append(_box_lh((0.15, -0.44, 1.26), (0.4, -0.3, 1.28)))
    parts.append(polyline_tube([(0.45, -0.5, 1.3), (0.45, -0.5, 1.55), (0.35, -0.35, 1.5)], 0.01, n2, 0.05))
    parts.append(
        revolve(
            [(0.012, 0.0), (0.035, 0.03), (0.05, 0.08), (0.045, 0.085)], n, (0.35, -0.35, 1.5), (0, 0, -1)
        )
    )
    return merge(*parts)


def _tool_cabinet(seg: int) -> Mesh:
    """Rolling tool cabinet, local frame: front at x = 0, 0.5 m deep, |y| <= 0.3 m."""
    n2 = max(8, seg // 2)
    parts: list[Mesh] = [_rounded_block((0.0, -0.3, 0.12), (0.5, 0.3, 1.05), 0.02, 4)]
    for k in range(6):
        z0 = 0.14 + k * 0.15
        parts.append(_box_lh((-0.01, -0.28, z0), (0.0, 0.28, z0 + 0.13)))
        parts.append(
            polyline_tube(
                [
                    (-0.01, -0.12, z0 + 0.1),
                    (-0.03, -0.12, z0 + 0.1),
                    (-0.03, 0.12, z0 + 0.1),
                    (-0.01, 0.12, z0 + 0.1),
                ],
                0.006,
                n2,
                0.012,
            )
        )
    for x in (0.06, 0.44):
        for y in (-0.24, 0.24):
            parts.append(_box_lh((x - 0.03, y - 0.025, 0.09), (x + 0.03, y + 0.025, 0.12)))
            parts.append(cylinder((x - 0.01, y - 0.015, 0.05), (x - 0.01, y + 0.015, 0.05), 0.05, 2 * n2))
    parts.append(
        polyline_tube(
            [(0.5, -0.25, 0.9), (0.56, -0.25, 0.9), (0.56, 0.25, 0.9), (0.5, 0.25, 0.9)], 0.012, n2, 0.03
        )
    )
    return merge(*parts)


def _gas_bottle_rack(seg: int) -> Mesh:
    """Two gas cylinders with valves and caps in a rack with hoops and chains."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = [
        _box_lh((0.0, -0.3, 0.0), (0.35, 0.3, 0.03)),
        _box_lh((0.32, -0.3, 0.03), (0.35, 0.3, 1.3)),
    ]
    for y in (-0.13, 0.13):
        c = np.array([0.16, y, 0.03])
        body = [
            (0.1, 0.0),
            (0.11, 0.02),
            (0.11, 1.2),
            (0.09, 1.3),
            (0.04, 1.36),
            (0.025, 1.37),
            (0.025, 1.42),
        ]
        parts.append(revolve(body, n, c))
        parts.append(cylinder(c + (0, 0, 1.42), c + (0, 0, 1.47), 0.015, n2))
        parts.append(cylinder(c + (0, 0, 1.44), c + (-0.05, 0, 1.44), 0.008, n2))
        parts.append(_handwheel(c + (0, 0, 1.5), (0, 0, 1), 0.03, n2, 3))
        for z in (0.7, 1.1):
            parts.append(torus(0.125, 0.006, n, 6, c + (0, 0, z)))
        # Chain from the rack to the bottle: alternating links.
        for k in range(8):
            p = np.array([0.33 - 0.011 * k, y + 0.1, 1.0])
            ax = (0, 1, 0) if k % 2 else (0, 0, 1)
            parts.append(torus(0.008, 0.0022, 12, 6, p, ax))
    return merge(*parts)


def _cart(seg: int) -> Mesh:
    """Two-level workshop trolley, local frame: front at x = 0, 0.5 m deep, |y| <= 0.35 m."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = []
    for z in (0.2, 0.75):
        parts.append(_box_lh((0.0, -0.35, z), (0.5, 0.35, z + 0.02)))
        parts.append(_box_lh((0.0, -0.35, z + 0.02), (0.5, -0.34, z + 0.05)))
        parts.append(_box_lh((0.0, 0.34, z + 0.02), (0.5, 0.35, z + 0.05)))
    for x in (0.02, 0.48):
        for y in (-0.33, 0.33):
            parts.append(cylinder((x, y, 0.12), (x, y, 0.8), 0.012, n2))
            parts.append(_box_lh((x - 0.02, y - 0.02, 0.1), (x + 0.02, y + 0.02, 0.12)))
            parts.append(cylinder((x, y - 0.012, 0.05), (x, y + 0.012, 0.05), 0.05, n))
    parts.append(
        polyline_tube(
            [(0.5, -0.3, 0.78), (0.56, -0.3, 1.0), (0.56, 0.3, 1.0), (0.5, 0.3, 0.78)], 0.012, n2, 0.04
        )
    )
    parts.append(_box_lh((0.1, -0.25, 0.77), (0.35, 0.05, 0.92)))
    parts.append(_bottle((0.3, 0.2, 0.77), 0.05, 0.25, n))
    return merge(*parts)


def _ceiling_lamp(top, seg: int, drop: float = 0.35) -> Mesh:
    """Industrial pendant lamp hanging from the ceiling on a chain."""
    t = np.asarray(top, dtype=np.float64)
    parts = [cylinder(t, t + (0, 0, -0.02), 0.05, seg)]
    links = int(drop / 0.025)
    for k in range(links):
        ax = (1, 0, 0) if k % 2 else (0, 1, 0)
        parts.append(torus(0.012, 0.003, 12, 6, t + (0, 0, -0.03 - 0.022 * k), ax))
    head = t + (0, 0, -0.03 - 0.022 * links)
    parts.append(
        revolve(
            [(0.02, 0.0), (0.05, 0.04), (0.16, 0.14), (0.2, 0.2), (0.195, 0.205), (0.15, 0.16)],
            seg,
            head,
            (0, 0, -1),
        )
    )
    return merge(*parts)


def _cable_tray(p0, p1, width: float) -> Mesh:
    """Ladder cable tray between two points on a horizontal line (side rails and rungs)."""
    a = np.asarray(p0, dtype=np.float64)
    b = np.asarray(p1, dtype=np.float64)
    d = _unit(b - a)
    s = np.cross((0.0, 0.0, 1.0), d)
    rot = np.column_stack([d, s, np.cross(d, s)])
    L = float(np.linalg.norm(b - a))
    parts = [
        box((L, 0.01, 0.06), (L / 2, width / 2, 0.0)),
        box((L, 0.01, 0.06), (L / 2, -width / 2, 0.0)),
    ]
    for x in np.arange(0.15, L, 0.3):
        parts.append(box((0.03, width, 0.01), (x, 0.0, -0.025)))
    return merge(*parts).transformed(rot, a)


def _valve(center, axis, radius: float, seg: int) -> Mesh:
    """Gate valve body on a pipe with bonnet and handwheel (stem upwards)."""
    c = np.asarray(center, dtype=np.float64)
    d = _unit(np.asarray(axis, dtype=np.float64))
    up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    body = revolve(
        [(1.8 * radius, -1.2 * radius), (2.2 * radius, 0.0), (1.8 * radius, 1.2 * radius)], seg, c, d
    )
    bonnet = cylinder(c, c + up * 3.5 * radius, 1.1 * radius, seg)
    stem = cylinder(c + up * 3.5 * radius, c + up * 5.0 * radius, 0.3 * radius, max(8, seg // 2))
    return merge(body, bonnet, stem, _handwheel(c + up * 5.0 * radius, up, 2.5 * radius, seg, 4))


def workshop(segments: int = 22) -> Mesh:
    """Workshop around a robot standing at the origin, 73,598 triangles (paper: 74,681).

    Contents: a workbench with drawers, pegboard with hanging tools, vice, bench grinder, toolbox,
    cans, a workpiece and a lamp (in front, +x); a steel shelf with boxes, bins, bottles, cans,
    cable reels and hose coils (+y); an engine lathe (-x); a pillar drill (-y); a tool cabinet,
    a gas-bottle rack and a trolley in the corners; pipes with bends, flanges, clamps and valves
    along the walls (x = -2.9 m, y = +2.9 m) and under the ceiling (z ~ 2.9 m), compressed-air
    drops, a ladder cable tray and pendant lamps.  Walls, floor and ceiling planes themselves are
    not included (the robot base stands on the floor; add planes separately if wanted).

    Free region (``WORKSHOP_FREE_*`` / ``WORKSHOP_BASE_*``, checked triangle by triangle in the
    tests): no triangle comes closer than 0.7 m horizontally to the z axis below z = 2.5 m, and
    none closer than 1.0 m below z = 0.6 m (room for the base).  Only ceiling pipes and a
    pendant lamp (all above 2.6 m) pass over the robot.
    Reachable obstacles start right outside: the workbench edge at 0.75 m (top at 0.9 m),
    the pillar-drill table at 1.0 m, the shelf front at 1.05 m, the lathe front at 1.1 m.

    Parameters
    ----------
    segments : base tessellation of round parts (sides of a full circle); the triangle count
        grows about linearly with it (73,598 at the default 22; 59k at 16, 98k at 32).
    """
    n = _count(segments, "segments", 8)
    n2 = max(8, n // 2)
    parts: list[Mesh] = []

    def place(mesh: Mesh, psi: float, rho: float) -> None:
        # Local frames put the object's front at x = 0 facing -x; turning by psi about z makes
        # that front face the origin from distance rho.
        parts.append(_placed(mesh, (rho * np.cos(psi), rho * np.sin(psi), 0.0), psi))

    place(_workbench(n), 0.0, 0.75)
    place(_shelf_unit(n), np.pi / 2, 1.05)
    place(_lathe(n), np.pi, 1.1)
    place(_drill_press(n), -np.pi / 2, 1.0)
    place(_tool_cabinet(n), 3 * np.pi / 4, 1.5)
    place(_gas_bottle_rack(n), -np.pi / 4, 1.7)
    place(_cart(n), np.deg2rad(-125.0), 1.3)

    # Pipes along the back wall (y = 2.9) and the left wall (x = -2.9), with clamps and valves.
    r_main, r_small = 0.05, 0.025
    for k, z in enumerate((2.2, 2.45)):
        y = 2.85 - 0.12 * k
        parts.append(
            _pipe_run(
                [(2.7, y, 0.3), (2.7, y, z), (-2.7 + 0.12 * k, y, z), (-2.7 + 0.12 * k, -2.7, z)],
                r_main,
                n,
                0.15,
                1.0,
            )
        )
        for x in np.arange(-2.2, 2.5, 0.8):
            parts.append(_pipe_clamp((x, y, z), (1, 0, 0), (0, 1, 0), r_main, n))
        for yy in np.arange(-2.2, 2.3, 0.8):
            parts.append(_pipe_clamp((-2.7 + 0.12 * k, yy, z), (0, 1, 0), (-1, 0, 0), r_main, n))
        parts.append(_valve((1.2 - 0.6 * k, y, z), (1, 0, 0), r_main, n))
    parts.append(_pipe_run([(-2.85, 2.6, 1.0), (-2.85, -2.6, 1.0)], r_small, n2, 0.1, 0.9))
    for yy in np.arange(-2.4, 2.5, 0.6):
        parts.append(_pipe_clamp((-2.85, yy, 1.0), (0, 1, 0), (-1, 0, 0), r_small, n2))
    # Ceiling mains and drops to the machines (drops stay outside the robot's free cylinder).
    parts.append(_pipe_run([(-2.7, -0.6, 2.9), (2.7, -0.6, 2.9)], 0.04, n, 0.12, 1.2))
    parts.append(_pipe_run([(0.9, -2.7, 2.95), (0.9, 2.7, 2.95)], 0.03, n, 0.1, 1.2))
    parts.append(_pipe_run([(0.9, 0.8, 2.95), (1.45, 0.8, 2.95), (1.45, 0.8, 1.25)], r_small, n2, 0.08))
    parts.append(_valve((1.45, 0.8, 1.6), (0, 0, 1), r_small, n2))
    parts.append(_cable_reel((1.45, 0.8, 1.15), (1, 0, 0), 0.09, 0.08, n))
    parts.append(_pipe_run([(0.0, -0.6, 2.9), (0.0, -1.7, 2.9), (0.0, -1.7, 1.85)], r_small, n2, 0.08))
    parts.append(_pipe_run([(-1.9, -0.6, 2.9), (-1.9, -1.0, 2.9), (-1.9, -1.0, 1.6)], r_small, n2, 0.08))
    for x in np.arange(-2.4, 2.5, 0.8):
        parts.append(cylinder((x, -0.6, 2.9), (x, -0.6, 3.2), 0.008, 8))  # hanger rods
    parts.append(_cable_tray((-2.5, 1.8, 2.8), (2.5, 1.8, 2.8), 0.3))
    for x in (-1.5, 0.0, 1.5):
        parts.append(_ceiling_lamp((x, 0.6, 3.2), n))
    return merge(*parts)


# ----------------------------------------------------------------------------------------------
# Car body (paper Fig. 7(c))
# ----------------------------------------------------------------------------------------------


def _smooth_profile(x: np.ndarray, knots_x, knots_y) -> np.ndarray:
    """Piecewise smoothstep interpolation (C1, flat at the knots): roof, hood and deck lines."""
    kx = np.asarray(knots_x, dtype=np.float64)
    ky = np.asarray(knots_y, dtype=np.float64)
    i = np.clip(np.searchsorted(kx, x, side="right") - 1, 0, len(kx) - 2)
    s = np.clip((x - kx[i]) / (kx[i + 1] - kx[i]), 0.0, 1.0)
    s = s * s * (3.0 - 2.0 * s)
    return ky[i] + (ky[i + 1] - ky[i]) * s


def car_body(
    length: float = 4.5,
    width: float = 1.8,
    height: float = 1.4,
    ground_clearance: float = 0.3,
    n_length: int = 110,
    n_section: int = 112,
    door_openings: bool = True,
) -> Mesh:
    """Car body-in-white as a thin open shell, ~20,000 triangles (paper: 19,668).

    The car is centred on the origin in x and y, its length along x with the front at +x, and
    rests on a skid: the floor pan is at z = ``ground_clearance`` and the roof at
    z = ground_clearance + height.  The shell is one surface (no thickness): floor pan, sills,
    sides, roof, hood, trunk lid and flat front/rear end panels, with openings for the
    windscreen, the rear window, the side windows (rear door and quarter), the front door
    apertures (doors removed, sill to roof rail) and the wheel arches.  Normals point outward.

    Six robots standing on the floor, three per side at x = -1.2, 0, +1.2 m and |y| = 1.25 m
    (1.1-1.4 m from the centre line), reach the front door apertures and side windows (their
    lower edges at z ~ 0.58 / 1.19 m) and, from the front pair, over the hood (top ~ 1.1 m).

    Parameters
    ----------
    length, width, height : overall body size in metres.
    ground_clearance : height of the floor pan above the floor in metres.
    n_length : number of stations along the car (surface resolution along x).
    n_section : vertices around each cross-section (resolution around the body).
    door_openings : cut the front door apertures (otherwise only windows are open).

    The triangle count is about 2 * n_length * n_section minus the openings, plus the two end
    panels (19,752 at the defaults).
    """
    L = _positive(length, "length")
    W = _positive(width, "width")
    H = _positive(height, "height")
    zb = float(ground_clearance)
    if not np.isfinite(zb):
        raise InvalidGeometryError("ground_clearance must be finite")
    nu = _count(n_section, "n_section", 16)
    nx = _count(n_length, "n_length", 8)
    # Side-view lines in units of the body size (front at +1), scaled to the requested size.
    xs = np.linspace(-L / 2.0, L / 2.0, nx)
    xr = xs / (L / 2.0)
    top = H * _smooth_profile(xr, [-1.0, -0.71, -0.42, 0.2, 0.51, 1.0], [0.68, 0.72, 1.0, 1.0, 0.61, 0.52])
    half_w = (W / 2.0) * (1.0 - 0.12 * _smooth_profile(np.abs(xr), [0.0, 0.75, 1.0], [0.0, 0.0, 1.0]))
    belt = 0.61 * H  # beltline: windows above, door panels below
    # Cross-section: boxy superellipse (exponent 5), tumblehome above the beltline, resampled to
    # equal arc length so that openings are cut at uniform resolution all around.
    dense = 720
    t = np.linspace(-np.pi / 2, 3 * np.pi / 2, dense, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    ey = np.sign(c) * np.abs(c) ** 0.4
    ez = np.sign(s) * np.abs(s) ** 0.4
    grid = np.zeros((nu, nx, 3))
    for k in range(nx):
        zrel = top[k] / 2.0 * (1.0 + ez)
        shrink = 1.0 - 0.18 * np.clip((zrel - belt) / (H - belt), 0.0, 1.0)
        y = half_w[k] * ey * shrink
        pts = np.column_stack([y, zrel])
        seg = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        target = np.linspace(0.0, cum[-1], nu, endpoint=False)
        closed = np.vstack([pts, pts[:1]])
        grid[:, k, 0] = xs[k]
        grid[:, k, 1] = np.interp(target, cum, closed[:, 0])
        grid[:, k, 2] = np.interp(target, cum, closed[:, 1])
    # Cells (i around, k along) and their centres / normals for cutting the openings.
    i, k = np.meshgrid(np.arange(nu), np.arange(nx - 1), indexing="ij")
    i1 = (i + 1) % nu
    p00, p10, p11, p01 = grid[i, k], grid[i1, k], grid[i1, k + 1], grid[i, k + 1]
    centre = (p00 + p10 + p11 + p01) / 4.0
    nrm = np.cross(p11 - p00, p01 - p10)
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    cx, cy, cz = centre[..., 0] / (L / 2.0), centre[..., 1], centre[..., 2]
    top_c = H * _smooth_profile(cx, [-1.0, -0.71, -0.42, 0.2, 0.51, 1.0], [0.68, 0.72, 1.0, 1.0, 0.61, 0.52])
    side = np.abs(nrm[..., 1]) > 0.6
    roof_side = nrm[..., 2] > 0.35
    rail = top_c - 0.08 * H  # roof rail / A-pillar line: side openings stop below it
    xm = centre[..., 0]
    hole = np.zeros(cx.shape, dtype=bool)
    # Side windows above the beltline (rear door, quarter); front door aperture sill to rail.
    hole |= side & (xm > -0.19 * L) & (xm < -0.025 * L) & (cz > belt + 0.03 * H) & (cz < rail)
    hole |= side & (xm > -0.32 * L) & (xm < -0.225 * L) & (cz > belt + 0.03 * H) & (cz < rail)
    if door_openings:
        hole |= side & (xm > 0.005 * L) & (xm < 0.225 * L) & (cz > 0.2 * H) & (cz < rail)
    else:
        hole |= side & (xm > 0.005 * L) & (xm < 0.225 * L) & (cz > belt + 0.03 * H) & (cz < rail)
    # Windscreen and rear window (on the sloped top, inside the pillars).
    inner = np.abs(cy) < 0.34 * W
    hole |= roof_side & inner & (xm > 0.115 * L) & (xm < 0.245 * L)
    hole |= roof_side & inner & (xm > -0.345 * L) & (xm < -0.215 * L)
    # Wheel arches (circular cut-outs in the lower sides).
    for wx in (-0.3 * L, 0.3 * L):
        hole |= side & ((xm - wx) ** 2 + (cz - 0.02 * H) ** 2 < (0.24 * H) ** 2)
    keep = ~hole
    a = (i * nx + k)[keep]
    b = (i1 * nx + k)[keep]
    cc = (i1 * nx + k + 1)[keep]
    d = (i * nx + k + 1)[keep]
    # u = around (bottom -> +y side -> roof -> -y side), v = along +x: d/du x d/dv points outward.
    faces = [np.stack([a, b, cc], 1), np.stack([a, cc, d], 1)]
    v = grid.reshape(-1, 3)
    # Flat end panels (fan from the section centroid): rear faces -x, front faces +x.
    ends = []
    for kk, front in ((0, False), (nx - 1, True)):
        ring = np.arange(nu) * nx + kk
        cidx = len(v) + len(ends)
        ends.append(grid[:, kk].mean(axis=0))
        r0, r1 = ring, np.roll(ring, -1)
        cvec = np.full(nu, cidx)
        faces.append(np.stack([cvec, r0, r1], 1) if front else np.stack([cvec, r1, r0], 1))
    v = np.concatenate([v, np.array(ends)], axis=0) + np.array([0.0, 0.0, zb])
    t = np.concatenate(faces, axis=0).astype(np.int64)
    used, inverse = np.unique(t, return_inverse=True)
    return Mesh(v[used], inverse.reshape(t.shape).astype(np.int64))
