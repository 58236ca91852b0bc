"""A simulated depth scan: a cluttered table seen by virtual depth cameras, as a point cloud.

:func:`table_scan` ray-casts an analytic table scene (numpy, closed-form ray intersections, no
randomness but the seeded noise) from one or two pinhole cameras and returns the hit points,
each moved along its ray by Gaussian noise of ``noise`` [m] (a depth sensor's error). The scene:
a table top (``TABLE``: x in [0.25, 0.95] m, y in [-0.6, 0.6] m, top at z = 0, 4 cm thick), and
on it a box, a tall thin box, two upright cylinders and a bowl (a hemispherical shell open at
the top). Points within ``SELF_FILTER`` [m] of the robot's base axis below ``z = 0.1`` m are
dropped, as a robot's self-filter drops its own body from a scan. The same arguments give the
same points on every machine (numpy's PCG64 generator, seeded).

The points are what the built-in scene ``table-scan`` loads with
:meth:`ompl_exact.CollisionWorld.add_point_cloud`; nothing here is used by the checker itself.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["table_scan", "TABLE", "OBJECTS", "CAMERAS", "SELF_FILTER"]

#: Table top box: (centre xyz, full sides) [m]; its top face is z = 0.
TABLE = ((0.6, 0.0, -0.02), (0.7, 1.2, 0.04))

#: Objects on the table: ("box", centre, sides), ("cylinder", base centre, radius, height),
#: ("bowl", centre of the sphere, radius) — a lower hemisphere shell, open at the top [m].
OBJECTS = (
    ("box", (0.45, -0.30, 0.10), (0.12, 0.08, 0.20)),
    ("box", (0.55, 0.32, 0.15), (0.06, 0.06, 0.30)),
    ("cylinder", (0.62, 0.05, 0.0), 0.04, 0.25),
    ("cylinder", (0.40, 0.12, 0.0), 0.03, 0.16),
    ("bowl", (0.78, -0.12, 0.08), 0.08),
)

#: Virtual cameras: (position, target) [m]; pinhole, horizontal field of view ``fov`` [deg].
CAMERAS = (((1.55, -0.65, 0.85), (0.6, 0.0, 0.05)), ((1.45, 0.85, 0.95), (0.6, 0.0, 0.05)))

#: Points closer than this [m] to the robot base's vertical axis (x = y = 0), below z = 0.1 m,
#: are dropped (the robot's own body).
SELF_FILTER = 0.2


def _rays(position: np.ndarray, target: np.ndarray, width: int, height: int, fov: float) -> np.ndarray:
    """Unit ray directions (width·height, 3) of a pinhole camera looking from position at target."""
    f = target - position
    f /= np.linalg.norm(f)
    right = np.cross(f, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    half = math.tan(math.radians(fov) / 2.0)
    u = np.linspace(-half, half, width)
    v = np.linspace(-half * height / width, half * height / width, height)
    U, V = np.meshgrid(u, v)
    d = f[None, :] + U.reshape(-1, 1) * right[None, :] + V.reshape(-1, 1) * up[None, :]
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _hit_box(o: np.ndarray, d: np.ndarray, centre, sides) -> np.ndarray:
    """Ray parameter of the first hit with an axis-aligned box (inf: none); slab method."""
    lo = np.asarray(centre) - 0.5 * np.asarray(sides)
    hi = np.asarray(centre) + 0.5 * np.asarray(sides)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - o) / d, (hi - o) / d
    tmin = np.nanmax(np.minimum(t1, t2), axis=1)
    tmax = np.nanmin(np.maximum(t1, t2), axis=1)
    return np.where((tmax >= tmin) & (tmin > 0), tmin, np.inf)


def _hit_cylinder(o: np.ndarray, d: np.ndarray, base, radius: float, height: float) -> np.ndarray:
    """First hit with an upright closed cylinder (side and top disk)."""
    b = np.asarray(base, dtype=float)
    p = o - b
    a = d[:, 0] ** 2 + d[:, 1] ** 2
    bq = 2 * (p[0] * d[:, 0] + p[1] * d[:, 1])
    c = p[0] ** 2 + p[1] ** 2 - radius ** 2
    disc = bq ** 2 - 4 * a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        t_side = (-bq - np.sqrt(disc)) / (2 * a)
    z = p[2] + t_side * d[:, 2]
    side = np.where((disc >= 0) & (t_side > 0) & (z >= 0) & (z <= height), t_side, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_top = (height - p[2]) / d[:, 2]
    xy = p[None, :2] + t_top[:, None] * d[:, :2]
    top = np.where((t_top > 0) & (np.sum(xy ** 2, axis=1) <= radius ** 2), t_top, np.inf)
    return np.minimum(side, top)


def _hit_bowl(o: np.ndarray, d: np.ndarray, centre, radius: float) -> np.ndarray:
    """First hit with the lower half of a sphere's surface (z below the centre), either side."""
    c = np.asarray(centre, dtype=float)
    p = o - c
    bq = 2 * d @ p
    cq = p @ p - radius ** 2
    disc = bq ** 2 - 4 * cq
    sq = np.sqrt(np.maximum(disc, 0.0))
    best = np.full(len(d), np.inf)
    for t in ((-bq - sq) / 2, (-bq + sq) / 2):  # the near and the far crossing
        z = p[2] + t * d[:, 2]
        ok = (disc >= 0) & (t > 0) & (z <= 0) & (t < best)
        best = np.where(ok, t, best)
    return best


def table_scan(seed: int = 0, noise: float = 0.001, width: int = 160, height: int = 120, fov: float = 50.0,
               cameras: int = 2) -> np.ndarray:
    """The scan's points ``(n, 3)`` [m] (module docstring).

    Args:
        seed: noise seed; noise: standard deviation of the depth noise [m] (>= 0);
        width, height: pixels per camera; fov: horizontal field of view [deg]; cameras: 1 or 2.
    """
    if cameras not in (1, 2):
        raise ValueError(f"cameras must be 1 or 2, got {cameras!r}")
    if not (noise >= 0 and math.isfinite(noise)):
        raise ValueError(f"noise must be a finite number >= 0 [m], got {noise!r}")
    if not (0 < fov < 170) or not (1 <= width <= 2000 and 1 <= height <= 2000):
        raise ValueError(f"bad camera: width {width}, height {height}, fov {fov}")
    rng = np.random.default_rng(seed)
    out = []
    for position, target in CAMERAS[:cameras]:
        o = np.asarray(position, dtype=float)
        d = _rays(o, np.asarray(target, dtype=float), width, height, fov)
        t = _hit_box(o, d, *TABLE)
        for obj in OBJECTS:
            if obj[0] == "box":
                t = np.minimum(t, _hit_box(o, d, obj[1], obj[2]))
            elif obj[0] == "cylinder":
                t = np.minimum(t, _hit_cylinder(o, d, obj[1], obj[2], obj[3]))
            else:
                t = np.minimum(t, _hit_bowl(o, d, obj[1], obj[2]))
        hit = np.isfinite(t)
        t = t[hit] + noise * rng.standard_normal(int(hit.sum()))
        out.append(o + t[:, None] * d[hit])
    P = np.concatenate(out)
    keep = ~((np.hypot(P[:, 0], P[:, 1]) < SELF_FILTER) & (P[:, 2] < 0.1))
    return P[keep]
