"""The workshop's furniture and machines (private): workbench, shelf, pillar drill, lathe, tool
cabinet, gas-bottle rack, trolley, lamps, cable tray, valves and what stands on them.
"""

from __future__ import annotations

import numpy as np

from ._geometry import _TWO_PI, _rot, _unit
from ._parts import _bolt_circle, _handwheel, _levelling_foot
from .mesh import Mesh, merge
from .plates import _placed_panel, _rounded_block
from .primitives import _box_lh, box, cylinder, polyline_tube, revolve, torus

__all__: list[str] = []


def _frac(i: int, k: float) -> float:
    """Deterministic low-discrepancy value in [0, 1) used to vary item sizes without randomness."""
    return float((i * k) % 1.0)


def _bin(lo, hi, wall: float = 0.006) -> Mesh:
    """Open-top storage bin: bottom plate and four walls (five boxes)."""
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    return merge(
        _box_lh(lo, (hi[0], hi[1], lo[2] + wall)),
        _box_lh(lo, (lo[0] + wall, hi[1], hi[2])),
        _box_lh((hi[0] - wall, lo[1], lo[2]), hi),
        _box_lh((lo[0] + wall, lo[1], lo[2]), (hi[0] - wall, lo[1] + wall, hi[2])),
        _box_lh((lo[0] + wall, hi[1] - wall, lo[2]), (hi[0] - wall, hi[1], hi[2])),
    )


def _bottle(base, radius: float, height: float, seg: int) -> Mesh:
    """Bottle with shoulder, neck and screw cap (one revolved solid)."""
    r, h = radius, height
    prof = [
        (0.9 * r, 0.0),
        (r, 0.01 * h + 0.002),
        (r, 0.62 * h),
        (0.85 * r, 0.72 * h),
        (0.45 * r, 0.8 * h),
        (0.35 * r, 0.82 * h),
        (0.35 * r, 0.9 * h),
        (0.42 * r, 0.9 * h),
        (0.42 * r, h),
    ]
    return revolve(prof, seg, base=base)


def _paint_can(base, radius: float, height: float, seg: int) -> Mesh:
    """Paint can with rolled rims and a wire bail handle."""
    r, h = radius, height
    body = revolve(
        [
            (r, 0.0),
            (1.04 * r, 0.004),
            (r, 0.01),
            (r, h - 0.01),
            (1.04 * r, h - 0.004),
            (0.97 * r, h),
            (0.9 * r, h + 0.004),
        ],
        seg,
        base=base,
    )
    b = np.asarray(base, dtype=np.float64)
    bail = [b + (-1.05 * r, 0, 0.7 * h)]
    bail += [
        b + (-1.05 * r * np.cos(t), 0, h + 0.6 * r * np.sin(t)) for t in np.linspace(0.35, np.pi - 0.35, 7)
    ]
    bail += [b + (1.05 * r, 0, 0.7 * h)]
    return merge(body, polyline_tube(np.array(bail), 0.0015, 6))


def _cable_reel(center, axis, radius: float, width: float, seg: int) -> Mesh:
    """Cable reel: two flanges, a drum wound with cable (a few tori) and a hub."""
    c = np.asarray(center, dtype=np.float64)
    d = _unit(np.asarray(axis, dtype=np.float64))
    w = width / 2.0
    flange = [
        (radius, -w),
        (radius, -w + 0.01),
        (0.6 * radius, -w + 0.01),
        (0.6 * radius, w - 0.01),
        (radius, w - 0.01),
        (radius, w),
    ]
    parts = [revolve(flange, seg, base=c, axis=d)]
    turns = 4
    for k in range(turns):
        s = -w + 0.01 + (k + 0.5) * (2 * w - 0.02) / turns
        parts.append(torus(0.72 * radius, (2 * w - 0.02) / turns / 2.0 * 0.98, seg, 8, c + d * s, d))
    return merge(*parts)


