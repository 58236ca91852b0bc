"""Our exact segment checker against HPP's continuous validation, on the same segments in one run.

HPP (Humanoid Path Planner, hpp-core 9.0.2) validates straight paths with a method of the same
family as ours (Schwarzer, Saha & Latombe): at a configuration q(t) of the path, a lower bound
``d`` on a pair's distance and an upper bound ``V`` on how fast any point of one body moves
relative to the other per unit of path parameter give a collision-free interval
``|t' − t| ≤ d / V``; samples are added until the intervals cover the path or a sample collides.

Method (everything below happens in one call of :func:`compare`):

1. **One world, described twice.** The world is built on our side (:func:`load_scene`). HPP gets
   the same robot files (our example-robot-data URDF/SRDF text, meshes through ``package://``
   resolved in *our* share directory first), the same base placement, every attached tool as a
   URDF link fixed to the link it is attached to, and every obstacle as a fixed link of an
   obstacle URDF (:func:`obstacles_urdf`; meshes written to binary STL in metres, no scale; boxes,
   cylinders and spheres as URDF primitives). HPP's collision pairs (every pair of bodies on
   different joints minus the SRDF) are reduced to ours: pairs we do not check are deactivated in
   HPP's ``GeometryData`` before its validators are built, and a pair of ours that HPP lacks is an
   error. Before anything is timed the two worlds are compared (:func:`compare_placements`):
   joint names and configuration order, the world placement of every body at random
   configurations, and the triangle count of every body; a difference raises
   :class:`WorldMismatchError`.
2. **Two processes.** HPP ships its own Pinocchio/coal build, which must not be imported into the
   process that has ours. :func:`run_hpp` writes the job (world description, segments as ``.npz``)
   to a temporary directory and runs :data:`WORKER_SOURCE` with the HPP virtual environment's
   interpreter; the worker imports only HPP, NumPy and the standard library and writes verdicts,
   witness parameters and times back as JSON.
3. **Timing.** Each checker sees every segment after a warm-up on the first few; only the call
   that decides the segment is timed (``time.perf_counter``): ``SegmentChecker.check(qa, qb)`` on
   our side, ``validator.validate(path, False)`` on HPP's (the ``Straight`` steering that builds the
   path is not timed). With ``repeat > 1`` each segment's time is the minimum over the repeats.
4. **Verdicts.** Segments are split into free and colliding by *our* verdict at δ = 0 (the
   reference). Wherever an HPP verdict differs from it, :class:`ompl_exact.Judge` (coal's exact
   distance, dense conservative-advancement sampling — independent of both checkers) judges the
   segment, and the exact distance is evaluated at every witness configuration a checker reported
   (HPP's report gives the path parameter of its colliding sample). A segment *collides* when the
   judge finds contact or a witness has exact distance ≤ 0.

What each verdict means (units: distances in [m]):

* **ours, δ = 0** (``SegmentChecker(world, 0.0)``): *free* is a proof that no pair comes closer
  than 0 along the segment and that every evaluated configuration keeps each pair more than the
  10 µm floor margin apart; *colliding* means an evaluated configuration has a pair within 10 µm
  (exact distance ≤ 1e-5) — a contact or a near-contact.
* **ours, δ = 1e-3** (our default): the same proof; *colliding* = an evaluated configuration has a
  pair within 1 mm. It rejects more segments than δ = 0 by design (not counted as errors).
* **HPP Dichotomy(robot, 0.0)**: at each sample, per pair of joints, coal's ``collide`` with
  ``DISTANCE_LOWER_BOUND``, security margin 0 and break distance 0.01 m (HPP's default).
  *Colliding* = some sample where coal found an overlap (distance ≤ 0: penetration or exact
  touching, no margin). Otherwise coal's distance lower bound ``d`` and the velocity bound
  ``V = Σ_k c_k |q̇_k|`` give ``t ± d / V``; ``c_k`` sums the body radius (Pinocchio's
  ``computeBodyRadius``: farthest corner of each geometry's local AABB from its joint) and the
  joint-to-parent distances along the chain between the two bodies (the smaller of the two chain
  directions). The first sample is the path's start, each next one the middle of the first
  uncovered gap. *Free* = the intervals cover
  the path: a proof of no overlap — with no margin, so a segment passing at 0 < d ≤ 10 µm is free
  for HPP and colliding for ours. HPP refuses a tolerance ≠ 0 for Dichotomy.
* **HPP Progressive(robot, tol)**, tol = 0.01 m: the same bounds, but every interval is widened by
  ``2·tol / V`` (bodies may travel up to 2·tol past where contact could begin) and the samples walk
  from the start, each at the end of the previous interval. HPP documents tol as the "maximal
  penetration allowed": *free* tolerates penetrations of that order — **not a proof** (a 6 mm wire
  could be crossed) — and *colliding* is a real overlap at a sample.

The HPP semantics above are read from hpp-core's sources (``src/continuous-validation*``,
v6.0.0 on GitHub); the installed 9.0.2 headers of these classes are identical to that version.

Other differences worth knowing when reading the times: HPP groups the pairs per pair of joints
(one interval per group, the smallest first at the next sample) and reuses GJK guesses between
calls; we bound per pair (λ per pair, η from coal's collision traversal with margin) and probe a
few bisection points first. Obstacle and tool meshes reach HPP through STL and its Assimp loader
(single precision: ≤ 0.2 µm rounding within the scenes' 3.2 m of the origin); the robot meshes go
through the same loader on both sides.
"""

from __future__ import annotations

import json
import math
import os
import struct
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ompl_exact.errors import InvalidArgumentError, OmplExactError, UnsupportedModelError

from .segments import SegmentSet

__all__ = [
    "SCENES",
    "DEFAULT_HPP_VENV",
    "HPP_VERSION",
    "HPP_ROBOT_NAME",
    "HPP_OBSTACLES_NAME",
    "DEFAULT_VALIDATORS",
    "DEFAULT_CLEARANCES",
    "JUDGE_SPACING",
    "WORKER_SOURCE",
    "WorldMismatchError",
    "HppWorkerError",
    "HppVenv",
    "find_hpp_venv",
    "create_hpp_venv",
    "install_hint",
    "load_scene",
    "rpy_from_matrix",
    "matrix_from_rpy",
    "write_stl",
    "read_stl",
    "mesh_arrays",
    "geometry_urdf",
    "obstacles_urdf",
    "robot_urdf_with_tools",
    "save_segments",
    "load_segments",
    "HppJob",
    "describe_world",
    "compare_placements",
    "check_validators",
    "run_hpp",
    "CheckerRun",
    "Disagreement",
    "our_label",
    "hpp_label",
    "joint_pair_groups",
    "SceneComparison",
    "time_ours",
    "judge_disagreements",
    "compare",
    "semantics",
    "format_report",
]

