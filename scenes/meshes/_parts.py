"""Detailed parts shared by the large scenes (private): bellows, servo motors, handwheels, pipe
runs and clamps, hoses, drag chains, tool holders, bolt circles and levelling feet.
"""

from __future__ import annotations

import numpy as np

from ._geometry import _TWO_PI, _frame_to, _unit
from .mesh import Mesh, merge
from .primitives import (
    _box_lh,
    _fillet_polyline,
    box,
    cylinder,
    polyline_tube,
    revolve,
    torus,
)

__all__: list[str] = []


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
