"""Procedural triangle meshes for the obstacle geometry of the paper's benchmark scenes.

Schwarzer, Saha & Latombe ("Exact Collision Checking of Robot Paths", section 4) evaluate their
segment checker on scenes whose difficulty comes from the obstacles: thin tori (Fig. 1), a thin rod
carried by the robot (Fig. 2), wire cages (Fig. 6), a machine tool, a workshop and a car body with
tens of thousands of triangles (Fig. 7), and stacks of thin lattices (Fig. 8).  The original CAD
models are not available, so this module rebuilds comparable geometry procedurally: same kind of
thinness, same order of triangle counts, so that BVH traversal cost and the "easy to miss thin
obstacle" effect are both reproduced.

Robots are NOT built here (they come from URDF models elsewhere); only the fixed obstacles and the
tools a robot carries (welding gun, thin rod) are.

Conventions
-----------
* Units are metres (lengths) and radians (angles) unless a parameter name says ``_deg``.
* z is up; scene parts stand on the floor plane z = 0 unless stated otherwise.
* Everything is pure numpy and deterministic: there is no randomness at all, so the same arguments
  always give byte-identical ``vertices`` / ``triangles`` arrays (benchmarks must be repeatable).
* Triangles are oriented counter-clockwise seen from outside (right-hand normal points outward) for
  every closed solid; open shells (the car body) are oriented with normals pointing away from the
  enclosed space.  Scene parts are unions of closed solids that may interpenetrate (like a welded
  wire mesh); they are meant for collision/distance queries, not for boolean operations.

Scene parts at their default arguments (triangles; paper's count in brackets)
--------------------------------------------------------------------------------
* ``torus_obstacle()``   6,300   [6,300 each, Fig. 1]
* ``thin_rod()``            28   [Fig. 2]
* ``cage()``             1,480   [Fig. 6; wires 3 mm, 0.2 m gaps]
* ``welding_gun()``        812   [Fig. 6(b), 7(a)]
* ``machine_tool()``    34,666   [34,171, Fig. 7(a)]
* ``workshop()``        73,598   [74,681, Fig. 7(b)]
* ``car_body()``        19,752   [19,668, Fig. 7(c)]
* ``lattice_stack()``    2,016   [Fig. 8; three 5 x 5-hole grids]

Convert to coal with ``m = coal.BVHModelOBBRSS(); m.beginModel(mesh.n_triangles, mesh.n_vertices);
m.addVertices(mesh.vertices); m.addTriangles(mesh.triangles); m.endModel(); m.computeLocalAABB()``.

Modules
-------
* :mod:`~scenes.meshes.mesh` — :class:`Mesh` and :func:`merge`;
* :mod:`~scenes.meshes.primitives` — boxes, cylinders, tori, solids of revolution, tubes along
  polylines (``plates``, ``_geometry`` and ``_parts`` hold the private families the scenes share:
  flat solids, small geometric helpers, machine details);
* one module per scene part: :mod:`~scenes.meshes.thin_parts` (torus obstacle, thin rod),
  :mod:`~scenes.meshes.cages`, :mod:`~scenes.meshes.lattices`, :mod:`~scenes.meshes.welding_guns`,
  :mod:`~scenes.meshes.machine_tools`, :mod:`~scenes.meshes.workshops`, :mod:`~scenes.meshes.car_bodies`.

Every public name is importable from :mod:`scenes.meshes` itself (``scenes.meshes.cage``,
``from scenes.meshes import Mesh``), as listed in ``__all__``.
"""

from __future__ import annotations

from .cages import cage, cage_wire_axes
from .car_bodies import car_body
from .lattices import lattice, lattice_stack
from .machine_tools import machine_tool
from .mesh import Mesh, merge
from .primitives import box, cylinder, polyline_tube, revolve, torus
from .thin_parts import thin_rod, torus_obstacle
from .welding_guns import welding_gun, welding_gun_tip
from .workshops import (
    WORKSHOP_BASE_HEIGHT,
    WORKSHOP_BASE_RADIUS,
    WORKSHOP_FREE_HEIGHT,
    WORKSHOP_FREE_RADIUS,
    workshop,
)

__all__ = [
    "Mesh",
    "merge",
    "box",
    "cylinder",
    "torus",
    "revolve",
    "polyline_tube",
    "thin_rod",
    "cage_wire_axes",
    "cage",
    "torus_obstacle",
    "lattice",
    "lattice_stack",
    "welding_gun",
    "welding_gun_tip",
    "machine_tool",
    "workshop",
    "car_body",
    "WORKSHOP_FREE_RADIUS",
    "WORKSHOP_FREE_HEIGHT",
    "WORKSHOP_BASE_RADIUS",
    "WORKSHOP_BASE_HEIGHT",
]
