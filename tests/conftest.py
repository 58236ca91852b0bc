"""Shared worlds for the core tests: real robots among thin obstacles (1 mm wires, 2 mm plates,
a thin torus), built from coal primitives and numpy meshes."""

from __future__ import annotations

import math
import os
import threading

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from ompl_exact import robots as _robots
from oracle import Oracle, urdf_exclusions

# Subprocesses the tests start (`python -m ompl_exact.cli ...`, `python -c ...`) run from the repository
# root; without this they would import the source tree (cwd first on sys.path) instead of the
# installed package — whose compiled core the source tree does not have. PYTHONPATH, if set
# (a development checkout), still applies.
os.environ["PYTHONSAFEPATH"] = "1"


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


def gadget_world() -> oe.CollisionWorld:
    """Every supported joint type (aligned and unaligned, revolute and prismatic) and every
    rebuilt geometry kind (box, sphere, cylinder, capsule, cone, ellipsoid, mesh), among thin
    obstacles. Primitives keep the oracle cheap."""
    model = pin.Model()
    gm = pin.GeometryModel()

    def joint(parent, jm, placement, name, lo, hi):
        return model.addJoint(parent, jm, placement, name, np.array([1e3]), np.array([1e3]), np.array([lo]),
                              np.array([hi]))

    j1 = joint(0, pin.JointModelPX(), pin.SE3(rot("z", 0.3), np.array([0.05, 0.0, 0.3])), "px", -0.3, 0.3)
    axis = np.array([0.2, 0.5, 0.84])
    j2 = joint(j1, pin.JointModelRevoluteUnaligned(axis / np.linalg.norm(axis)),
               pin.SE3(rot("x", 0.2), np.array([0.0, 0.05, 0.1])), "ru", -2.5, 2.5)
    j3 = joint(j2, pin.JointModelRY(), pin.SE3(rot("z", -0.4), np.array([0.25, 0.0, 0.0])), "ry", -2.0, 2.0)
    paxis = np.array([0.6, -0.3, 0.74])
    j4 = joint(j3, pin.JointModelPrismaticUnaligned(paxis / np.linalg.norm(paxis)),
               pin.SE3(np.eye(3), np.array([0.2, 0.0, 0.0])), "pu", -0.1, 0.15)
    j5 = joint(j4, pin.JointModelRX(), pin.SE3(rot("y", 0.7), np.array([0.15, 0.02, 0.0])), "rx", -3.0, 3.0)
    j6 = joint(j5, pin.JointModelPZ(), pin.SE3(rot("x", -0.5), np.array([0.1, 0.0, 0.0])), "pz", -0.08, 0.08)
    j7 = joint(j6, pin.JointModelPY(), pin.SE3(np.eye(3), np.array([0.05, 0.0, 0.05])), "py", -0.05, 0.05)
    j8 = joint(j7, pin.JointModelRZ(), pin.SE3(rot("y", -0.3), np.array([0.05, 0.0, 0.0])), "rz", -3.0, 3.0)
    V, F = tube_mesh([0.0, 0.0, 0.0], [0.2, 0.0, 0.0], 0.012, sides=5)
    bodies = [
        (j1, coal.Capsule(0.03, 0.2), pin.SE3(rot("y", math.pi / 2), np.array([0.1, 0.0, 0.0]))),
        (j2, coal.Box(0.24, 0.04, 0.03), pin.SE3(np.eye(3), np.array([0.12, 0.0, 0.0]))),
        (j3, coal.Cylinder(0.015, 0.18), pin.SE3(rot("y", math.pi / 2), np.array([0.1, 0.0, 0.0]))),
        (j4, oe.mesh(V, F), pin.SE3.Identity()),
        (j5, coal.Cone(0.03, 0.1), pin.SE3(rot("y", math.pi / 2), np.array([0.05, 0.0, 0.0]))),
        (j6, coal.Sphere(0.025), pin.SE3(np.eye(3), np.array([0.03, 0.0, 0.0]))),
        (j7, coal.Ellipsoid(0.04, 0.015, 0.02), pin.SE3(rot("z", 0.4), np.array([0.02, 0.0, 0.0]))),
        (j8, coal.Box(0.08, 0.01, 0.01), pin.SE3(np.eye(3), np.array([0.04, 0.0, 0.0]))),
    ]
    for i, (j, g, M) in enumerate(bodies):
        gm.addGeometryObject(pin.GeometryObject(f"body{i}", j, 0, M, g))
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_obstacle("wire", coal.Capsule(0.0005, 1.5), (rot("x", math.pi / 2), np.array([0.45, 0.0, 0.35])))
    w.add_obstacle("plate", coal.Box(0.6, 0.6, 0.002), [0.3, 0.0, 0.05])
    Vw, Fw = tube_mesh([0.2, -0.4, 0.7], [0.2, 0.4, 0.2], 0.0005)
    w.add_obstacle("wire_mesh", oe.mesh(Vw, Fw))
    w.add_obstacle("ball", coal.Sphere(0.05), [0.0, 0.35, 0.45])
    return w