def _tool_on_hook(p, kind: int, seg: int) -> Mesh:
    """A hand tool hanging on a pegboard hook at point p (board at larger x, tool hangs along -z)."""
    p = np.asarray(p, dtype=np.float64)
    hook = polyline_tube(np.array([p, p + (-0.05, 0, 0), p + (-0.06, 0, 0.02)]), 0.003, 6)
    q = p + (-0.04, 0.0, -0.01)
    if kind == 0:  # wrench
        tool = merge(
            box((0.006, 0.022, 0.2), q + (0, 0, -0.1)),
            cylinder(q + (-0.003, 0, -0.005), q + (0.003, 0, -0.005), 0.018, seg),
            cylinder(q + (-0.003, 0, -0.2), q + (0.003, 0, -0.2), 0.015, seg),
        )
    elif kind == 1:  # hammer
        tool = merge(
            revolve([(0.012, 0.0), (0.014, 0.12), (0.011, 0.28)], seg, q + (0, 0, -0.3)),
            box((0.03, 0.11, 0.03), q + (0, 0, -0.31)),
        )
    elif kind == 2:  # screwdriver
        tool = revolve(
            [
                (0.003, 0.0),
                (0.003, 0.1),
                (0.007, 0.1),
                (0.014, 0.11),
                (0.015, 0.19),
                (0.012, 0.21),
                (0.005, 0.215),
            ],
            seg,
            q + (0, 0, -0.215),
        )
    else:  # pliers: two crossed jaw/handle bars
        tool = merge(
            box((0.008, 0.02, 0.2), q + (0, 0, -0.1)).transformed(
                _rot((1, 0, 0), 0.12), q + (0, -0.012, 0) - _rot((1, 0, 0), 0.12) @ q
            ),
            box((0.008, 0.02, 0.2), q + (0, 0, -0.1)).transformed(
                _rot((1, 0, 0), -0.12), q + (0, 0.012, 0) - _rot((1, 0, 0), -0.12) @ q
            ),
        )
    return merge(hook, tool)


