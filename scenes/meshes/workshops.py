"""The workshop of the paper's Fig. 7(b) around a robot at the origin, and the free space it keeps
for that robot (``WORKSHOP_FREE_*``, ``WORKSHOP_BASE_*``).
"""

from __future__ import annotations

import numpy as np

from ._geometry import _count
from ._parts import _pipe_clamp, _pipe_run
from ._workshop_parts import (
    _cable_reel,
    _cable_tray,
    _cart,
    _ceiling_lamp,
    _drill_press,
    _gas_bottle_rack,
    _lathe,
    _shelf_unit,
    _tool_cabinet,
    _valve,
    _workbench,
)
from .mesh import Mesh, merge
from .primitives import _placed, cylinder

__all__ = ["WORKSHOP_FREE_RADIUS", "WORKSHOP_FREE_HEIGHT", "WORKSHOP_BASE_RADIUS", "WORKSHOP_BASE_HEIGHT", "workshop"]


# Free space kept for a robot standing at the origin (see workshop()).
WORKSHOP_FREE_RADIUS = 0.7  # m, horizontal, for all geometry below WORKSHOP_FREE_HEIGHT
WORKSHOP_FREE_HEIGHT = 2.5  # m
WORKSHOP_BASE_RADIUS = 1.0  # m, horizontal, for all geometry below WORKSHOP_BASE_HEIGHT
WORKSHOP_BASE_HEIGHT = 0.6  # m


def workshop(segments: int = 22) -> Mesh:
    """Workshop around a robot standing at the origin, 73,598 triangles (paper: 74,681).

    Contents: a workbench with drawers, pegboard with hanging tools, vice, bench grinder, toolbox,
    cans, a workpiece and a lamp (in front, +x); a steel shelf with boxes, bins, bottles, cans,
    cable reels and hose coils (+y); an engine lathe (-x); a pillar drill (-y); a tool cabinet,
    a gas-bottle rack and a trolley in the corners; pipes with bends, flanges, clamps and valves
    along the walls (x = -2.9 m, y = +2.9 m) and under the ceiling (z ~ 2.9 m), compressed-air
    drops, a ladder cable tray and pendant lamps.  Walls, floor and ceiling planes themselves are
    not included (the robot base stands on the floor; add planes separately if wanted).

    Free region (``WORKSHOP_FREE_*`` / ``WORKSHOP_BASE_*``, checked triangle by triangle in the
    tests): no triangle comes closer than 0.7 m horizontally to the z axis below z = 2.5 m, and
    none closer than 1.0 m below z = 0.6 m (room for the base).  Only ceiling pipes and a
    pendant lamp (all above 2.6 m) pass over the robot.
    Reachable obstacles start right outside: the workbench edge at 0.75 m (top at 0.9 m),
    the pillar-drill table at 1.0 m, the shelf front at 1.05 m, the lathe front at 1.1 m.

    Parameters
    ----------
    segments : base tessellation of round parts (sides of a full circle); the triangle count
        grows about linearly with it (73,598 at the default 22; 59k at 16, 98k at 32).
    """
    n = _count(segments, "segments", 8)
    n2 = max(8, n // 2)
    parts: list[Mesh] = []

    def place(mesh: Mesh, psi: float, rho: float) -> None:
        # Local frames put the object's front at x = 0 facing -x; turning by psi about z makes
        # that front face the origin from distance rho.
        parts.append(_placed(mesh, (rho * np.cos(psi), rho * np.sin(psi), 0.0), psi))

    place(_workbench(n), 0.0, 0.75)
    place(_shelf_unit(n), np.pi / 2, 1.05)
    place(_lathe(n), np.pi, 1.1)
    place(_drill_press(n), -np.pi / 2, 1.0)
    place(_tool_cabinet(n), 3 * np.pi / 4, 1.5)
    place(_gas_bottle_rack(n), -np.pi / 4, 1.7)
    place(_cart(n), np.deg2rad(-125.0), 1.3)

    # Pipes along the back wall (y = 2.9) and the left wall (x = -2.9), with clamps and valves.
    r_main, r_small = 0.05, 0.025
    for k, z in enumerate((2.2, 2.45)):
        y = 2.85 - 0.12 * k
        parts.append(
            _pipe_run(
                [(2.7, y, 0.3), (2.7, y, z), (-2.7 + 0.12 * k, y, z), (-2.7 + 0.12 * k, -2.7, z)],
                r_main,
                n,
                0.15,
                1.0,
            )
        )
        for x in np.arange(-2.2, 2.5, 0.8):
            parts.append(_pipe_clamp((x, y, z), (1, 0, 0), (0, 1, 0), r_main, n))
        for yy in np.arange(-2.2, 2.3, 0.8):
            parts.append(_pipe_clamp((-2.7 + 0.12 * k, yy, z), (0, 1, 0), (-1, 0, 0), r_main, n))
        parts.append(_valve((1.2 - 0.6 * k, y, z), (1, 0, 0), r_main, n))
    parts.append(_pipe_run([(-2.85, 2.6, 1.0), (-2.85, -2.6, 1.0)], r_small, n2, 0.1, 0.9))
    for yy in np.arange(-2.4, 2.5, 0.6):
        parts.append(_pipe_clamp((-2.85, yy, 1.0), (0, 1, 0), (-1, 0, 0), r_small, n2))
    # Ceiling mains and drops to the machines (drops stay outside the robot's free cylinder).
    parts.append(_pipe_run([(-2.7, -0.6, 2.9), (2.7, -0.6, 2.9)], 0.04, n, 0.12, 1.2))
    parts.append(_pipe_run([(0.9, -2.7, 2.95), (0.9, 2.7, 2.95)], 0.03, n, 0.1, 1.2))
    parts.append(_pipe_run([(0.9, 0.8, 2.95), (1.45, 0.8, 2.95), (1.45, 0.8, 1.25)], r_small, n2, 0.08))
    parts.append(_valve((1.45, 0.8, 1.6), (0, 0, 1), r_small, n2))
    parts.append(_cable_reel((1.45, 0.8, 1.15), (1, 0, 0), 0.09, 0.08, n))
    parts.append(_pipe_run([(0.0, -0.6, 2.9), (0.0, -1.7, 2.9), (0.0, -1.7, 1.85)], r_small, n2, 0.08))
    parts.append(_pipe_run([(-1.9, -0.6, 2.9), (-1.9, -1.0, 2.9), (-1.9, -1.0, 1.6)], r_small, n2, 0.08))
    for x in np.arange(-2.4, 2.5, 0.8):
        parts.append(cylinder((x, -0.6, 2.9), (x, -0.6, 3.2), 0.008, 8))  # hanger rods
    parts.append(_cable_tray((-2.5, 1.8, 2.8), (2.5, 1.8, 2.8), 0.3))
    for x in (-1.5, 0.0, 1.5):
        parts.append(_ceiling_lamp((x, 0.6, 3.2), n))
    return merge(*parts)
