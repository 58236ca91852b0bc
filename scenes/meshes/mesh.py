"""The indexed triangle mesh every builder returns (:class:`Mesh`), and :func:`merge`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ompl_exact.errors import InvalidGeometryError, InvalidTypeError

from ._geometry import _vec3

__all__ = ["Mesh", "merge"]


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