def _workbench(seg: int) -> Mesh:
    """Workbench, local frame: front edge at x = 0 (towards the robot), 0.7 m deep, |y| <= 1 m."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = [_box_lh((0.0, -1.0, 0.86), (0.7, 1.0, 0.9))]
    for x in (0.05, 0.6):
        for y in (-0.95, 0.9):
            parts.append(_box_lh((x, y, 0.025), (x + 0.05, y + 0.05, 0.86)))
            parts.append(_levelling_foot((x + 0.025, y + 0.025, 0.0), n2))
    for y in (-0.95, 0.9):
        parts.append(_box_lh((0.1, y, 0.12), (0.6, y + 0.05, 0.16)))
    parts.append(_box_lh((0.6, -0.9, 0.12), (0.65, 0.9, 0.16)))
    parts.append(_box_lh((0.3, -0.9, 0.16), (0.65, 0.9, 0.18)))
    # Drawer unit under the top with three drawers and bar handles.
    parts.append(_box_lh((0.02, 0.35, 0.62), (0.68, 0.9, 0.86)))
    for z0, z1 in ((0.625, 0.7), (0.705, 0.78), (0.785, 0.855)):
        parts.append(_box_lh((0.0, 0.36, z0), (0.02, 0.89, z1)))
        zc = (z0 + z1) / 2.0
        parts.append(
            polyline_tube(
                [(0.0, 0.55, zc), (-0.025, 0.55, zc), (-0.025, 0.7, zc), (0.0, 0.7, zc)], 0.005, n2, 0.012
            )
        )
    # Pegboard on two posts, with hanging tools.
    for y in (-0.98, 0.95):
        parts.append(_box_lh((0.66, y, 0.9), (0.7, y + 0.03, 1.75)))
    holes = [
        (0.05 + 0.1 * i, 0.07 + 0.1 * i, 0.06 + 0.09 * j, 0.08 + 0.09 * j)
        for i in range(20)
        for j in range(8)
    ]
    parts.append(_placed_panel((0.7, 1.0, 0.92), (0, -1, 0), (0, 0, 1), 2.0, 0.8, 0.015, holes))
    for k in range(12):
        parts.append(_tool_on_hook((0.7, -0.85 + 0.15 * k, 1.62 - 0.1 * (k % 2)), k % 4, n2))
    # Bench vice (front left): base, body, jaws, screw and T-handle.
    parts += [
        _rounded_block((0.08, -0.72, 0.9), (0.3, -0.52, 0.93), 0.02, 4),
        _box_lh((0.06, -0.68, 0.93), (0.3, -0.56, 1.0)),
        _box_lh((0.02, -0.7, 0.96), (0.06, -0.54, 1.04)),
        _box_lh((0.22, -0.7, 0.96), (0.26, -0.54, 1.04)),
        cylinder((-0.05, -0.62, 0.96), (0.06, -0.62, 0.96), 0.01, n2),
        cylinder((-0.05, -0.72, 0.96), (-0.05, -0.52, 0.96), 0.006, n2),
        revolve([(0.012, -0.01), (0.014, 0.0), (0.012, 0.012)], n2, (-0.05, -0.73, 0.96), (0, 1, 0)),
        revolve([(0.012, -0.01), (0.014, 0.0), (0.012, 0.012)], n2, (-0.05, -0.51, 0.96), (0, -1, 0)),
    ]
    # Bench grinder: motor along y, two wheels with guards and tool rests.
    parts.append(_rounded_block((0.3, -0.12, 0.9), (0.46, 0.02, 0.94), 0.02, 4))
    motor = [(0.07, -0.1), (0.075, -0.09)]
    for k in range(8):
        s = -0.08 + 0.02 * k
        motor += [(0.075, s), (0.08, s + 0.005), (0.08, s + 0.012), (0.075, s + 0.017)]
    motor += [(0.075, 0.09), (0.07, 0.1)]
    parts.append(revolve(motor, n, (0.38, -0.05, 1.02), (0, 1, 0)))
    for side in (-1, 1):
        yc = -0.05 + side * 0.17
        parts.append(cylinder((0.38, yc - 0.012, 1.02), (0.38, yc + 0.012, 1.02), 0.075, 2 * n))
        parts.append(cylinder((0.38, yc - 0.07 * side, 1.02), (0.38, yc, 1.02), 0.012, n2))
        parts.append(_box_lh((0.32, yc - 0.025, 1.1), (0.48, yc + 0.025, 1.11)))
        parts.append(_box_lh((0.46, yc - 0.025, 0.96), (0.47, yc + 0.025, 1.11)))
        parts.append(_box_lh((0.28, yc - 0.02, 0.99), (0.3, yc + 0.02, 1.0)))
    # Toolbox with handle and latches.
    parts += [
        _box_lh((0.3, 0.4, 0.9), (0.52, 0.85, 1.08)),
        _box_lh((0.295, 0.395, 1.08), (0.525, 0.855, 1.1)),
        polyline_tube(
            [(0.41, 0.5, 1.1), (0.41, 0.5, 1.15), (0.41, 0.75, 1.15), (0.41, 0.75, 1.1)], 0.008, n2, 0.02
        ),
        _box_lh((0.29, 0.48, 1.05), (0.3, 0.52, 1.09)),
        _box_lh((0.29, 0.73, 1.05), (0.3, 0.77, 1.09)),
    ]
    for k in range(3):
        parts.append(_paint_can((0.58, 0.05 + 0.13 * k, 0.9), 0.055, 0.12 + 0.02 * k, n))
    # Turned shaft workpiece lying along y.
    parts.append(
        revolve(
            [
                (0.02, 0.0),
                (0.02, 0.08),
                (0.03, 0.09),
                (0.03, 0.25),
                (0.025, 0.26),
                (0.025, 0.38),
                (0.018, 0.4),
            ],
            n,
            (0.14, -0.3, 0.93),
            (0, 1, 0),
        )
    )
    # Articulated bench lamp.
    parts.append(revolve([(0.07, 0.0), (0.07, 0.015), (0.03, 0.03), (0.015, 0.04)], n, (0.55, -0.85, 0.9)))
    parts.append(
        polyline_tube(
            [(0.55, -0.85, 0.93), (0.5, -0.85, 1.3), (0.3, -0.8, 1.45), (0.25, -0.78, 1.4)], 0.008, n2, 0.05
        )
    )
    parts.append(
        revolve(
            [(0.01, 0.0), (0.03, 0.02), (0.06, 0.08), (0.058, 0.085), (0.055, 0.085)],
            n,
            (0.25, -0.78, 1.42),
            (0, 0, -1),
        )
    )
    return merge(*parts)


def _shelf_unit(seg: int) -> Mesh:
    """Steel shelf, local frame: front at x = 0, 0.45 m deep, |y| <= 0.8 m, 2 m high, with items."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = []
    for x in (0.0, 0.41):
        for y in (-0.8, -0.02, 0.76):
            parts.append(_box_lh((x, y, 0.0), (x + 0.04, y + 0.04, 2.0)))
    levels = (0.08, 0.48, 0.88, 1.28, 1.68, 1.98)
    for z in levels:
        parts.append(_box_lh((0.0, -0.8, z), (0.45, 0.8, z + 0.02)))
        parts.append(_box_lh((-0.005, -0.8, z - 0.03), (0.0, 0.8, z + 0.02)))  # front lip
    # Diagonal back bracing (thin rods).
    for ya, yb in ((-0.78, -0.04), (0.02, 0.74)):
        parts.append(polyline_tube([(0.44, ya, 0.1), (0.44, yb, 1.0), (0.44, ya, 1.9)], 0.004, 6))
    # Items: a fixed pattern of boxes, bins, bottles, cans, reels and coils on each level.
    item = 0
    for lv, z in enumerate(levels[:-1]):
        top = z + 0.02
        clearance = levels[lv + 1] - top - 0.04
        y = -0.76
        while True:
            kind = (item * 7 + lv) % 6
            f = _frac(item, 0.618034)
            if kind == 0:  # cardboard box
                w, h, d = 0.15 + 0.15 * f, min(clearance, 0.12 + 0.2 * f), 0.3 + 0.1 * f
                if y + w > 0.76:
                    break
                parts.append(_box_lh((0.03, y, top), (0.03 + d, y + w, top + h)))
            elif kind == 1:  # open bin
                w, h = 0.18, min(clearance, 0.15)
                if y + w > 0.76:
                    break
                parts.append(_bin((0.02, y, top), (0.42, y + w, top + h)))
            elif kind == 2:  # bottles
                r = 0.035 + 0.015 * f
                w = 4 * r + 0.02
                if y + w > 0.76:
                    break
                for j in range(2):
                    parts.append(
                        _bottle((0.12 + 0.2 * j, y + r + 0.01, top), r, min(clearance, 0.22 + 0.08 * f), n2)
                    )
                    parts.append(
                        _bottle(
                            (0.12 + 0.2 * j, y + 3 * r + 0.01, top), r, min(clearance, 0.2 + 0.06 * f), n2
                        )
                    )
            elif kind == 3:  # paint cans
                r = 0.06
                w = 2 * r + 0.02
                if y + w > 0.76:
                    break
                parts.append(_paint_can((0.1, y + r + 0.01, top), r, min(clearance - 0.05, 0.16), n))
                parts.append(_paint_can((0.3, y + r + 0.01, top), r, min(clearance - 0.05, 0.12), n))
            elif kind == 4:  # cable reel standing on its rim
                rr = min(0.15, clearance / 2.0 - 0.005)
                w = 0.14
                if y + w > 0.76:
                    break
                parts.append(_cable_reel((0.22, y + w / 2, top + rr), (0, 1, 0), rr, 0.12, n))
            else:  # coils of hose lying flat
                w = 0.3
                if y + w > 0.76:
                    break
                for j in range(3):
                    parts.append(torus(0.12, 0.012, n, 8, (0.22, y + 0.15, top + 0.012 + 0.024 * j)))
            y += w + 0.02
            item += 1
    return merge(*parts)