#: The gadget's bodies in chain order (consecutive ones are adjacent links).
GADGET_CHAIN = [f"body{i}" for i in range(8)]


def slider_world(obstacle, placement, body=None):
    """One prismatic joint along x in [-1, 1] m carrying a 1 cm sphere (λ = |Δx| exactly)."""
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slide", np.array([1e3]), np.array([1e3]),
                       np.array([-1.0]), np.array([1.0]))
    gm = pin.GeometryModel()
    gm.addGeometryObject(pin.GeometryObject("ball", j, 0, pin.SE3.Identity(), body or coal.Sphere(0.01)))
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_obstacle("obstacle", obstacle, placement)
    return w


@pytest.fixture(scope="session")
def gadget() -> oe.CollisionWorld:
    return gadget_world()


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


def mixed_segments(world: oe.CollisionWorld, rng: np.random.Generator, n: int,
                   scale: tuple[float, float]) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` segments between free configurations: even ones to another random free configuration,
    odd ones a random direction of length ``U(scale)`` [rad or m] (or, if that end collides, the
    other configuration)."""
    qs = free_configurations(world, 2 * n, rng)
    out = []
    for i in range(n):
        qa = qs[2 * i]
        if i % 2:
            d = rng.normal(size=world.nq)
            qb = np.clip(qa + d / np.linalg.norm(d) * rng.uniform(*scale), world.lower, world.upper)
            qb = qb if world.is_valid(qb) else qs[2 * i + 1]
        else:
            qb = qs[2 * i + 1]
        out.append((qa, qb))
    return out


def walk_paths(world: oe.CollisionWorld, rng: np.random.Generator, n_paths: int, n_points: int,
               step: float) -> list[list[np.ndarray]]:
    """Random-walk paths of ``n_points`` from free configurations, steps of ``step`` [rad or m]."""
    out = []
    for q in free_configurations(world, n_paths, rng):
        path = [q]
        for _ in range(n_points - 1):
            d = rng.normal(size=world.nq)
            path.append(np.clip(path[-1] + step * d / np.linalg.norm(d), world.lower, world.upper))
        out.append(path)
    return out


def robot_exclusions(robot: str, prefix: str = "") -> set[frozenset[str]]:
    """The body pairs an example-robot-data robot is modelled without, read from its URDF/SRDF
    files by the oracle's own parser (see ``oracle.urdf_exclusions``)."""
    urdf, srdf, _ = _robots.robot_files(_robots.robot_spec(robot))
    return urdf_exclusions(urdf, srdf, prefix)


def robot_oracle(world: oe.CollisionWorld, robot: str, prefix: str = "", extra=()) -> Oracle:
    """An independent oracle for a world holding one registry robot (plus obstacles and tools)."""
    return Oracle(world, robot_exclusions(robot, prefix) | {frozenset(p) for p in extra})


#: Bound [s] on a call that must return promptly (a refused connection, a scheduler without
#: workers): generous, so that a slow or busy machine passes and only a hang fails.
HANG_S = 60.0


def call_with_timeout(seconds: float, fn, /, *args, **kwargs):
    """``fn(*args, **kwargs)`` on a daemon thread, joined for at most ``seconds``: its value, or
    its exception re-raised here; a call still running then fails the test (a hang, not a slow
    machine: nothing about speed is asserted)."""
    out: dict = {}

    def run():
        try:
            out["value"] = fn(*args, **kwargs)
        except BaseException as e:  # noqa: BLE001 - handed to the caller's thread as it is
            out["error"] = e

    name = getattr(fn, "__qualname__", repr(fn))
    t = threading.Thread(target=run, name=f"call_with_timeout({name})", daemon=True)
    t.start()
    t.join(seconds)
    if t.is_alive():
        pytest.fail(f"{name} did not return within {seconds} s (hung?)")
    if "error" in out:
        raise out["error"]
    return out.get("value")
