"""The welding gun of the paper's Figs. 6(b) and 7(a), and its tool centre point."""

from __future__ import annotations

import numpy as np

from ompl_exact.errors import InvalidGeometryError

from ._geometry import _count, _positive
from .mesh import Mesh, merge
from .primitives import box, cylinder, polyline_tube, revolve

__all__ = ["welding_gun", "welding_gun_tip"]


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
