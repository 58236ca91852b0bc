"""The machine tool of the paper's Fig. 7(a): a machining centre with its enclosure, spindle
head, table and the details that make up its triangle count.
"""

from __future__ import annotations

import numpy as np

from ._geometry import _TWO_PI, _count, _rz, _vec3
from ._parts import (
    _bellows,
    _bolt_circle,
    _drag_chain,
    _handwheel,
    _levelling_foot,
    _loc_line_hose,
    _pipe_run,
    _servo_motor,
    _tool_holder,
)
from .mesh import Mesh, merge
from .plates import _placed_panel, _rounded_block
from .primitives import _box_lh, _placed, box, cylinder, polyline_tube, revolve, torus

__all__ = ["machine_tool"]


def machine_tool(position=(0.7, 0.0, 0.0), yaw: float = 0.0, segments: int = 22) -> Mesh:
    """Vertical machining centre in a sheet-metal enclosure, ~34,000 triangles (paper: 34,171).

    Local frame (before placement): origin on the floor at the middle of the front face, +x points
    into the machine, y to its left, z up.  The enclosure spans x in [0, 1.83], |y| <= 1.14,
    z in [0, 2.3]; the control pendant and door handle stick out in front (x >= -0.31), the
    electrical cabinet behind (x <= 2.06), the coolant tank on the +y side (y <= 1.69) and the
    signal tower on the roof (z <= 2.71).  The front door opening (|y| < 0.55, 0.8 <= z <= 1.9)
    faces -x so a robot in front reaches the table (top at z = 0.87 m, x in [0.4, 1.0]) and the
    spindle through it.

    Parts: levelling feet, bed, linear guides and carriages, saddle, T-slot table with vice,
    workpiece and clamping kit, way bellows, column with ribs, spindle head with finned spindle
    motor, spindle, tool holder, coolant ring and two segmented coolant hoses, drag chain,
    20-pocket tool carousel, servo motors, enclosure panels (front with door opening, hatch and
    window, sides with windows, back, roof with vents), corner posts, a parked sliding door with
    window and handle, door rails, splash guards, a guard rail, a light bar, a control pendant on
    a swing arm, a signal tower, an electrical cabinet, and a coolant tank with pump and pipe.

    Parameters
    ----------
    position : (3,) world position of the local origin in metres (default: front face at x = 0.7 m,
        facing a robot standing at the origin).
    yaw : rotation about z in radians applied before the translation.
    segments : base tessellation of round parts (sides of a full circle).  The triangle count
        grows about linearly with it (34,666 at the default 22; 26k at 16, 49k at 32).
    """
    n = _count(segments, "segments", 8)
    n2 = max(8, n // 2)
    n4 = max(4, n // 4)
    parts: list[Mesh] = []
    add = parts.append

    # --- base: feet and bed -----------------------------------------------------------------
    for x in (0.35, 1.05, 1.65):
        for y in (-0.75, 0.75):
            add(_levelling_foot((x, y, 0.0), n))
    add(_rounded_block((0.25, -0.85, 0.09), (1.75, 0.85, 0.6), 0.05, n4))
    # Chip trough in front of the bed, sloping plates guiding chips to the conveyor.
    add(_box_lh((0.08, -0.85, 0.55), (0.25, 0.85, 0.58)))
    add(_box_lh((0.08, -0.85, 0.58), (0.1, 0.85, 0.7)))

    # --- X/Y axes: rails, carriages, saddle, table -----------------------------------------
    for y in (-0.35, 0.35):
        add(_box_lh((0.3, y - 0.015, 0.6), (1.2, y + 0.015, 0.63)))
        for x in (0.5, 0.85):
            add(_rounded_block((x - 0.05, y - 0.03, 0.615), (x + 0.05, y + 0.03, 0.645), 0.006, 3))
    add(_rounded_block((0.45, -0.45, 0.645), (0.95, 0.45, 0.745), 0.03, n4))
    for x in (0.55, 0.85):
        add(_box_lh((x - 0.015, -0.6, 0.745), (x + 0.015, 0.6, 0.76)))
    add(_box_lh((0.4, -0.65, 0.76), (1.0, 0.65, 0.84)))
    slot_w, rib_xs = 0.018, np.linspace(0.4, 1.0, 6)
    for xa, xb in zip(rib_xs[:-1], rib_xs[1:], strict=True):
        # T-slot table: raised ribs between the slots (the slots run along y).
        add(
            _box_lh(
                (xa + slot_w / 2 if xa > 0.4 else xa, -0.65, 0.84),
                (xb - slot_w / 2 if xb < 1.0 else xb, 0.65, 0.87),
            )
        )
    add(_bellows((0.3, -0.45, 0.6), (0.45, 0.45, 0.74), 0, 8))
    add(_bellows((0.95, -0.45, 0.6), (1.22, 0.45, 0.74), 0, 12))
    add(_bellows((0.5, -0.85, 0.66), (0.9, -0.65, 0.75), 1, 6))
    add(_bellows((0.5, 0.65, 0.66), (0.9, 0.85, 0.75), 1, 6))
    # Machine vise and a workpiece on the table.
    add(_box_lh((0.55, -0.25, 0.87), (0.85, 0.25, 0.93)))
    add(_box_lh((0.55, -0.25, 0.93), (0.85, -0.2, 0.99)))
    add(_box_lh((0.55, 0.05, 0.93), (0.85, 0.1, 0.99)))
    add(_box_lh((0.6, -0.2, 0.95), (0.8, 0.05, 1.02)))
    add(cylinder((0.7, 0.25, 0.9), (0.7, 0.4, 0.9), 0.01, n2))
    add(cylinder((0.62, 0.4, 0.9), (0.78, 0.4, 0.9), 0.008, n2))
    # Clamping kits: step blocks and studs along the slots.
    for k, y in enumerate((-0.5, -0.4, 0.4, 0.5)):
        add(_box_lh((0.45, y - 0.02, 0.87), (0.52, y + 0.02, 0.9 + 0.01 * k)))
        add(cylinder((0.88, y, 0.87), (0.88, y, 0.95), 0.008, n2))
        add(cylinder((0.88, y, 0.93), (0.88, y, 0.945), 0.016, 6))

    # --- column and Z axis --------------------------------------------------------------------
    add(_rounded_block((1.25, -0.45, 0.6), (1.7, 0.45, 2.15), 0.06, n4))
    for y in (-0.47, 0.47):
        for z in np.linspace(0.75, 2.0, 6):
            add(_box_lh((1.3, y - 0.02, z - 0.012), (1.68, y + 0.02, z + 0.012)))
    for y in (-0.3, 0.3):
        add(_box_lh((1.22, y - 0.018, 0.8), (1.25, y + 0.018, 2.1)))
    add(_servo_motor((1.47, 0.0, 2.15), (0, 0, 1), n))
    add(_servo_motor((0.3, 0.0, 0.67), (-1, 0, 0), n))
    add(_servo_motor((0.7, -0.85, 0.8), (0, -1, 0), n))
    # Column bellows above and below the head.
    add(_bellows((1.2, -0.22, 0.9), (1.25, 0.22, 1.35), 2, 10))

    # --- spindle head -------------------------------------------------------------------------
    add(_rounded_block((0.85, -0.25, 1.35), (1.22, 0.25, 1.85), 0.06, n4))
    add(_box_lh((1.18, -0.3, 1.38), (1.25, 0.3, 1.82)))  # carriage plate riding the column rails
    # Finned spindle motor on top of the head: many cooling fins, each a step of the profile.
    fins = [(0.09, 0.0), (0.1, 0.01)]
    for k in range(14):
        z = 0.02 + 0.018 * k
        fins += [(0.1, z), (0.125, z + 0.003), (0.125, z + 0.009), (0.1, z + 0.012)]
    fins += [(0.1, 0.28), (0.08, 0.3), (0.04, 0.31)]
    add(revolve(fins, 2 * n, base=(1.0, 0.0, 1.85)))
    # Spindle cartridge and nose below the head.
    add(
        revolve(
            [
                (0.0, 1.35),
                (0.1, 1.35),
                (0.1, 1.3),
                (0.085, 1.28),
                (0.085, 1.22),
                (0.06, 1.2),
                (0.04, 1.19),
                (0.0, 1.19),
            ],
            2 * n,
            base=(1.0, 0.0, 0.0),
        )
    )
    add(_bolt_circle((1.0, 0.0, 1.3), (0, 0, -1), 0.092, 8, 0.006, 0.006))
    add(_tool_holder((1.0, 0.0, 1.19 - 0.16 + 0.03), (0, 0, 1), n, length=0.16))
    # Coolant ring with nozzles around the spindle nose, and two loc-line hoses.
    add(torus(0.11, 0.01, 2 * n, n4 + 4, (1.0, 0.0, 1.24)))
    for k in range(6):
        a = _TWO_PI * k / 6
        p = np.array([1.0 + 0.11 * np.cos(a), 0.11 * np.sin(a), 1.24])
        add(cylinder(p, p + (-0.02 * np.cos(a), -0.02 * np.sin(a), -0.04), 0.004, 8))
    add(_loc_line_hose([(0.88, 0.2, 1.4), (0.88, 0.2, 1.3), (0.93, 0.12, 1.15), (0.98, 0.04, 1.08)], n2))
    add(_loc_line_hose([(0.88, -0.2, 1.4), (0.88, -0.2, 1.3), (0.93, -0.12, 1.15), (0.98, -0.04, 1.08)], n2))
    add(_drag_chain([(1.3, 0.5, 2.1), (1.3, 0.5, 1.95), (1.1, 0.3, 1.9), (1.1, 0.27, 1.75)], 0.06))

    # --- tool carousel beside the column ------------------------------------------------------
    cz, cx, cy = 1.95, 1.25, 0.76  # disc edge stays inside the side panel (y < 1.07)
    add(cylinder((cx, cy, cz), (cx, cy, cz + 0.03), 0.3, 2 * n))
    add(cylinder((cx, cy, cz + 0.03), (cx, cy, cz + 0.12), 0.06, n))
    add(_servo_motor((cx, cy, cz + 0.12), (0, 0, 1), n, size=0.1, length=0.15))
    add(_box_lh((1.3, 0.45, 1.97), (1.45, 0.6, 2.05)))  # bracket to the column
    for k in range(20):
        a = _TWO_PI * k / 20
        p = np.array([cx + 0.25 * np.cos(a), cy + 0.25 * np.sin(a), cz])
        # Pocket sleeve, then the holder hanging below it (cutter tip pointing down).
        add(cylinder(p + (0, 0, -0.03), p, 0.036, n2))
        add(_tool_holder(p + (0, 0, -0.03 - 0.16), (0, 0, 1), n2, length=0.16))

    # --- enclosure ----------------------------------------------------------------------------
    H, D, W = 2.3, 1.8, 2.2
    # Front panel (plane x in [0, 0.03]): door opening, chip-hatch, small inspection window.
    add(
        _placed_panel(
            (0.0, -W / 2, 0.0),
            (0, 1, 0),
            (0, 0, 1),
            W,
            H,
            0.03,
            [(0.55, 1.65, 0.8, 1.9), (1.8, 2.05, 0.15, 0.45), (1.8, 2.05, 1.2, 1.6)],
        )
    )
    # Side panels with windows (u along the wall, v up; the thickness points into the machine).
    add(_placed_panel((0.0, W / 2, 0.0), (1, 0, 0), (0, 0, 1), D, H, 0.03, [(0.4, 1.2, 1.0, 1.7)]))
    add(_placed_panel((D, -W / 2, 0.0), (-1, 0, 0), (0, 0, 1), D, H, 0.03, [(0.6, 1.4, 1.0, 1.7)]))
    add(_box_lh((D, -W / 2, 0.0), (D + 0.03, W / 2, H)))  # back panel
    vents = [
        (0.2 + 0.25 * i, 0.35 + 0.25 * i, 0.3 + 0.3 * j, 0.4 + 0.3 * j) for i in range(4) for j in range(6)
    ]
    add(_placed_panel((0.0, -W / 2, H - 0.03), (1, 0, 0), (0, 1, 0), 1.2, W, 0.03, vents))
    add(_box_lh((1.2, -W / 2, H - 0.03), (D, W / 2, H)))
    for x, y in ((-0.02, -W / 2), (-0.02, W / 2), (D + 0.02, -W / 2), (D + 0.02, W / 2)):
        add(_rounded_block((x - 0.04, y - 0.04, 0.0), (x + 0.04, y + 0.04, H + 0.02), 0.03, n4))
    # Sliding door parked to the left of the opening, on rails in front of the panel.
    add(_box_lh((-0.09, -W / 2, 1.93), (-0.01, W / 2, 1.98)))
    add(_box_lh((-0.09, -W / 2, 0.72), (-0.01, W / 2, 0.77)))
    add(_placed_panel((-0.06, 0.5, 0.77), (0, 1, 0), (0, 0, 1), 0.6, 1.16, 0.025, [(0.1, 0.5, 0.3, 0.9)]))
    add(
        polyline_tube(
            [(-0.06, 0.56, 1.1), (-0.12, 0.56, 1.1), (-0.12, 0.56, 1.5), (-0.06, 0.56, 1.5)], 0.012, n2, 0.03
        )
    )
    # Splash guards around the table and a guard rail along the opening's lower edge.
    add(_box_lh((0.05, -0.85, 0.75), (0.07, 0.85, 0.8)))
    for y in (-0.85, 0.83):
        add(_box_lh((0.07, y, 0.75), (1.2, y + 0.02, 1.0)))
    add(
        polyline_tube(
            [(0.0, -0.6, 0.8), (-0.12, -0.6, 0.85), (-0.12, 0.6, 0.85), (0.0, 0.6, 0.8)], 0.015, n2, 0.04
        )
    )
    # Interior LED light bar.
    add(cylinder((0.15, -0.8, 2.15), (0.15, 0.8, 2.15), 0.025, n2))

    # --- control pendant on a swing arm (front right) ----------------------------------------
    add(
        polyline_tube(
            [(0.02, -1.05, 2.0), (-0.1, -1.05, 2.0), (-0.1, -1.0, 1.75), (-0.15, -0.95, 1.6)], 0.025, n2, 0.06
        )
    )
    pend_rot = _rz(np.deg2rad(-15.0))
    pendant_c = np.array([-0.18, -0.9, 1.35])
    add(_rounded_block((-0.06, -0.22, -0.25), (0.06, 0.22, 0.25), 0.02, n4).transformed(pend_rot, pendant_c))
    add(box((0.01, 0.3, 0.22), (-0.065, 0.0, 0.1)).transformed(pend_rot, pendant_c))  # screen
    for i in range(4):
        for j in range(5):
            p = pend_rot @ np.array([-0.06, -0.16 + 0.08 * j, -0.05 - 0.045 * i]) + pendant_c
            add(cylinder(p, p + pend_rot @ np.array([-0.012, 0, 0]), 0.012, n2))
    estop = pend_rot @ np.array([-0.06, 0.16, -0.2]) + pendant_c
    add(
        revolve(
            [(0.015, 0.0), (0.015, 0.015), (0.03, 0.02), (0.03, 0.035), (0.02, 0.04)],
            n,
            estop,
            pend_rot @ (-1, 0, 0),
        )
    )
    add(
        _handwheel(pend_rot @ np.array([-0.06, -0.12, -0.2]) + pendant_c, pend_rot @ (-1, 0, 0), 0.035, n2, 3)
    )

    # --- signal tower, cabinet, chip conveyor ---------------------------------------------------
    tower = [(0.02, 0.0), (0.02, 0.1), (0.035, 0.1)]
    for k in range(4):
        z = 0.1 + 0.07 * k
        tower += [(0.035, z + 0.06), (0.033, z + 0.065), (0.035, z + 0.07)]
    tower += [(0.03, 0.4), (0.01, 0.41)]
    add(revolve(tower, n, base=(0.2, -0.95, H)))
    add(_rounded_block((1.83, -1.0, 0.0), (2.0, -0.2, 1.9), 0.02, n4))
    for z in (0.8, 1.2):
        add(
            polyline_tube(
                [(2.0, -0.25, z), (2.05, -0.25, z), (2.05, -0.25, z + 0.15), (2.0, -0.25, z + 0.15)],
                0.01,
                n2,
                0.025,
            )
        )
    for y in (-0.8, -0.45):
        add(cylinder((2.0, y, 1.6), (2.03, y, 1.6), 0.07, n))
        add(torus(0.06, 0.006, n, 6, (2.035, y, 1.6), (1, 0, 0)))
    # Coolant tank with pump beside the machine; its delivery pipe enters through the side window.
    add(_box_lh((0.3, 1.16, 0.0), (1.6, 1.45, 0.45)))
    add(_rounded_block((1.25, 1.16, 0.45), (1.55, 1.45, 0.8), 0.03, n4))
    add(_servo_motor((1.4, 1.45, 0.62), (0, 1, 0), n, size=0.12, length=0.18))
    add(_pipe_run([(0.9, 1.3, 0.45), (0.9, 1.3, 1.4), (0.9, 0.95, 1.4)], 0.02, n2, 0.06))
    mesh = merge(*parts)
    return _placed(mesh, _vec3(position, "position"), float(yaw))
