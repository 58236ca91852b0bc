"""Flat solids (private): extruded profiles, rounded blocks, plates with holes and panels with
rectangular openings — the sheet-metal family of the machine tool, the workshop and the lattices.
"""

from __future__ import annotations

import numpy as np

from ompl_exact.errors import InvalidGeometryError

from ._geometry import _ring_faces, _unit
from .mesh import Mesh

__all__: list[str] = []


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
