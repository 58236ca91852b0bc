"""Loading robot models for the world: what the motion bounds support, and the pair rule's inputs.

* :data:`SUPPORTED_JOINTS` / :func:`check_joints` — 1-DOF revolute and prismatic joints with finite
  limits, unit axes and rigid placements: the λ bounds of :mod:`ompl_exact.motion` are derived for
  those only, and only then is the motion they bound the one Pinocchio computes;
* :data:`SUPPORTED_GEOMETRIES` / :func:`check_geometry` — bodies λ can contain and η can bound,
  with finite positive sizes; :func:`clone_geometry` — the world's own copy of each;
* :func:`adjacent_bodies`, :func:`parse_srdf` — the robot-link exclusions of the pair rule
  (:meth:`ompl_exact.world.CollisionWorld._keep_pair`), and :func:`lock_joints`.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from .constants import AXIS_NORM_TOLERANCE, ROTATION_TOLERANCE
from .errors import InvalidGeometryError, ModelFileError, UnknownNameError, UnsupportedModelError
from .geometry import is_mesh

__all__ = ["SUPPORTED_JOINTS", "SUPPORTED_GEOMETRIES", "AXIS_NORM_TOLERANCE", "ROTATION_TOLERANCE", "check_joints",
           "check_geometry", "check_placement", "check_rotation", "clone_geometry", "adjacent_bodies", "lock_joints",
           "parse_srdf", "first_line"]

#: Pinocchio joint types the motion bounds handle (1-DOF revolute and prismatic joints).
SUPPORTED_JOINTS = (
    "JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
    "JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned",
)


def first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


# AXIS_NORM_TOLERANCE and ROTATION_TOLERANCE (ompl_exact.constants) are re-exported here, where
# they are applied. URDF axes are normalised by Pinocchio's parser; a model built in code must do
# the same (``axis / np.linalg.norm(axis)`` is within 1e-15 of unit norm).


def check_rotation(R: np.ndarray, what: str) -> None:
    """Raise :class:`UnsupportedModelError` unless ``R`` is a finite proper rotation matrix."""
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise UnsupportedModelError(f"{what}: rotation must be a finite 3x3 matrix, got {R.tolist()}")
    if np.max(np.abs(R.T @ R - np.eye(3))) > ROTATION_TOLERANCE or np.linalg.det(R) < 0:
        raise UnsupportedModelError(
            f"{what}: rotation {np.round(R, 12).tolist()} is not a proper rotation (RᵀR = I within "
            f"{ROTATION_TOLERANCE:g}, det +1); the motion bounds assume rigid placements")


def check_placement(M: pin.SE3, what: str) -> None:
    """Raise :class:`UnsupportedModelError` unless ``M`` is a finite rigid placement."""
    check_rotation(np.asarray(M.rotation), what)
    t = np.asarray(M.translation, dtype=float)
    if not np.all(np.isfinite(t)):
        raise UnsupportedModelError(f"{what}: translation {t.tolist()} must be finite [m]")


def check_joints(model: pin.Model) -> None:
    """The kinematic model is one the motion bounds describe exactly as Pinocchio moves it.

    Every joint is a supported 1-DOF kind (:data:`SUPPORTED_JOINTS`) with finite limits; an
    unaligned joint's axis is a unit vector (:data:`AXIS_NORM_TOLERANCE`); every joint placement
    and frame placement is a rigid transform (:data:`ROTATION_TOLERANCE`).

    Raises:
        UnsupportedModelError: naming the joint (or frame), the bad value and what is accepted.
    """
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        if kind not in SUPPORTED_JOINTS:
            raise UnsupportedModelError(
                f"joint {model.names[j]!r} has type {kind}; the motion bounds support only "
                f"{', '.join(SUPPORTED_JOINTS)} (continuous joints: give them limits in the URDF; "
                "free-flyer and planar bases: fix the base with a base placement)")
        lo, hi = model.lowerPositionLimit[model.joints[j].idx_q], model.upperPositionLimit[model.joints[j].idx_q]
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
            raise UnsupportedModelError(
                f"joint {model.names[j]!r} has limits [{lo}, {hi}]; finite limits are required "
                "(they bound the configuration space OMPL samples and the prismatic motion bounds)")
        if kind in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
            axis = np.asarray(model.joints[j].extract().axis, dtype=float)
            norm = float(np.linalg.norm(axis))
            if not (np.all(np.isfinite(axis)) and abs(norm - 1.0) <= AXIS_NORM_TOLERANCE):
                raise UnsupportedModelError(
                    f"joint {model.names[j]!r} ({kind}) has axis {axis.tolist()} of norm {norm!r}; the axis must "
                    f"be a unit vector (within {AXIS_NORM_TOLERANCE:g}): Pinocchio moves the joint by the axis as "
                    "given, which for a non-unit axis is not the rotation or travel the motion bounds assume "
                    "(pass axis / numpy.linalg.norm(axis))")
        check_placement(model.jointPlacements[j], f"joint {model.names[j]!r} placement")
    for f in model.frames:
        check_placement(f.placement, f"frame {f.name!r} placement")


#: Geometry types the checker can bound: λ needs a container of the body (geometry.hull_points)
#: and η a collision traversal that honours the security margin (OBBRSS meshes, primitives).
SUPPORTED_GEOMETRIES = (coal.BVHModelOBBRSS, coal.Box, coal.Sphere, coal.Capsule, coal.Cylinder, coal.Cone,
                        coal.Ellipsoid, coal.ConvexBase, coal.TriangleP)


def _positive(name: str, kind: str, field: str, values: object) -> None:
    """Every entry of ``values`` a finite number > 0 [m], else InvalidGeometryError naming it."""
    a = np.atleast_1d(np.asarray(values, dtype=float))
    bad = ~(np.isfinite(a) & (a > 0))
    if bad.any():
        raise InvalidGeometryError(
            f"body {name!r} ({kind}): {field} is {a.tolist() if a.size > 1 else float(a[0])!r}; every size must be a "
            "finite number > 0 [m]")


def _finite_points(name: str, kind: str, field: str, P: np.ndarray, at_least: int) -> np.ndarray:
    P = np.asarray(P, dtype=float).reshape(-1, 3)
    if P.shape[0] < at_least:
        raise InvalidGeometryError(
            f"body {name!r} ({kind}): {field} has {P.shape[0]} points; at least {at_least} needed")
    if not np.all(np.isfinite(P)):
        i = int(np.argwhere(~np.isfinite(P))[0][0])
        raise InvalidGeometryError(f"body {name!r} ({kind}): {field}[{i}] = {P[i].tolist()} is not finite")
    return P


def check_geometry(geometry: object, name: str) -> None:
    """The geometry is one the checker can bound and its numbers describe a solid or a surface.

    Sizes (box sides, radii, half-lengths) finite and > 0 [m]; meshes built (coal's BVH processed),
    with at least one triangle and finite vertices; convexes with ≥ 4 finite points spanning a
    volume; triangles with finite, non-collinear corners. A swept-sphere radius (coal's inflation of
    a primitive) is refused: coal 3.0.3's mesh–primitive queries raise "Swept-sphere radius not yet
    supported", so verdicts would depend on which query a pair needs; inflate the primitive itself
    (a larger box, a capsule) instead.

    Raises:
        InvalidGeometryError: naming the body, its type and the bad field.
    """
    valid = [t.__name__ for t in SUPPORTED_GEOMETRIES]
    if not isinstance(geometry, coal.CollisionGeometry):
        raise InvalidGeometryError(
            f"geometry of {name!r} must be a coal primitive or mesh (use ompl_exact.mesh / load_mesh), "
            f"got {type(geometry).__name__}; valid types: {', '.join(valid)}")
    if isinstance(geometry, (coal.Plane, coal.Halfspace)):
        raise InvalidGeometryError(
            f"geometry of {name!r} is an unbounded {type(geometry).__name__}; use CollisionWorld.add_halfspace "
            "(or add_obstacle with a coal.Halfspace) for a half-space, two for a plane, or a large thin coal.Box")
    if is_mesh(geometry) and not isinstance(geometry, coal.BVHModelOBBRSS):
        raise InvalidGeometryError(
            f"mesh {name!r} is a {type(geometry).__name__}; use OBBRSS meshes (ompl_exact.mesh / load_mesh): "
            "other bounding volumes ignore the security margin the distance bound relies on")
    if not isinstance(geometry, SUPPORTED_GEOMETRIES):
        raise InvalidGeometryError(
            f"geometry of {name!r} is a {type(geometry).__name__}, which the checker cannot bound; "
            f"valid types: {', '.join(valid)}")
    kind = type(geometry).__name__
    get = getattr(geometry, "getSweptSphereRadius", None)
    if get is not None:
        r = float(get())
        if r != 0.0:
            raise InvalidGeometryError(
                f"body {name!r} ({kind}): swept-sphere radius is {r!r}; only 0 is supported (coal 3.0.3 cannot "
                "query a mesh against an inflated primitive) — inflate the primitive itself instead")
    g = geometry
    if isinstance(g, coal.BVHModelOBBRSS):
        if g.build_state != coal.BVHBuildState.BVH_BUILD_STATE_PROCESSED:
            raise InvalidGeometryError(f"mesh {name!r}: not built (build state {g.build_state}); call endModel()")
        if g.num_tris < 1 or g.num_vertices < 3:
            raise InvalidGeometryError(
                f"mesh {name!r}: {g.num_tris} triangles and {g.num_vertices} vertices; an empty mesh bounds nothing")
        _finite_points(name, kind, "vertices", np.asarray(g.vertices()), 3)
    elif isinstance(g, coal.Box):
        _positive(name, kind, "halfSide", g.halfSide)
    elif isinstance(g, coal.Sphere):
        _positive(name, kind, "radius", g.radius)
    elif isinstance(g, (coal.Capsule, coal.Cylinder, coal.Cone)):
        _positive(name, kind, "radius", g.radius)
        _positive(name, kind, "halfLength", g.halfLength)
    elif isinstance(g, coal.Ellipsoid):
        _positive(name, kind, "radii", g.radii)
    elif isinstance(g, coal.TriangleP):
        P = _finite_points(name, kind, "corners (a, b, c)", np.array([g.a, g.b, g.c]), 3)
        if not np.linalg.norm(np.cross(P[1] - P[0], P[2] - P[0])) > 0.0:
            raise InvalidGeometryError(f"body {name!r} ({kind}): corners {P.tolist()} are collinear (zero area)")
    elif isinstance(g, coal.ConvexBase):
        P = _finite_points(name, kind, "points", np.array([np.asarray(p) for p in g.points()]), 4)
        if np.linalg.matrix_rank(P[1:] - P[0], tol=1e-12) < 3:
            raise InvalidGeometryError(f"body {name!r} ({kind}): its {len(P)} points are coplanar (no volume)")


def clone_geometry(geometry: coal.CollisionGeometry) -> coal.CollisionGeometry:
    """The world's own copy of a geometry, so that a later change to the caller's object (a box
    enlarged in place, a mesh vertex replaced) changes nothing the world checks."""
    out = geometry.clone()
    out.computeLocalAABB()
    return out


def adjacent_bodies(model: pin.Model, collision: pin.GeometryModel) -> set[frozenset[str]]:
    """Pairs of bodies (geometry names) whose joints are parent and child in ``model``.

    Adjacent links touch at their common joint by construction, so robots are modelled without
    those pairs (as in Pinocchio/MoveIt set-ups). Computed on the model as loaded, before any
    joint is locked.
    """
    by_joint: dict[int, list[str]] = {}
    for go in collision.geometryObjects:
        by_joint.setdefault(int(go.parentJoint), []).append(go.name)
    out = set()
    for j, names in by_joint.items():
        if j == 0:
            continue
        for other in by_joint.get(int(model.parents[j]), ()):
            for n in names:
                out.add(frozenset((n, other)))
    return out


def lock_joints(model: pin.Model, collision: pin.GeometryModel, locked: Mapping[str, float]):
    q_ref = pin.neutral(model)
    ids = []
    valid = [model.names[j] for j in range(1, model.njoints)]
    for name, value in locked.items():
        if not model.existJointName(name):
            raise UnknownNameError("joint to lock", name, valid)
        jid = model.getJointId(name)
        q_ref[model.joints[jid].idx_q] = float(value)
        ids.append(jid)
    reduced, reduced_geom = pin.buildReducedModel(model, collision, ids, q_ref)
    return reduced, reduced_geom


def parse_srdf(path: Path) -> set[tuple[str, str]]:
    """Disabled link pairs of an SRDF (``<disable_collisions link1=.. link2=..>``)."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ModelFileError("cannot parse SRDF", path, str(exc)) from exc
    out = set()
    for el in root.iter("disable_collisions"):
        a, b = el.get("link1"), el.get("link2")
        if not a or not b:
            raise ModelFileError("malformed SRDF", path, "disable_collisions needs link1 and link2 attributes")
        out.add((a, b))
    return out
