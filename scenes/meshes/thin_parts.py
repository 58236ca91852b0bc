"""The thin parts of the paper's Figs. 1 and 2: the thin torus obstacle and the thin rod a robot
carries.
"""

from __future__ import annotations

from ._geometry import _positive
from .mesh import Mesh
from .primitives import cylinder, torus

__all__ = ["thin_rod", "torus_obstacle"]


def thin_rod(length: float = 1.0, radius: float = 0.005, segments: int = 8) -> Mesh:
    """Long thin closed rod along +z from the origin (the tool carried in the paper's Fig. 2).

    Parameters
    ----------
    length : rod length in metres (from z = 0 to z = length).
    radius : rod radius in metres.
    segments : sides of the cross-section.  4*segments - 4 triangles (28 by default).
    """
    return cylinder((0.0, 0.0, 0.0), (0.0, 0.0, _positive(length, "length")), radius, segments, caps=True)


def torus_obstacle(
    major_radius: float = 0.25,
    minor_radius: float = 0.01,
    n_major: int = 105,
    n_minor: int = 30,
    center=(0.0, 0.0, 0.0),
    axis=(0.0, 0.0, 1.0),
) -> Mesh:
    """Thin torus obstacle of the paper's Fig. 1 (6,300 triangles at the defaults).

    Parameters
    ----------
    major_radius : ring radius in metres (0.25 m).
    minor_radius : tube radius in metres (1 cm: thin, so coarse sampling misses it).
    n_major, n_minor : tessellation; 2 * n_major * n_minor triangles (105 * 30 * 2 = 6,300).
    center : (3,) centre in metres.
    axis : (3,) symmetry axis; default z, so a linkage standing on the floor threads through it.
    """
    return torus(major_radius, minor_radius, n_major, n_minor, center, axis)
