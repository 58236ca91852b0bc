"""What the HPP worker process receives (world description, segments) and runs (:data:`WORKER_SOURCE`)."""

from __future__ import annotations

import json
import math
import subprocess
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from ompl_exact import robots as registry
from ompl_exact.errors import InvalidArgumentError, UnsupportedModelError

from ..segments import SegmentSet
from .common import (
    HPP_KINDS,
    HPP_OBSTACLES_NAME,
    HPP_ROBOT_NAME,
    PLACEMENT_TOLERANCE,
    WARMUP_SEGMENTS,
    HppWorkerError,
    WorldMismatchError,
)
from .urdf import mesh_arrays, obstacles_urdf, robot_urdf_with_tools, write_stl
from .venv import HppVenv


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
        if kind not in HPP_KINDS:
            raise InvalidArgumentError(f"HPP validator {kind!r}; valid choices: {', '.join(HPP_KINDS)}")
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


def check_hpp_world(job: HppJob, result: Mapping) -> tuple[float, float]:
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
