"""Small geometric helpers of the mesh builders (private): argument checks [m, counts], unit
vectors and frames, rotations, the index patterns of rings, grids and fans, signed volume.
"""

from __future__ import annotations

import numpy as np

from ompl_exact.errors import InvalidGeometryError

__all__: list[str] = []


_TWO_PI = 2.0 * np.pi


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