#: Scenes this benchmark can give to HPP: a single UR arm, obstacles that are meshes, boxes,
#: cylinders or spheres, tools as meshes. ``cage`` is :func:`bench.segments.cage_world` (no floor).
SCENES = ("cage", "machine-tool", "workshop")

#: Where the HPP virtual environment is looked for when none is given.
DEFAULT_HPP_VENV = Path("/work/hpp-venv")

#: The hpp-core / hpp-python release this benchmark was written against.
HPP_VERSION = "9.0.2"

#: Model names given to HPP's URDF loader (HPP prefixes every joint and body with ``NAME/``).
HPP_ROBOT_NAME = "robot"
HPP_OBSTACLES_NAME = "obstacles"

#: HPP validators compared: (kind, tolerance [m]). Dichotomy needs 0, Progressive > 0.
DEFAULT_VALIDATORS: tuple[tuple[str, float], ...] = (("dichotomy", 0.0), ("progressive", 0.01))

#: Our clearances δ [m]: 0 (10 µm floor margin; the reference verdict) and our default 1e-3.
DEFAULT_CLEARANCES: tuple[float, ...] = (0.0, 1e-3)

#: Sample spacing of the independent judge near contact [m] (an eighth of the 6 mm cage wire).
JUDGE_SPACING = 7.5e-4

#: Largest placement difference accepted between the two worlds [m or rad] (STL is single precision).
PLACEMENT_TOLERANCE = 1e-6

#: Segments validated before timing starts, per checker.
WARMUP_SEGMENTS = 10

_HPP_KINDS = ("dichotomy", "progressive")


class WorldMismatchError(OmplExactError, RuntimeError):
    """HPP's world differs from ours (joints, placements, triangles or pairs): nothing was timed."""


class HppWorkerError(OmplExactError, RuntimeError):
    """The HPP worker subprocess failed (its stderr was shown above the error)."""


# ---------------------------------------------------------------------- the HPP environment
def install_hint(path: Path | str) -> str:
    """How to create the HPP venv at ``path`` (the shell commands)."""
    return (f"python3 -m venv {path} && {path}/bin/pip install hpp-core=={HPP_VERSION} "
            f"hpp-python=={HPP_VERSION}  (or pass --create-hpp-venv)")