def _drill_press(seg: int) -> Mesh:
    """Pillar drill, local frame: front (table edge) at x = 0, column at x = 0.38 m."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = [
        _rounded_block((0.05, -0.22, 0.0), (0.5, 0.22, 0.06), 0.04, 6),
        revolve([(0.07, 0.06), (0.06, 0.09), (0.045, 0.1)], n, (0.38, 0.0, 0.0)),
        cylinder((0.38, 0.0, 0.06), (0.38, 0.0, 1.7), 0.045, n),
        revolve([(0.06, 0.0), (0.06, 0.05), (0.05, 0.06)], n, (0.38, 0.0, 0.8)),
        _box_lh((0.17, -0.04, 0.82), (0.36, 0.04, 0.86)),
        revolve([(0.17, 0.0), (0.17, 0.025), (0.16, 0.03)], 2 * n, (0.17, 0.0, 0.86)),
        cylinder((0.43, 0.0, 0.83), (0.43, 0.15, 0.83), 0.008, n2),
        _rounded_block((0.12, -0.14, 1.3), (0.5, 0.14, 1.6), 0.05, 6),
        _rounded_block((0.1, -0.16, 1.6), (0.52, 0.16, 1.72), 0.08, 6),
        cylinder((0.2, 0.0, 1.12), (0.2, 0.0, 1.3), 0.035, n),
        revolve([(0.03, 0.0), (0.03, 0.05), (0.02, 0.09), (0.01, 0.1)], n, (0.2, 0.0, 1.12), (0, 0, -1)),
        cylinder((0.2, 0.0, 1.02), (0.2, 0.0, 0.95), 0.005, 8),
    ]
    fins = [(0.08, 0.0)]
    for k in range(10):
        s = 0.01 + 0.02 * k
        fins += [(0.08, s), (0.088, s + 0.004), (0.088, s + 0.012), (0.08, s + 0.016)]
    fins += [(0.08, 0.22), (0.05, 0.24)]
    parts.append(revolve(fins, n, (0.5, 0.0, 1.45), (1, 0, 0)))
    hub = np.array([0.25, 0.16, 1.42])
    parts.append(cylinder(hub - (0, 0.02, 0), hub + (0, 0.03, 0), 0.03, n))
    for k in range(3):
        a = _TWO_PI * k / 3 + 0.3
        tip = hub + (0.22 * np.cos(a), 0.03, 0.22 * np.sin(a))
        parts.append(cylinder(hub + (0, 0.03, 0), tip, 0.007, n2))
        parts.append(
            revolve([(0.012, 0.0), (0.018, 0.02), (0.014, 0.05), (0.006, 0.055)], n2, tip, tip - hub)
        )
    parts.append(_box_lh((0.1, 0.1, 1.35), (0.12, 0.18, 1.45)))  # switch box
    parts.append(cylinder((0.1, 0.12, 1.42), (0.09, 0.12, 1.42), 0.01, n2))
    return merge(*parts)


def _lathe(seg: int) -> Mesh:
    """Engine lathe, local frame: front at x = 0, spindle axis along y at x = 0.3, z = 1.12 m."""
    n, n2 = seg, max(8, seg // 2)
    zc, xc = 1.12, 0.3
    parts: list[Mesh] = [
        _rounded_block((0.1, -0.8, 0.0), (0.5, -0.45, 0.8), 0.03, 4),
        _rounded_block((0.1, 0.5, 0.0), (0.5, 0.8, 0.8), 0.03, 4),
        _box_lh((0.0, -0.8, 0.8), (0.55, 0.8, 0.83)),
        _box_lh((0.0, -0.8, 0.83), (0.01, 0.8, 0.88)),
        _box_lh((0.2, -0.75, 0.83), (0.45, 0.75, 1.0)),
        _box_lh((0.21, -0.75, 1.0), (0.24, 0.75, 1.02)),
        _box_lh((0.41, -0.75, 1.0), (0.44, 0.75, 1.02)),
        _rounded_block((0.15, -0.8, 0.83), (0.5, -0.45, 1.3), 0.04, 6),
        _box_lh((0.5, -0.45, 0.83), (0.52, 0.8, 1.4)),  # splash guard at the back
    ]
    # Chuck with three jaws and a turned workpiece.
    parts.append(
        revolve([(0.05, 0.0), (0.1, 0.01), (0.1, 0.07), (0.09, 0.08)], 2 * n, (xc, -0.45, zc), (0, 1, 0))
    )
    parts.append(_bolt_circle((xc, -0.37, zc), (0, 1, 0), 0.075, 6, 0.006, 0.005))
    for k in range(3):
        a = _TWO_PI * k / 3
        rot = _rot((0, 1, 0), a)
        parts.append(box((0.025, 0.04, 0.06), (0.0, 0.0, 0.06)).transformed(rot, (xc, -0.35, zc)))
    parts.append(
        revolve(
            [(0.025, 0.0), (0.025, 0.2), (0.02, 0.21), (0.02, 0.32), (0.015, 0.33)],
            n,
            (xc, -0.37, zc),
            (0, 1, 0),
        )
    )
    # Gearbox levers on the headstock front.
    for y, z in ((-0.72, 1.2), (-0.6, 1.2), (-0.72, 0.95), (-0.55, 0.95)):
        tip = np.array([0.07, y, z + 0.04])
        parts.append(cylinder((0.15, y, z), tip, 0.008, n2))
        parts.append(
            revolve([(0.01, 0.0), (0.016, 0.015), (0.012, 0.03), (0.005, 0.035)], n2, tip, (-1, 0, 0.5))
        )
    # Carriage, apron with handwheel, cross slide, compound and tool post.
    parts += [
        _box_lh((0.1, -0.1, 1.02), (0.45, 0.1, 1.06)),
        _box_lh((0.1, -0.15, 0.86), (0.2, 0.15, 1.02)),
        _box_lh((0.18, -0.06, 1.06), (0.42, 0.06, 1.1)),
        _box_lh((0.22, -0.05, 1.1), (0.34, 0.05, 1.13)),
        _box_lh((0.24, -0.04, 1.13), (0.3, 0.04, 1.19)),
        _box_lh((0.26, -0.12, 1.15), (0.28, -0.04, 1.17)),
        cylinder((0.42, 0.0, 1.08), (0.5, 0.0, 1.08), 0.008, n2),
    ]
    parts.append(_handwheel((0.08, -0.05, 0.94), (-1, 0, 0), 0.07, n, 3))
    parts.append(_handwheel((0.5, 0.0, 1.08), (1, 0, 0), 0.04, n2, 3))
    # Tailstock with quill and handwheel.
    parts += [
        _box_lh((0.2, 0.45, 1.02), (0.45, 0.7, 1.08)),
        _rounded_block((0.22, 0.47, 1.08), (0.38, 0.68, 1.18), 0.03, 4),
        cylinder((xc, 0.47, zc), (xc, 0.35, zc), 0.025, n),
        revolve([(0.02, 0.0), (0.005, 0.05)], n2, (xc, 0.35, zc), (0, -1, 0)),
    ]
    parts.append(_handwheel((xc, 0.73, zc), (0, 1, 0), 0.06, n, 3))
    # Lead screw and feed rod along the front of the bed.
    parts.append(cylinder((0.17, -0.45, 0.9), (0.17, 0.75, 0.9), 0.012, n2))
    parts.append(cylinder((0.17, -0.45, 0.86), (0.17, 0.75, 0.86), 0.01, n2))
    # Chuck guard (hinged cover) and work lamp.
    parts.append(_box_lh((0.15, -0.44, 1.26), (0.4, -0.3, 1.28)))
    parts.append(polyline_tube([(0.45, -0.5, 1.3), (0.45, -0.5, 1.55), (0.35, -0.35, 1.5)], 0.01, n2, 0.05))
    parts.append(
        revolve(
            [(0.012, 0.0), (0.035, 0.03), (0.05, 0.08), (0.045, 0.085)], n, (0.35, -0.35, 1.5), (0, 0, -1)
        )
    )
    return merge(*parts)


def _tool_cabinet(seg: int) -> Mesh:
    """Rolling tool cabinet, local frame: front at x = 0, 0.5 m deep, |y| <= 0.3 m."""
    n2 = max(8, seg // 2)
    parts: list[Mesh] = [_rounded_block((0.0, -0.3, 0.12), (0.5, 0.3, 1.05), 0.02, 4)]
    for k in range(6):
        z0 = 0.14 + k * 0.15
        parts.append(_box_lh((-0.01, -0.28, z0), (0.0, 0.28, z0 + 0.13)))
        parts.append(
            polyline_tube(
                [
                    (-0.01, -0.12, z0 + 0.1),
                    (-0.03, -0.12, z0 + 0.1),
                    (-0.03, 0.12, z0 + 0.1),
                    (-0.01, 0.12, z0 + 0.1),
                ],
                0.006,
                n2,
                0.012,
            )
        )
    for x in (0.06, 0.44):
        for y in (-0.24, 0.24):
            parts.append(_box_lh((x - 0.03, y - 0.025, 0.09), (x + 0.03, y + 0.025, 0.12)))
            parts.append(cylinder((x - 0.01, y - 0.015, 0.05), (x - 0.01, y + 0.015, 0.05), 0.05, 2 * n2))
    parts.append(
        polyline_tube(
            [(0.5, -0.25, 0.9), (0.56, -0.25, 0.9), (0.56, 0.25, 0.9), (0.5, 0.25, 0.9)], 0.012, n2, 0.03
        )
    )
    return merge(*parts)


def _gas_bottle_rack(seg: int) -> Mesh:
    """Two gas cylinders with valves and caps in a rack with hoops and chains."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = [
        _box_lh((0.0, -0.3, 0.0), (0.35, 0.3, 0.03)),
        _box_lh((0.32, -0.3, 0.03), (0.35, 0.3, 1.3)),
    ]
    for y in (-0.13, 0.13):
        c = np.array([0.16, y, 0.03])
        body = [
            (0.1, 0.0),
            (0.11, 0.02),
            (0.11, 1.2),
            (0.09, 1.3),
            (0.04, 1.36),
            (0.025, 1.37),
            (0.025, 1.42),
        ]
        parts.append(revolve(body, n, c))
        parts.append(cylinder(c + (0, 0, 1.42), c + (0, 0, 1.47), 0.015, n2))
        parts.append(cylinder(c + (0, 0, 1.44), c + (-0.05, 0, 1.44), 0.008, n2))
        parts.append(_handwheel(c + (0, 0, 1.5), (0, 0, 1), 0.03, n2, 3))
        for z in (0.7, 1.1):
            parts.append(torus(0.125, 0.006, n, 6, c + (0, 0, z)))
        # Chain from the rack to the bottle: alternating links.
        for k in range(8):
            p = np.array([0.33 - 0.011 * k, y + 0.1, 1.0])
            ax = (0, 1, 0) if k % 2 else (0, 0, 1)
            parts.append(torus(0.008, 0.0022, 12, 6, p, ax))
    return merge(*parts)


