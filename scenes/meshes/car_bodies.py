"""The car body of the paper's Fig. 7(c): a body-in-white as one thin open shell."""

from __future__ import annotations

import numpy as np

from ompl_exact.errors import InvalidGeometryError

from ._geometry import _count, _positive
from .mesh import Mesh

__all__ = ["car_body"]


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
