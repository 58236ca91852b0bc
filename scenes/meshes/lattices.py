"""The thin lattices of the paper's Fig. 8: plates with a grid of holes, and stacks of them."""

from __future__ import annotations

import numpy as np

from ompl_exact.errors import InvalidGeometryError

from ._geometry import _count, _positive, _vec3
from .mesh import Mesh, merge
from .plates import _plate_with_holes

__all__ = ["lattice", "lattice_stack"]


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
