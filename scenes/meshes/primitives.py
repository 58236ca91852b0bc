"""Primitive solids: boxes, cylinders, tori, solids of revolution and tubes along polylines.

Triangles are counter-clockwise seen from outside (the package's convention); lengths in [m].
"""

from __future__ import annotations

import numpy as np

from ompl_exact.errors import InvalidGeometryError

from ._geometry import (
    _TWO_PI,
    _count,
    _fan,
    _frame_to,
    _grid_faces,
    _perp_frame,
    _positive,
    _ring_faces,
    _rot,
    _rotation_between,
    _rz,
    _signed_volume,
    _unit,
    _vec3,
)
from .mesh import Mesh

__all__ = ["box", "cylinder", "torus", "revolve", "polyline_tube"]


def _box_lh(lo, hi) -> Mesh:
    """Axis-aligned box from its low and high corners (metres)."""
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    return box(hi - lo, (lo + hi) / 2.0)


def _placed(mesh: Mesh, position, yaw: float) -> Mesh:
    return mesh.transformed(_rz(yaw), position)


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
