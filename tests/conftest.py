"""Shared worlds for the core tests: real robots among thin obstacles (1 mm wires, 2 mm plates,
a thin torus), built from coal primitives and numpy meshes."""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe


def torus_mesh(major: float, minor: float, n_major: int = 48, n_minor: int = 12):
    """Closed torus in the xy-plane around the origin (vertices, triangles)."""
    u = 2 * math.pi * np.arange(n_major) / n_major
    v = 2 * math.pi * np.arange(n_minor) / n_minor
    U, Vv = np.meshgrid(u, v, indexing="ij")
    x = (major + minor * np.cos(Vv)) * np.cos(U)
    y = (major + minor * np.cos(Vv)) * np.sin(U)
    z = minor * np.sin(Vv)
    V = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    F = []
    for i in range(n_major):
        for j in range(n_minor):
            a = i * n_minor + j
            b = ((i + 1) % n_major) * n_minor + j
            c = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor
            d = i * n_minor + (j + 1) % n_minor
            F += [[a, b, c], [a, c, d]]
    return V, np.array(F)


def tube_mesh(p0, p1, radius: float, sides: int = 6):
    """Closed thin tube between two points (a wire as a triangle mesh)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    axis = (p1 - p0) / np.linalg.norm(p1 - p0)
    tmp = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(axis, tmp)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    ang = 2 * math.pi * np.arange(sides) / sides
    ring = radius * (np.outer(np.cos(ang), e1) + np.outer(np.sin(ang), e2))
    V = np.vstack([p0 + ring, p1 + ring])
    F = []
    for i in range(sides):
        j = (i + 1) % sides
        F += [[i, j, sides + j], [i, sides + j, sides + i]]
    for i in range(1, sides - 1):
        F += [[0, i + 1, i], [sides, sides + i, sides + i + 1]]
    return V, np.array(F)


def rot(axis: str, angle: float) -> np.ndarray:
    return pin.utils.rotate(axis, angle)


def thin_world(robot: str) -> oe.CollisionWorld:
    """A robot among 1 mm wires (primitive and mesh), a 2 mm plate and a thin torus."""
    w = oe.CollisionWorld.from_robot(robot)
    # 1 mm diameter wire as a coal primitive, horizontal, in the arm's reach.
    w.add_obstacle("wire_prim", coal.Cylinder(0.0005, 2.0), (rot("y", math.pi / 2), np.array([0.0, 0.35, 0.45])))
    # 1 mm wire as a triangle mesh, vertical.
    V, F = tube_mesh([-0.35, -0.3, 0.0], [-0.35, -0.3, 1.2], 0.0005)
    w.add_obstacle("wire_mesh", oe.mesh(V, F))
    # 2 mm plate.
    w.add_obstacle("plate", coal.Box(0.002, 0.6, 0.6), [0.5, -0.2, 0.35])
    # Thin torus (tube radius 2 mm) standing upright.
    V, F = torus_mesh(0.18, 0.002)
    w.add_obstacle("torus", oe.mesh(V, F), (rot("x", math.pi / 2), np.array([0.1, -0.5, 0.45])))
    return w


@pytest.fixture(scope="session")
def ur5_thin() -> oe.CollisionWorld:
    return thin_world("ur5")


@pytest.fixture(scope="session")
def panda_thin() -> oe.CollisionWorld:
    return thin_world("panda")


def free_configurations(world: oe.CollisionWorld, n: int, rng: np.random.Generator) -> list[np.ndarray]:
    out = []
    while len(out) < n:
        q = world.random_configuration(rng)
        if world.is_valid(q):
            out.append(q)
    return out
