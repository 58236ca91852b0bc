"""The wire cage of the paper's Fig. 6 (wires 3 mm in radius, 0.2 m apart by default), and the
axes of its wires (what the capsule representation of the cage scene is built from).
"""

from __future__ import annotations

import numpy as np

from ompl_exact.errors import InvalidGeometryError

from ._geometry import _positive, _vec3
from .mesh import Mesh, merge
from .primitives import cylinder

__all__ = ["cage_wire_axes", "cage"]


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