def _cart(seg: int) -> Mesh:
    """Two-level workshop trolley, local frame: front at x = 0, 0.5 m deep, |y| <= 0.35 m."""
    n, n2 = seg, max(8, seg // 2)
    parts: list[Mesh] = []
    for z in (0.2, 0.75):
        parts.append(_box_lh((0.0, -0.35, z), (0.5, 0.35, z + 0.02)))
        parts.append(_box_lh((0.0, -0.35, z + 0.02), (0.5, -0.34, z + 0.05)))
        parts.append(_box_lh((0.0, 0.34, z + 0.02), (0.5, 0.35, z + 0.05)))
    for x in (0.02, 0.48):
        for y in (-0.33, 0.33):
            parts.append(cylinder((x, y, 0.12), (x, y, 0.8), 0.012, n2))
            parts.append(_box_lh((x - 0.02, y - 0.02, 0.1), (x + 0.02, y + 0.02, 0.12)))
            parts.append(cylinder((x, y - 0.012, 0.05), (x, y + 0.012, 0.05), 0.05, n))
    parts.append(
        polyline_tube(
            [(0.5, -0.3, 0.78), (0.56, -0.3, 1.0), (0.56, 0.3, 1.0), (0.5, 0.3, 0.78)], 0.012, n2, 0.04
        )
    )
    parts.append(_box_lh((0.1, -0.25, 0.77), (0.35, 0.05, 0.92)))
    parts.append(_bottle((0.3, 0.2, 0.77), 0.05, 0.25, n))
    return merge(*parts)


def _ceiling_lamp(top, seg: int, drop: float = 0.35) -> Mesh:
    """Industrial pendant lamp hanging from the ceiling on a chain."""
    t = np.asarray(top, dtype=np.float64)
    parts = [cylinder(t, t + (0, 0, -0.02), 0.05, seg)]
    links = int(drop / 0.025)
    for k in range(links):
        ax = (1, 0, 0) if k % 2 else (0, 1, 0)
        parts.append(torus(0.012, 0.003, 12, 6, t + (0, 0, -0.03 - 0.022 * k), ax))
    head = t + (0, 0, -0.03 - 0.022 * links)
    parts.append(
        revolve(
            [(0.02, 0.0), (0.05, 0.04), (0.16, 0.14), (0.2, 0.2), (0.195, 0.205), (0.15, 0.16)],
            seg,
            head,
            (0, 0, -1),
        )
    )
    return merge(*parts)


def _cable_tray(p0, p1, width: float) -> Mesh:
    """Ladder cable tray between two points on a horizontal line (side rails and rungs)."""
    a = np.asarray(p0, dtype=np.float64)
    b = np.asarray(p1, dtype=np.float64)
    d = _unit(b - a)
    s = np.cross((0.0, 0.0, 1.0), d)
    rot = np.column_stack([d, s, np.cross(d, s)])
    L = float(np.linalg.norm(b - a))
    parts = [
        box((L, 0.01, 0.06), (L / 2, width / 2, 0.0)),
        box((L, 0.01, 0.06), (L / 2, -width / 2, 0.0)),
    ]
    for x in np.arange(0.15, L, 0.3):
        parts.append(box((0.03, width, 0.01), (x, 0.0, -0.025)))
    return merge(*parts).transformed(rot, a)


def _valve(center, axis, radius: float, seg: int) -> Mesh:
    """Gate valve body on a pipe with bonnet and handwheel (stem upwards)."""
    c = np.asarray(center, dtype=np.float64)
    d = _unit(np.asarray(axis, dtype=np.float64))
    up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    body = revolve(
        [(1.8 * radius, -1.2 * radius), (2.2 * radius, 0.0), (1.8 * radius, 1.2 * radius)], seg, c, d
    )
    bonnet = cylinder(c, c + up * 3.5 * radius, 1.1 * radius, seg)
    stem = cylinder(c + up * 3.5 * radius, c + up * 5.0 * radius, 0.3 * radius, max(8, seg // 2))
    return merge(body, bonnet, stem, _handwheel(c + up * 5.0 * radius, up, 2.5 * radius, seg, 4))
