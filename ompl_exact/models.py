"""Loading robot models for the world: what the motion bounds support, and the pair rule's inputs.

* :data:`SUPPORTED_JOINTS` / :func:`check_joints` — 1-DOF revolute and prismatic joints with finite
  limits (the λ bounds of :mod:`ompl_exact.motion` are derived for those only);
* :data:`SUPPORTED_GEOMETRIES` / :func:`check_geometry` — bodies λ can contain and η can bound;
* :func:`adjacent_bodies`, :func:`parse_srdf` — the robot-link exclusions of the pair rule
  (:meth:`ompl_exact.world.CollisionWorld._keep_pair`), and :func:`lock_joints`.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path

import coal
import pinocchio as pin

from .errors import InvalidGeometryError, ModelFileError, UnknownNameError, UnsupportedModelError
from .geometry import is_mesh, swept_sphere_radius

__all__ = ["SUPPORTED_JOINTS", "SUPPORTED_GEOMETRIES", "check_joints", "check_geometry", "adjacent_bodies",
           "lock_joints", "parse_srdf", "first_line"]

#: Pinocchio joint types the motion bounds handle (1-DOF revolute and prismatic joints).
SUPPORTED_JOINTS = (
    "JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
    "JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned",
)


def first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def check_joints(model: pin.Model) -> None:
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


#: Geometry types the checker can bound: λ needs a container of the body (geometry.hull_points)
#: and η a collision traversal that honours the security margin (OBBRSS meshes, primitives).
SUPPORTED_GEOMETRIES = (coal.BVHModelOBBRSS, coal.Box, coal.Sphere, coal.Capsule, coal.Cylinder, coal.Cone,
                        coal.Ellipsoid, coal.ConvexBase, coal.TriangleP)


def check_geometry(geometry: object, name: str) -> None:
    valid = [t.__name__ for t in SUPPORTED_GEOMETRIES]
    if not isinstance(geometry, coal.CollisionGeometry):
        raise InvalidGeometryError(
            f"geometry of {name!r} must be a coal primitive or mesh (use ompl_exact.mesh / load_mesh), "
            f"got {type(geometry).__name__}; valid types: {', '.join(valid)}")
    if isinstance(geometry, (coal.Plane, coal.Halfspace)):
        raise InvalidGeometryError(
            f"geometry of {name!r} is an unbounded {type(geometry).__name__}; use a large thin coal.Box")
    if is_mesh(geometry) and not isinstance(geometry, coal.BVHModelOBBRSS):
        raise InvalidGeometryError(
            f"mesh {name!r} is a {type(geometry).__name__}; use OBBRSS meshes (ompl_exact.mesh / load_mesh): "
            "other bounding volumes ignore the security margin the distance bound relies on")
    if not isinstance(geometry, SUPPORTED_GEOMETRIES):
        raise InvalidGeometryError(
            f"geometry of {name!r} is a {type(geometry).__name__}, which the checker cannot bound; "
            f"valid types: {', '.join(valid)}")
    swept_sphere_radius(geometry)  # raises InvalidGeometryError when not finite and >= 0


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
