"""Small demo worlds (``ompl-exact check``): an example-robot-data arm among thin obstacles.

Obstacle sets (combine with commas): ``cage`` (box cage of 3 mm wires around the arm, one BVH,
paper Fig. 6), ``wires`` (1 mm horizontal and vertical wires), ``plate`` (2 mm plate), ``torus``
(thin torus, 2 mm tube), ``none``.
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin

from ompl_exact.errors import UnknownNameError
from ompl_exact.geometry import mesh
from ompl_exact.world import CollisionWorld

from . import meshes  # the procedural obstacle meshes

__all__ = ["OBSTACLE_SETS", "demo_world"]

OBSTACLE_SETS = ("cage", "wires", "plate", "torus", "none")


def demo_world(robot: str = "ur5", obstacles: str = "cage") -> CollisionWorld:
    """``robot`` (example-robot-data name) at the origin with the named obstacle sets.

    Args:
        obstacles: comma-separated names from :data:`OBSTACLE_SETS`.
    """

    world = CollisionWorld.from_robot(robot)
    names = [n.strip() for n in obstacles.split(",") if n.strip()]
    for name in names:
        if name not in OBSTACLE_SETS:
            raise UnknownNameError("obstacle set", name, OBSTACLE_SETS)
    for name in names:
        if name == "cage":
            m = meshes.cage(wire_radius=0.003)
            world.add_obstacle("cage", mesh(m.vertices, m.triangles))
        elif name == "wires":
            R = pin.utils.rotate("y", math.pi / 2)
            world.add_obstacle("wire_x", coal.Cylinder(0.0005, 2.0), (R, np.array([0.0, 0.35, 0.45])))
            world.add_obstacle("wire_z", coal.Cylinder(0.0005, 1.2), [-0.35, -0.3, 0.6])
        elif name == "plate":
            world.add_obstacle("plate", coal.Box(0.002, 0.6, 0.6), [0.5, -0.2, 0.35])
        elif name == "torus":
            m = meshes.torus(0.18, 0.002, 64, 12)
            R = pin.utils.rotate("x", math.pi / 2)
            world.add_obstacle("torus", mesh(m.vertices, m.triangles), (R, np.array([0.1, -0.5, 0.45])))
    return world