@dataclass(frozen=True)
class HppVenv:
    """A virtual environment with hpp-core and hpp-python installed (cmeel wheels).

    Attributes:
        root: the venv directory.
        python: its interpreter.
        prefix: ``<site-packages>/cmeel.prefix`` (libraries in ``lib``, data in ``share``).
    """

    root: Path
    python: Path
    prefix: Path

    def env(self, package_dirs: Sequence[Path | str] = ()) -> dict[str, str]:
        """Environment for the worker: HPP's libraries first, ``package://`` resolved in
        ``package_dirs`` (ours, so both sides load the same robot meshes) then HPP's share, and
        no ``PYTHONPATH`` (ours must not leak into HPP's interpreter)."""
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
        lib = str(self.prefix / "lib")
        env["LD_LIBRARY_PATH"] = lib + (os.pathsep + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
        env["ROS_PACKAGE_PATH"] = os.pathsep.join([*(str(p) for p in package_dirs), str(self.prefix / "share")])
        return env


def find_hpp_venv(path: Path | str | None = None) -> HppVenv:
    """The HPP venv at ``path`` (default :data:`DEFAULT_HPP_VENV`).

    Raises:
        InvalidArgumentError: no such venv, or no hpp-core in it; the message says how to create it.
    """
    root = Path(path) if path is not None else DEFAULT_HPP_VENV
    python = root / "bin" / "python"
    if not python.exists():
        raise InvalidArgumentError(f"no HPP virtual environment at {str(root)!r} (no bin/python); "
                                   f"create it with: {install_hint(root)}")
    prefixes = sorted(root.glob("lib/python3*/site-packages/cmeel.prefix"))
    if not prefixes or not list(prefixes[-1].glob("lib/libhpp-core*")):
        raise InvalidArgumentError(f"{str(root)!r} has no hpp-core (no cmeel.prefix/lib/libhpp-core*); "
                                   f"install it with: {install_hint(root)}")
    return HppVenv(root, python, prefixes[-1])


def create_hpp_venv(path: Path | str, python: str | None = None) -> HppVenv:
    """Create a venv at ``path`` and pip-install hpp-core and hpp-python :data:`HPP_VERSION` (minutes)."""
    root = Path(path)
    if not (root / "bin" / "python").exists():
        subprocess.run([python or sys.executable, "-m", "venv", str(root)], check=True)
    subprocess.run([str(root / "bin" / "pip"), "install", f"hpp-core=={HPP_VERSION}", f"hpp-python=={HPP_VERSION}"],
                   check=True)
    return find_hpp_venv(root)


# ---------------------------------------------------------------------- scenes
def load_scene(name: str, wire_radius: float = 0.003):
    """``(world, robot name, label)`` of a scene of :data:`SCENES`.

    ``cage`` is the UR5 in a cage of ``wire_radius`` [m] wires (one mesh, no floor), as in
    ``bench/segments.py``; the others are the built-in scenes of :mod:`scenes`.

    Raises:
        InvalidArgumentError: ``name`` not in :data:`SCENES` (the message lists them).
    """
    if name not in SCENES:
        raise InvalidArgumentError(f"unknown scene {name!r}; valid choices: {', '.join(SCENES)}")
    if name == "cage":
        from .segments import cage_world

        return cage_world("ur5", wire_radius), "ur5", f"UR5 in a cage of {wire_radius * 1e3:g} mm wires (no floor)"
    import scenes

    scene = scenes.load(name)
    robots = scene.spec["robots"]
    if len(robots) != 1:
        raise UnsupportedModelError(f"scene {name!r} has {len(robots)} robots; this benchmark handles one arm")
    robot = robots[0]["robot"]
    tools = [t["name"] for t in robots[0].get("tools", [])]
    label = f"{robot.upper()} in {name!r}" + (f" with tool {', '.join(tools)}" if tools else "")
    return scene.world, robot, label


# ---------------------------------------------------------------------- geometry to URDF
def rpy_from_matrix(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw [rad] of a rotation matrix: ``R = Rz(yaw) · Ry(pitch) · Rx(roll)``."""
    R = np.asarray(R, dtype=float)
    cp = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], cp)
    if cp > 1e-9:
        return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])
    # Gimbal lock (pitch = ±90°): only roll ∓ yaw is defined; put it all in roll.
    return math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0


def matrix_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation matrix of URDF ``rpy`` (inverse of :func:`rpy_from_matrix`)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def write_stl(path: Path | str, vertices: np.ndarray, triangles: np.ndarray) -> Path:
    """Binary STL of a triangle mesh (coordinates as given, [m]; single precision by format)."""
    V = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    F = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if len(F) and (F.min() < 0 or F.max() >= len(V)):
        raise InvalidArgumentError(f"triangle indices must be in [0, {len(V)}), got [{F.min()}, {F.max()}]")
    tri = V[F]                                            # (m, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)
    rec = np.zeros(len(F), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["n"], rec["v"] = n, tri
    path = Path(path)
    with open(path, "wb") as f:
        f.write(b"ompl-exact bench/hpp.py".ljust(80, b" "))
        f.write(struct.pack("<I", len(F)))
        f.write(rec.tobytes())
    return path


def read_stl(path: Path | str) -> np.ndarray:
    """Triangles of a binary STL, shape (m, 3, 3) [m] (for tests)."""
    data = Path(path).read_bytes()
    (m,) = struct.unpack_from("<I", data, 80)
    rec = np.frombuffer(data, dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")], count=m, offset=84)
    return rec["v"].astype(np.float64)


def mesh_arrays(geometry) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices (n, 3) [m], triangles (m, 3))`` of a coal BVH model."""
    V = np.asarray(geometry.vertices(), dtype=np.float64).reshape(-1, 3)
    F = np.array([[geometry.tri_indices(i)[k] for k in range(3)] for i in range(geometry.num_tris)],
                 dtype=np.int64).reshape(-1, 3)
    return V, F


def _origin(M: np.ndarray) -> str:
    M = np.asarray(M, dtype=float)
    rpy = rpy_from_matrix(M[:3, :3])
    return f'<origin xyz="{" ".join(repr(float(x)) for x in M[:3, 3])}" rpy="{" ".join(repr(x) for x in rpy)}"/>'


def geometry_urdf(geometry: Mapping[str, object]) -> str:
    """The ``<geometry>`` element of a geometry description (see :func:`describe_world`).

    ``{"type": "box", "size": [x, y, z]}``, ``{"type": "cylinder", "radius", "length"}`` (along z,
    as coal), ``{"type": "sphere", "radius"}``, ``{"type": "mesh", "file": path}`` — all in [m].
    """
    kind = geometry.get("type")
    if kind == "box":
        inner = f'<box size="{" ".join(repr(float(x)) for x in geometry["size"])}"/>'
    elif kind == "cylinder":
        inner = f'<cylinder radius="{float(geometry["radius"])!r}" length="{float(geometry["length"])!r}"/>'
    elif kind == "sphere":
        inner = f'<sphere radius="{float(geometry["radius"])!r}"/>'
    elif kind == "mesh":
        inner = f"<mesh filename={quoteattr(str(geometry['file']))}/>"
    else:
        raise InvalidArgumentError(f"geometry type {kind!r}; valid choices: box, cylinder, mesh, sphere")
    return f"<geometry>{inner}</geometry>"


def _link(name: str, placement: np.ndarray, geometry: Mapping[str, object]) -> str:
    return (f"<link name={quoteattr(name)}><collision>{_origin(placement)}{geometry_urdf(geometry)}"
            f"</collision></link>")


def obstacles_urdf(obstacles: Sequence[Mapping[str, object]], robot_name: str = HPP_OBSTACLES_NAME) -> str:
    """URDF of static obstacles: a root link and one fixed child link per obstacle.

    Each item has ``name``, ``placement`` (4x4 world placement) and ``geometry`` (see
    :func:`geometry_urdf`). The placement goes into the ``<collision><origin>``, so the body's
    frame is the world frame, as for our obstacles.
    """
    root = "obstacles_root"
    parts = [f"<robot name={quoteattr(robot_name)}>", f"<link name={quoteattr(root)}/>"]
    names = set()
    for ob in obstacles:
        name = str(ob["name"])
        if name in names or name == root:
            raise InvalidArgumentError(f"obstacle name {name!r} used twice (or reserved)")
        names.add(name)
        parts.append(_link(name, np.asarray(ob["placement"]), ob["geometry"]))
        parts.append(f"<joint name={quoteattr(name + '_fixed')} type=\"fixed\"><parent link={quoteattr(root)}/>"
                     f"<child link={quoteattr(name)}/></joint>")
    parts.append("</robot>")
    return "\n".join(parts)


def robot_urdf_with_tools(urdf_text: str, tools: Sequence[Mapping[str, object]]) -> str:
    """The robot URDF with each tool as a link fixed to ``tool["parent"]``.

    Each tool has ``name``, ``parent`` (a link of the URDF whose frame is the joint frame the tool
    moves with), ``placement`` (4x4, in that frame) and ``geometry``.

    Raises:
        InvalidArgumentError: a tool name clashes with a link of the URDF, or its parent is not one.
    """
    import xml.etree.ElementTree as ET

    root = ET.fromstring(urdf_text)
    links = {el.get("name") for el in root.iter("link")}
    extra = []
    for tool in tools:
        name, parent = str(tool["name"]), str(tool["parent"])
        if name in links:
            raise InvalidArgumentError(f"tool name {name!r} is already a link of the robot URDF")
        if parent not in links:
            raise InvalidArgumentError(f"tool parent {parent!r} is not a link of the robot URDF; "
                                       f"valid choices: {', '.join(sorted(links))}")
        links.add(name)
        extra.append(_link(name, np.asarray(tool["placement"]), tool["geometry"]))
        extra.append(f"<joint name={quoteattr(name + '_fixed')} type=\"fixed\"><parent link={quoteattr(parent)}/>"
                     f"<child link={quoteattr(name)}/></joint>")
    if not extra:
        return urdf_text
    end = urdf_text.rindex("</robot>")
    return urdf_text[:end] + "\n".join(extra) + "\n" + urdf_text[end:]


# ---------------------------------------------------------------------- segments on disk
def save_segments(path: Path | str, segments: SegmentSet) -> Path:
    """Write ``segments`` to ``path`` (``.npz``: ``starts``, ``ends`` (n, nq) [rad or m], ``kind``)."""
    path = Path(path)
    with open(path, "wb") as f:  # a file object: np.savez would append ".npz" to other names
        np.savez(f, starts=np.asarray(segments.starts, dtype=float), ends=np.asarray(segments.ends, dtype=float),
                 kind=np.array(segments.kind))
    return path


def load_segments(path: Path | str) -> SegmentSet:
    """Read a file written by :func:`save_segments`."""
    with np.load(Path(path), allow_pickle=False) as z:
        starts, ends = np.array(z["starts"], dtype=float), np.array(z["ends"], dtype=float)
        kind = str(z["kind"])
    if starts.shape != ends.shape or starts.ndim != 2:
        raise InvalidArgumentError(f"{path}: starts {starts.shape} and ends {ends.shape} must be equal (n, nq) arrays")
    return SegmentSet(starts, ends, kind)


# ---------------------------------------------------------------------- world description
@dataclass
class HppJob:
    """What the worker needs (JSON-able ``data``) and how to map its names back to ours.

    Attributes:
        data: the job (robot URDF/SRDF text, base, obstacle URDF, pairs, checks, validators).
        hpp_names: our body name → HPP geometry name.
        package_dirs: directories ``package://`` URIs resolve in (ours first).
    """

    data: dict
    hpp_names: dict[str, str]
    package_dirs: list[str]


def _geometry_description(geometry, name: str, directory: Path, index: int) -> dict:
    import coal

    if isinstance(geometry, coal.BVHModelBase):
        V, F = mesh_arrays(geometry)
        path = write_stl(directory / f"body{index}.stl", V, F)  # by index: body names may hold any character
        return {"type": "mesh", "file": str(path), "triangles": int(len(F))}
    swept = float(geometry.getSweptSphereRadius()) if hasattr(geometry, "getSweptSphereRadius") else 0.0
    if swept != 0.0:
        raise UnsupportedModelError(f"body {name!r} has a swept-sphere radius {swept} m, which URDF cannot express")
    if isinstance(geometry, coal.Box):
        return {"type": "box", "size": (2.0 * np.asarray(geometry.halfSide)).tolist(), "triangles": 0}
    if isinstance(geometry, coal.Cylinder):
        return {"type": "cylinder", "radius": float(geometry.radius), "length": 2.0 * float(geometry.halfLength),
                "triangles": 0}
    if isinstance(geometry, coal.Sphere):
        return {"type": "sphere", "radius": float(geometry.radius), "triangles": 0}
    raise UnsupportedModelError(f"body {name!r} is a {type(geometry).__name__}; this benchmark can give HPP "
                                "meshes, boxes, cylinders and spheres only")


def _joint_frame_link(model, joint: int, prefix: str) -> str:
    """The URDF link whose frame is joint ``joint``'s frame (the joint's child link)."""
    import pinocchio as pin

    for f in model.frames:
        if (int(f.parentJoint) == joint and f.type == pin.FrameType.BODY and f.placement.isIdentity(1e-12)
                and f.name.startswith(prefix)):
            return f.name[len(prefix):]
    raise UnsupportedModelError(f"joint {model.names[joint]!r} has no link frame at the joint origin")


def describe_world(world, robot: str, directory: Path | str, n_checks: int = 5, seed: int = 12345) -> HppJob:
    """The HPP description of ``world`` (one registry robot ``robot``), meshes written to ``directory``.

    Also draws ``n_checks`` random configurations (``seed``) and records every body's world
    placement there, for :func:`compare_placements`.

    Raises:
        UnsupportedModelError: several robots, locked joints, or geometry URDF cannot express.
    """
    import pinocchio as pin

    from ompl_exact import robots as registry

    directory = Path(directory)
    if len(world.robot_prefixes) != 1:
        raise UnsupportedModelError(f"the world has robots {world.robot_prefixes}; this benchmark handles one")
    prefix = world.robot_prefixes[0]
    spec = registry.robot_spec(robot)
    if spec.locked_joints:
        raise UnsupportedModelError(f"robot {robot!r} has locked joints {sorted(spec.locked_joints)}; "
                                    "HPP would see them as degrees of freedom")
    urdf, srdf, share = registry.robot_files(spec)
    model, gm = world.model, world.collision_model
    # Base placement: our first joint's placement = base · (its placement in the URDF).
    plain = pin.buildModelFromUrdf(str(urdf))
    base = model.jointPlacements[1] * plain.jointPlacements[1].inverse()

    hpp_names: dict[str, str] = {}
    tools, obstacles, triangles = [], [], {}
    for b in world.bodies:
        geometry = gm.geometryObjects[b.index].geometry
        placement = np.asarray(gm.geometryObjects[b.index].placement.homogeneous)
        if b.owner is None:
            if not b.is_static:
                raise UnsupportedModelError(f"obstacle {b.name!r} moves with joint {b.joint}")
            desc = _geometry_description(geometry, b.name, directory, b.index)
            obstacles.append({"name": b.name, "placement": placement.tolist(), "geometry": desc})
            hpp_names[b.name] = f"{HPP_OBSTACLES_NAME}/{b.name}_0"
        elif b.attached:
            desc = _geometry_description(geometry, b.name, directory, b.index)
            tools.append({"name": b.name, "parent": _joint_frame_link(model, b.joint, prefix),
                          "placement": placement.tolist(), "geometry": desc})
            hpp_names[b.name] = f"{HPP_ROBOT_NAME}/{b.name}_0"
        else:
            hpp_names[b.name] = f"{HPP_ROBOT_NAME}/{b.name[len(prefix):]}"
        triangles[hpp_names[b.name]] = int(b.triangles)

    rng = np.random.default_rng(seed)
    qs = [world.random_configuration(rng) for _ in range(n_checks)]
    expected = {hpp_names[b.name]: [] for b in world.bodies}
    for q in qs:
        for b, M in zip(world.bodies, world.placements(q)):
            expected[hpp_names[b.name]].append(np.asarray(M.homogeneous).tolist())
    data = {
        "robot_name": HPP_ROBOT_NAME,
        "robot_urdf": robot_urdf_with_tools(Path(urdf).read_text(), tools),
        "robot_srdf": Path(srdf).read_text() if srdf else "",
        "base": np.asarray(base.homogeneous).tolist(),
        "obstacles_name": HPP_OBSTACLES_NAME,
        "obstacles_urdf": obstacles_urdf(obstacles) if obstacles else "",
        "joint_names": [f"{HPP_ROBOT_NAME}/{n[len(prefix):]}" for n in world.joint_names],
        "pairs": [[hpp_names[a], hpp_names[b]] for a, b in world.pairs],
        "check_configurations": [q.tolist() for q in qs],
        "expected_placements": expected,
        "triangles": triangles,
    }
    return HppJob(data, hpp_names, [str(share)])


def compare_placements(expected: Mapping[str, Sequence], actual: Mapping[str, Sequence]) -> tuple[float, float]:
    """Largest translation [m] and rotation [rad] difference between two placement sets.

    Both map a body name to a list of 4x4 placements (one per check configuration).

    Raises:
        WorldMismatchError: a body is missing on one side or the lists differ in length.
    """
    if set(expected) != set(actual):
        raise WorldMismatchError(f"bodies differ: only ours {sorted(set(expected) - set(actual))}, "
                                 f"only HPP's {sorted(set(actual) - set(expected))}")
    dt = dr = 0.0
    for name, ms in expected.items():
        other = actual[name]
        if len(other) != len(ms):
            raise WorldMismatchError(f"body {name!r}: {len(ms)} placements on our side, {len(other)} on HPP's")
        for A, B in zip(ms, other):
            A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
            dt = max(dt, float(np.linalg.norm(A[:3, 3] - B[:3, 3])))
            # Rotation angle from the chord ‖R_A − R_B‖_F = 2√2·sin(θ/2): accurate near 0, unlike acos.
            chord = float(np.linalg.norm(A[:3, :3] - B[:3, :3])) / (2.0 * math.sqrt(2.0))
            dr = max(dr, 2.0 * math.asin(min(1.0, chord)))
    return dt, dr


# ---------------------------------------------------------------------- the worker
#: Runs in HPP's interpreter: ``python -c WORKER_SOURCE job.json segments.npz result.json``.
#: Imports only HPP (pyhpp and its pinocchio), NumPy and the standard library.
WORKER_SOURCE = r'''
import json, sys, time
import numpy as np
import pinocchio as pin
from pyhpp.pinocchio import Device, urdf, ComputationFlag
from pyhpp.core import Problem, Straight, Dichotomy, Progressive

job_path, seg_path, out_path = sys.argv[1:4]
job = json.load(open(job_path))
with np.load(seg_path, allow_pickle=False) as z:
    starts, ends = np.array(z["starts"], dtype=float), np.array(z["ends"], dtype=float)

robot = Device(job["robot_name"])
urdf.loadModelFromString(robot, 0, job["robot_name"], "anchor", job["robot_urdf"], job["robot_srdf"],
                         pin.SE3(np.array(job["base"])))
if job["obstacles_urdf"]:
    urdf.loadModelFromString(robot, 0, job["obstacles_name"], "anchor", job["obstacles_urdf"], "",
                             pin.SE3.Identity())
model, gm, gd = robot.model(), robot.geomModel(), robot.geomData()
names = [g.name for g in gm.geometryObjects]
ranks = robot.rankInConfiguration
joints = [model.names[j] for j in range(1, model.njoints)]
out = {
    "joint_names": joints,
    "joint_ranks": [int(ranks[n]) for n in joints],
    "joint_types": [model.joints[j].shortname() for j in range(1, model.njoints)],
    "nq": int(robot.configSize()),
    "bodies": names,
    "triangles": {g.name: int(getattr(g.geometry, "num_tris", 0) or 0) for g in gm.geometryObjects},
    "pinocchio": pin.__version__,
}

# Reduce HPP's pairs to ours: deactivate the others before any validator is built (HPP's
# ContinuousValidation reads GeometryData.activeCollisionPairs when it is created).
wanted = {frozenset(p) for p in job["pairs"]}
default_pairs, present = [], set()
for k, cp in enumerate(gm.collisionPairs):
    p = (names[cp.first], names[cp.second])
    default_pairs.append(list(p))
    present.add(frozenset(p))
    if frozenset(p) not in wanted:
        gd.deactivateCollisionPair(k)
out["default_pairs"] = default_pairs
out["missing_pairs"] = [sorted(p) for p in wanted - present]
out["active_pairs"] = [list(default_pairs[k]) for k in range(len(default_pairs)) if gd.activeCollisionPairs[k]]

placements = {n: [] for n in names}
for q in job["check_configurations"]:
    robot.currentConfiguration(np.array(q, dtype=float))
    robot.computeForwardKinematics(ComputationFlag.JOINT_POSITION)
    robot.updateGeometryPlacements()
    for n, M in zip(names, robot.geomData().oMg):
        placements[n].append(np.asarray(M.homogeneous).tolist())
out["placements"] = placements

if out["missing_pairs"] or not job["validators"]:
    json.dump(out, open(out_path, "w"))
    sys.exit(0)

problem = Problem(robot)
steer = Straight(problem)
paths = [steer.steer(a, b) for a, b in zip(starts, ends)]
repeat, warmup = int(job["repeat"]), int(job["warmup"])
runs = []
for kind, tol in job["validators"]:
    v = Dichotomy(robot, float(tol)) if kind == "dichotomy" else Progressive(robot, float(tol))
    for p in paths[:warmup]:
        v.validate(p, False)
    free, times, witness = [], [], []
    t_start = time.perf_counter()
    for i, p in enumerate(paths):
        best = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            ok, _valid_part, report = v.validate(p, False)
            best = min(best, time.perf_counter() - t0)
        free.append(bool(ok))
        times.append(best)
        s = float("nan")
        if not ok and report is not None:
            lo, hi = p.timeRange().first, p.timeRange().second
            s = (float(report.parameter) - lo) / (hi - lo) if hi > lo else 0.0
        witness.append(s)
        if (i + 1) % max(1, len(paths) // 20) == 0 or i + 1 == len(paths):
            sys.stderr.write(f"\r  HPP {kind}({tol:g}): {i + 1}/{len(paths)} ({time.perf_counter() - t_start:.0f} s)")
            sys.stderr.flush()
    sys.stderr.write("\n")
    runs.append({"kind": kind, "tolerance": float(tol), "free": free, "times": times, "witness_s": witness})
out["runs"] = runs
json.dump(out, open(out_path, "w"))
'''


def check_validators(validators: Sequence[tuple[str, float]]) -> None:
    """Raise :class:`InvalidArgumentError` on a kind or tolerance [m] HPP would refuse."""
    for kind, tol in validators:
        if kind not in _HPP_KINDS:
            raise InvalidArgumentError(f"HPP validator {kind!r}; valid choices: {', '.join(_HPP_KINDS)}")
        if (kind == "dichotomy" and tol != 0) or (kind == "progressive" and not (math.isfinite(tol) and tol > 0)):
            raise InvalidArgumentError(f"HPP {kind} tolerance {tol!r} m: Dichotomy needs 0, Progressive > 0")


def run_hpp(venv: HppVenv, job: HppJob, segments: SegmentSet, validators: Sequence[tuple[str, float]],
            directory: Path | str, repeat: int = 1, warmup: int = WARMUP_SEGMENTS) -> dict:
    """Run :data:`WORKER_SOURCE` in ``venv`` on ``segments``; returns its JSON result.

    The worker's progress goes to this process's stderr.

    Raises:
        InvalidArgumentError: unknown validator kind, or a tolerance HPP refuses.
        HppWorkerError: the worker exited with an error.
    """
    check_validators(validators)
    directory = Path(directory)
    data = dict(job.data, validators=[[k, float(t)] for k, t in validators], repeat=int(repeat), warmup=int(warmup))
    job_path = directory / "job.json"
    job_path.write_text(json.dumps(data))
    seg_path = save_segments(directory / "segments.npz", segments)
    out_path = directory / "result.json"
    proc = subprocess.run([str(venv.python), "-c", WORKER_SOURCE, str(job_path), str(seg_path), str(out_path)],
                          env=venv.env(job.package_dirs), stdout=subprocess.DEVNULL)
    if proc.returncode != 0 or not out_path.exists():
        raise HppWorkerError(f"HPP worker ({venv.python}) exited with code {proc.returncode}; see its stderr above")
    return json.loads(out_path.read_text())


def _check_hpp_world(job: HppJob, result: Mapping) -> tuple[float, float]:
    """Raise :class:`WorldMismatchError` unless HPP's world is ours; returns the placement errors."""
    ours = job.data
    if result["joint_names"] != ours["joint_names"] or result["joint_ranks"] != list(range(len(ours["joint_names"]))):
        raise WorldMismatchError(f"joint order differs: ours {ours['joint_names']}, HPP's "
                                 f"{list(zip(result['joint_names'], result['joint_ranks']))}")
    if result["missing_pairs"]:
        raise WorldMismatchError(f"HPP lacks {len(result['missing_pairs'])} of our pairs, e.g. "
                                 f"{result['missing_pairs'][:5]}")
    if {frozenset(p) for p in result["active_pairs"]} != {frozenset(p) for p in ours["pairs"]}:
        raise WorldMismatchError("HPP's active pairs differ from ours after deactivation")
    tri = {n: result["triangles"].get(n) for n in ours["triangles"]}
    bad = {n: (ours["triangles"][n], t) for n, t in tri.items() if t != ours["triangles"][n]}
    if bad:
        raise WorldMismatchError(f"triangle counts differ (ours, HPP's): {bad}")
    dt, dr = compare_placements(ours["expected_placements"], result["placements"])
    if dt > PLACEMENT_TOLERANCE or dr > PLACEMENT_TOLERANCE:
        raise WorldMismatchError(f"body placements differ by up to {dt:.3g} m / {dr:.3g} rad")
    return dt, dr


# ---------------------------------------------------------------------- measurements
@dataclass
class CheckerRun:
    """One checker on every segment.

    Attributes:
        label: e.g. ``"ours δ=0"``, ``"HPP Dichotomy(0)"``.
        free: verdict per segment (True = accepted as collision-free).
        times: wall time per segment [s] (the deciding call only).
        witness_s: segment parameter in [0, 1] of the colliding sample (NaN when free).
        exact: whether a free verdict is a proof (False for Progressive).
        queries: coal pair queries per segment (ours only).
    """

    label: str
    free: np.ndarray
    times: np.ndarray
    witness_s: np.ndarray
    exact: bool = True
    queries: np.ndarray | None = None


@dataclass
class Disagreement:
    """A segment where an HPP verdict differs from ours at δ = 0, as the judge saw it.

    Attributes:
        index: segment index.
        verdicts: checker label → free?
        judge_collides: the independent judge found contact (exact distance ≤ 0).
        judge_min_distance: smallest exact distance the judge sampled [m].
        witness_distance: checker label → exact distance at its colliding sample [m].
    """

    index: int
    verdicts: dict[str, bool]
    judge_collides: bool
    judge_min_distance: float
    witness_distance: dict[str, float] = field(default_factory=dict)

    @property
    def collides(self) -> bool:
        """Ground truth: the judge found contact, or some checker's witness is in contact."""
        return self.judge_collides or any(d <= 0.0 for d in self.witness_distance.values())


@dataclass
class SceneComparison:
    """Everything measured on one scene (times in [s])."""

    scene: str
    label: str
    seed: int
    segments: SegmentSet
    runs: list[CheckerRun]
    reference: str
    ours_pairs: int
    hpp_default_pairs: int
    hpp_pairs: int
    hpp_extra_pairs: list[tuple[str, str]]
    placement_error: tuple[float, float]
    obstacle_triangles: dict[str, int]
    disagreements: list[Disagreement]
    hpp_groups: int = 0
    placement_checks: int = 0
    hpp_info: dict = field(default_factory=dict)

    def run(self, label: str) -> CheckerRun:
        for r in self.runs:
            if r.label == label:
                return r
        raise InvalidArgumentError(f"no checker {label!r}; valid choices: {', '.join(r.label for r in self.runs)}")

    @property
    def colliding(self) -> np.ndarray:
        """Our δ = 0 verdict: True where the segment was rejected."""
        return ~self.run(self.reference).free


def joint_pair_groups(world) -> int:
    """How many interval validators HPP builds for the world's pairs: one per pair of joints
    (obstacles and base links share the universe joint 0)."""
    joint = {b.name: b.joint for b in world.bodies}
    return len({frozenset((joint[a], joint[b])) for a, b in world.pairs})


def _progress(label: str, i: int, n: int, t0: float) -> None:
    if i == n or i % max(1, n // 20) == 0:
        sys.stderr.write(f"\r  {label}: {i}/{n} ({time.perf_counter() - t0:.0f} s)")
        if i == n:
            sys.stderr.write("\n")
        sys.stderr.flush()


def our_label(clearance: float) -> str:
    return f"ours δ={clearance:g}"


def hpp_label(kind: str, tolerance: float) -> str:
    return f"HPP {kind.capitalize()}({tolerance:g})"


def time_ours(world, segments: SegmentSet, clearance: float, repeat: int = 1, warmup: int = WARMUP_SEGMENTS,
              progress: bool = True) -> CheckerRun:
    """Our compiled checker at ``clearance`` [m] on every segment (see the module docstring)."""
    import ompl_exact as oe

    sc = oe.SegmentChecker(world, clearance, backend="compiled")
    for qa, qb in zip(segments.starts[:warmup], segments.ends[:warmup]):
        sc.check(qa, qb)
    n = len(segments)
    free, times, queries, witness = np.zeros(n, bool), np.zeros(n), np.zeros(n, int), np.full(n, np.nan)
    t0 = time.perf_counter()
    for i, (qa, qb) in enumerate(zip(segments.starts, segments.ends)):
        best = math.inf
        for _ in range(repeat):
            t = time.perf_counter()
            r = sc.check(qa, qb)
            best = min(best, time.perf_counter() - t)
        free[i], times[i], queries[i] = r.free, best, r.stats.pair_queries
        if not r.free:
            witness[i] = r.t
        if progress:
            _progress(our_label(clearance), i + 1, n, t0)
    return CheckerRun(our_label(clearance), free, times, witness, True, queries)


def judge_disagreements(world, segments: SegmentSet, runs: Sequence[CheckerRun], reference: str,
                        indices: Iterable[int], spacing: float = JUDGE_SPACING,
                        progress: bool = True) -> list[Disagreement]:
    """Judge the segments ``indices`` independently, and measure every checker's witness there."""
    import ompl_exact as oe

    judge = oe.Judge(world, spacing=spacing)
    out = []
    indices = list(indices)
    t0 = time.perf_counter()
    for k, i in enumerate(indices):
        qa, qb = segments.starts[i], segments.ends[i]
        j = judge.check(qa, qb)
        wd = {}
        for r in runs:
            if not r.free[i] and math.isfinite(r.witness_s[i]):
                s = float(np.clip(r.witness_s[i], 0.0, 1.0))
                wd[r.label] = float(world.distance(qa + s * (qb - qa)).distance)
        out.append(Disagreement(int(i), {r.label: bool(r.free[i]) for r in runs}, bool(j.collides),
                                float(j.min_distance), wd))
        if progress:
            _progress("judge", k + 1, len(indices), t0)
    return out


def compare(scene: str, n: int, seed: int, venv: HppVenv, *, clearances: Sequence[float] = DEFAULT_CLEARANCES,
            validators: Sequence[tuple[str, float]] = DEFAULT_VALIDATORS, wire_radius: float = 0.003,
            repeat: int = 1, judge_spacing: float = JUDGE_SPACING, progress: bool = True,
            workdir: Path | str | None = None) -> SceneComparison:
    """Measure ours and HPP's validators on ``n`` random segments (``seed``) of ``scene``.

    The reference verdict is ours at the first clearance of ``clearances`` (must be 0).

    Raises:
        InvalidArgumentError: bad scene, ``n``, ``repeat`` or clearances.
        WorldMismatchError: HPP's world is not ours (nothing timed).
        HppWorkerError: the HPP worker failed.
    """
    from .segments import random_segments

    if not isinstance(n, int) or n <= 0:
        raise InvalidArgumentError(f"n must be a positive integer, got {n!r}")
    if not isinstance(repeat, int) or repeat <= 0:
        raise InvalidArgumentError(f"repeat must be a positive integer, got {repeat!r}")
    if not clearances or clearances[0] != 0.0:
        raise InvalidArgumentError(f"the first clearance is the reference and must be 0, got {list(clearances)}")
    check_validators(validators)
    world, robot, label = load_scene(scene, wire_radius)
    segments = random_segments(world, n, np.random.default_rng(seed))
    with tempfile.TemporaryDirectory(prefix="bench-hpp-", dir=workdir) as tmp:
        job = describe_world(world, robot, Path(tmp))
        # Check the worlds match before spending any time (a worker run without validators).
        first = run_hpp(venv, job, SegmentSet(segments.starts[:1], segments.ends[:1], segments.kind), (), tmp)
        placement_error = _check_hpp_world(job, first)
        runs = [time_ours(world, segments, c, repeat, progress=progress) for c in clearances]
        result = run_hpp(venv, job, segments, validators, tmp, repeat)
    for r in result["runs"]:
        runs.append(CheckerRun(hpp_label(r["kind"], r["tolerance"]), np.array(r["free"], bool),
                               np.array(r["times"], float), np.array(r["witness_s"], float),
                               exact=r["kind"] == "dichotomy"))
    reference = runs[0].label
    ref_free = runs[0].free
    hpp_runs = [r for r in runs if r.label.startswith("HPP")]
    differ = sorted({int(i) for r in hpp_runs for i in np.flatnonzero(r.free != ref_free)})
    disagreements = judge_disagreements(world, segments, runs, reference, differ, judge_spacing, progress)
    wanted = {frozenset(p) for p in job.data["pairs"]}
    extra = [tuple(p) for p in result["default_pairs"] if frozenset(p) not in wanted]
    tri = {b.name: b.triangles for b in world.bodies if b.owner is None or b.attached}
    info = {"pinocchio": result.get("pinocchio"), "joint_types": result.get("joint_types")}
    return SceneComparison(scene, label, seed, segments, runs, reference, len(world.pairs),
                           len(result["default_pairs"]), len(result["active_pairs"]), extra, placement_error, tri,
                           disagreements, joint_pair_groups(world), len(job.data["check_configurations"]), info)


# ---------------------------------------------------------------------- report
def _ms(x: np.ndarray, f: Callable) -> float:
    return float(f(x)) * 1e3 if len(x) else float("nan")


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 and math.isfinite(a) and math.isfinite(b) else float("nan")


def _wrongness(d: Disagreement, label: str, margin: float) -> str | None:
    """How checker ``label`` erred on ``d`` (``None`` when its verdict is consistent with the truth).

    ``margin`` [m]: the checker's own contact threshold (a rejection at a witness closer than
    that is its semantics, not an error).
    """
    free = d.verdicts[label]
    if free and d.collides:
        return "missed collision"
    if not free and not d.collides:
        w = d.witness_distance.get(label)
        if w is None or w > margin + 1e-9:
            return "false alarm"
    return None


def _margin(label: str) -> float:
    """The contact threshold [m] of a checker's *colliding* verdict (see the module docstring)."""
    if label.startswith("ours δ="):
        from ompl_exact.distance import MIN_MARGIN

        return max(float(label.split("=", 1)[1]), MIN_MARGIN)
    return 0.0


def format_scene(c: SceneComparison) -> str:
    """Markdown section of one scene."""
    from .report import fmt, md_table

    col = c.colliding
    free = ~col
    ref = c.run(c.reference)
    lines = [f"## {c.scene}: {c.label}", ""]
    tri = ", ".join(f"{k} {v:,}" for k, v in c.obstacle_triangles.items())
    lines += [
        f"- Segments: {len(c.segments)} ({c.segments.kind}), seed {c.seed}. Our verdict at δ = 0: "
        f"**{int(free.sum())} free, {int(col.sum())} colliding**; free/colliding below always means this split.",
        f"- Pairs checked: ours {c.ours_pairs}; HPP {c.hpp_pairs}, in {c.hpp_groups} joint-pair groups "
        f"(HPP's own set has {c.hpp_default_pairs}; "
        + (f"deactivated to match ours: {', '.join(f'{a}–{b}' for a, b in c.hpp_extra_pairs)})"
           if c.hpp_extra_pairs else "identical)") + ".",
        f"- Same world on both sides, checked before timing: joint order, body placements at "
        f"{c.placement_checks} random "
        f"configurations (largest difference {c.placement_error[0]:.1e} m, {c.placement_error[1]:.1e} rad), "
        f"triangle counts (obstacles and tools: {tri or 'none'}).",
        "",
        "Times per segment [ms], wall clock of the deciding call; ratio = checker / ours δ=0 (> 1: slower "
        "than ours).",
        "",
    ]
    rows = []
    for r in c.runs:
        t = r.times
        fm, fa, cm, ca = (_ms(t[free], np.median), _ms(t[free], np.mean), _ms(t[col], np.median), _ms(t[col], np.mean))
        rfm, rfa = _ms(ref.times[free], np.median), _ms(ref.times[free], np.mean)
        rcm, rca = _ms(ref.times[col], np.median), _ms(ref.times[col], np.mean)
        rows.append([r.label + ("" if r.exact else " (not exact)"), fm, fa, cm, ca, _ratio(fm, rfm), _ratio(fa, rfa),
                     _ratio(cm, rcm), _ratio(ca, rca)])
    lines.append(md_table(["checker", "free median", "free mean", "colliding median", "colliding mean",
                           "ratio free median", "ratio free mean", "ratio colliding median",
                           "ratio colliding mean"], rows))
    lines += ["", "Verdicts against ours at δ = 0:", ""]
    rows = []
    for r in c.runs:
        if r.label == c.reference:
            continue
        agree = int(np.sum(r.free == ref.free))
        fa_ = int(np.sum(r.free & col))
        cf = int(np.sum(~r.free & free))
        if r.label.startswith("HPP"):
            wrong = [d for d in c.disagreements if _wrongness(d, r.label, _margin(r.label))]
            missed = sum(1 for d in wrong if _wrongness(d, r.label, 0.0) == "missed collision")
            judged = f"{missed} missed collision(s), {len(wrong) - missed} false alarm(s)"
        else:
            judged = "not judged (a larger clearance rejects more by design)"
        rows.append([r.label, f"{agree}/{len(ref.free)}", fa_, cf, judged])
    lines.append(md_table(["checker", "same verdict", "free here, colliding for ours",
                           "colliding here, free for ours", "errors (judge)"], rows, "lrrrl"))
    lines.append("")
    if c.disagreements:
        n_true = sum(d.collides for d in c.disagreements)
        ours_wrong = [d for d in c.disagreements if _wrongness(d, c.reference, _margin(c.reference))]
        lines.append(f"Disagreements with HPP: {len(c.disagreements)} segment(s), judged by the independent judge "
                     f"(exact distance, spacing {JUDGE_SPACING * 1e3:g} mm) and the exact distance at every "
                     f"witness: {n_true} collide, {len(c.disagreements) - n_true} are free. Ours at δ = 0 wrong on "
                     f"{len(ours_wrong)} of them.")
        lines.append("")
        labels = [r.label for r in c.runs]
        rows = []
        for d in c.disagreements[:30]:
            cells = [str(d.index)]
            for lab in labels:
                v = "free" if d.verdicts[lab] else "coll."
                if lab in d.witness_distance:
                    v += f" ({d.witness_distance[lab] * 1e3:.3g} mm)"
                if _wrongness(d, lab, _margin(lab)) and (lab.startswith("HPP") or lab == c.reference):
                    v = f"**{v}** ✗"
                cells.append(v)
            cells += ["contact" if d.judge_collides else "free", fmt(d.judge_min_distance * 1e3),
                      "collides" if d.collides else "free"]
            rows.append(cells)
        lines.append(md_table(["segment", *labels, "judge", "judge min dist [mm]", "truth"], rows,
                              "l" + "l" * len(labels) + "lrl"))
        if len(c.disagreements) > 30:
            lines.append(f"\n({len(c.disagreements) - 30} more not shown.)")
        lines += ["", "(mm after a colliding verdict: exact distance at that checker's witness configuration; "
                  "✗ = wrong against the truth column, beyond the checker's own margin.)"]
    else:
        lines.append("No HPP verdict differs from ours at δ = 0: the judge had nothing to decide.")
    lines.append("")
    lines += _headline(c)
    return "\n".join(lines)


def _who(med: float, mean: float) -> str:
    if med > 1 and mean > 1:
        return "ours faster by both"
    if med < 1 and mean < 1:
        return "HPP faster by both"
    return ("ours faster by medians, HPP by means" if med > 1 else "HPP faster by medians, ours by means")


def _headline(c: SceneComparison) -> list[str]:
    """One line per (HPP validator, our clearance): the four ratios and who is faster."""
    col = c.colliding
    free = ~col
    out = []
    ours = [r for r in c.runs if not r.label.startswith("HPP")]
    for r in c.runs:
        if not r.label.startswith("HPP"):
            continue
        for ref in ours:
            parts = []
            for name, mask in (("free", free), ("colliding", col)):
                if not mask.any():
                    continue
                med = _ratio(np.median(r.times[mask]), np.median(ref.times[mask]))
                mean = _ratio(np.mean(r.times[mask]), np.mean(ref.times[mask]))
                parts.append(f"{name} HPP/ours = {med:.2f} (medians), {mean:.2f} (means): {_who(med, mean)}")
            out.append(f"- {r.label} vs {ref.label}: " + "; ".join(parts) + ".")
    return out


def semantics(progressive_tolerances: Iterable[float] = (0.01,)) -> str:
    """The "what the verdicts mean" paragraph of the report (tolerances [m] of the Progressive runs)."""
    tols = ", ".join(f"{t:g}" for t in sorted(set(progressive_tolerances))) or "tol"
    return f"""\
What the verdicts mean (details and sources in `bench/hpp.py`'s docstring):

- **ours δ=0**: free = proof (every evaluated configuration > 10 µm from contact, no contact in between);
  colliding = a configuration with a pair within 10 µm (exact distance ≤ 1e-5 m).
- **ours δ=0.001** (our default): same proof; colliding = within 1 mm at an evaluated configuration.
- **HPP Dichotomy(0)**: coal `collide` with distance lower bound, security margin 0, break distance 0.01 m;
  colliding = an overlap (distance ≤ 0) at a sample; free = the intervals t ± d_lb/V cover the path, a proof
  of no overlap *without margin* (0 < d ≤ 10 µm is free for HPP, colliding for ours).
- **HPP Progressive(tol = {tols} m)**: intervals widened by 2·tol/V (HPP: tol = "maximal penetration
  allowed"): free is **not a proof** (penetrations up to about tol can pass); colliding = an overlap at a sample.

Both sides check the same pairs on the same bodies (HPP's extra pairs deactivated); ground truth on
disagreements: `ompl_exact.Judge` (coal's exact distance, independent of both checkers) plus the exact
distance at each witness. Times: the deciding call only (our `check`, HPP's `validate`), after a warm-up
on {WARMUP_SEGMENTS} segments, one process each, sequentially on the same machine."""


def format_report(comparisons: Sequence[SceneComparison], environment: Mapping[str, object] | None = None,
                  hpp_version: str = HPP_VERSION) -> str:
    """Markdown report of one or more scenes; ``environment`` as :func:`bench.report.environment`."""
    env = dict(environment or {})
    lines = [f"# Exact segment checker vs HPP continuous validation (hpp-core {hpp_version})", ""]
    if env:
        v = env.get("versions", {})
        lines += [f"Command: `{env.get('command', '')}`  ", f"Date: {env.get('date', '')}; host {env.get('host', '')}, "
                  f"{env.get('cpu_count', '?')} CPUs; ompl-exact {v.get('ompl-exact')}, pin {v.get('pin')}, "
                  f"coal {v.get('coal')} (HPP: its own cmeel build of pinocchio/coal).", ""]
    tols = [float(r.label.split("(")[1].rstrip(")")) for c in comparisons for r in c.runs
            if r.label.startswith("HPP Progressive(")]
    lines += [semantics(tols), ""]
    for c in comparisons:
        lines += [format_scene(c), ""]
    return "\n".join(lines).rstrip() + "\n"
