"""The collision world: one Pinocchio model and one collision GeometryModel for everything.

A :class:`CollisionWorld` holds one or more robots (each a kinematic tree loaded from URDF, with a
name prefix and a base placement) and static obstacles, all as Pinocchio geometry objects. The
combined configuration vector stacks the robots' joint coordinates in the order they were added.

Bodies are Pinocchio geometry objects; a *body name* is the geometry object's name (``r2/
forearm_link_0``, ``cage``, ...). There are three kinds: a robot's *links* (loaded with the robot),
*attached* bodies (tools, carried parts: :meth:`CollisionWorld.attach`) and static *obstacles*.
The collision pairs (:attr:`CollisionWorld.pairs`) are every pair of bodies that can move
relative to each other, minus exactly these exclusions (the rule is stated once, in
:meth:`CollisionWorld._keep_pair`):

* both bodies on the same Pinocchio joint: rigidly fixed to each other (links merged by fixed or
  locked joints, a tool and the link it is attached to) or both static;
* pairs disabled with :meth:`CollisionWorld.disable_pair` (the explicit way out, any kinds);
* for two *links of the same robot* only: adjacent links (the joint of one is the parent of the
  other's, in the robot's model *before* joints are locked) and link pairs its SRDF disables.

An attached body is therefore checked against its own arm's links too (a carried rod against
the forearm), whatever the arm's SRDF says about the link it hangs on; bodies of different
robots are always checked against each other.

What the world accepts is checked at the door (:mod:`ompl_exact.models`): joints whose motion the
bounds describe exactly as Pinocchio computes it (supported kinds, finite limits, unit axes, rigid
placements) and geometries that are solids or surfaces (finite, positive sizes; built, non-empty
meshes; no swept-sphere inflation), else a typed error naming the joint or body and the field. The
world keeps its own copy of every geometry: changing the caller's object afterwards changes nothing
it checks. Bodies on one joint are no pair (their distance never changes); a contact between the
static parts of different owners — a robot's base against an obstacle or another robot — refuses
the world for checking (:meth:`CollisionWorld.static_overlaps`, :class:`~ompl_exact.errors.
StaticOverlapError`) unless the pair is disabled knowingly.

Static checks (:meth:`is_valid`) use a security margin of at least
:data:`ompl_exact.constants.MIN_MARGIN` and no GJK warm start: with Pinocchio's defaults coal can
report a penetrating pair as free (see ``distance`` module). :meth:`distance` is coal's exact
distance, for tests and tools, not for the checker's inner loop.
"""

from __future__ import annotations

import math
import threading
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from . import robots as _robots
from ._compiled import within_limits
from .constants import LIMIT_TOLERANCE, MIN_MARGIN
from .distance import make_request
from .errors import (
    InvalidArgumentError,
    InvalidConfigurationError,
    InvalidGeometryError,
    ModelFileError,
    StaticOverlapError,
    StaticOverlapWarning,
    UnknownNameError,
    UnsupportedModelError,
)
from .geometry import as_placement, hull_points, mesh, triangle_count
from .halfspace import DEFAULT_EXTENT, Halfspace, check_halfspace, reach_radius, stand_in_box
from .models import (
    SUPPORTED_GEOMETRIES,
    SUPPORTED_JOINTS,
    adjacent_bodies,
    check_geometry,
    check_joints,
    check_placement,
    clone_geometry,
    first_line,
    lock_joints,
    parse_srdf,
)
from .pointcloud import PointCloud, body_parts_diameter, check_points, voxel_grid, voxel_mesh
from .static import StaticChecker

__all__ = ["CollisionWorld", "Body", "DistanceReport", "StaticOverlap", "StaticChecker", "SUPPORTED_JOINTS",
           "SUPPORTED_GEOMETRIES"]

@dataclass(frozen=True)
class Body:
    """One collision body.

    Attributes:
        name: geometry object name (unique in the world).
        index: geometry object index in :attr:`CollisionWorld.collision_model`.
        joint: Pinocchio joint the body moves with (0 = static).
        link: name of the Pinocchio frame (URDF link) the body is attached to.
        owner: robot prefix for robot bodies (links and attached bodies), ``None`` for obstacles.
        triangles: triangle count (0 for primitives).
        attached: True for bodies added with :meth:`CollisionWorld.attach` (tools, carried parts).
    """

    name: str
    index: int
    joint: int
    link: str
    owner: str | None
    triangles: int
    attached: bool = False

    @property
    def is_static(self) -> bool:
        return self.joint == 0


@dataclass(frozen=True)
class DistanceReport:
    """Exact minimum distance over the world's collision pairs at one configuration.

    Attributes:
        distance: minimum distance in [m] (<= 0 means contact or penetration).
        pair: body names of the closest pair (``None`` when the world has no pairs).
    """

    distance: float
    pair: tuple[str, str] | None


@dataclass(frozen=True)
class StaticOverlap:
    """Two bodies that can never move relative to each other and are in contact.

    Attributes:
        bodies: the two body names.
        distance: coal's exact distance [m] (negative: penetration depth for primitives; meshes
            that intersect report 0); contact means within :data:`~ompl_exact.distance.MIN_MARGIN`.
        kind: ``"error"`` — a robot's static part (a base link, a body attached to it) against an
            obstacle or another robot: checking refuses the world (:class:`StaticOverlapError`);
            ``"warning"`` — two obstacles that penetrate each other by more than the margin (a box
            sunk into its tray; flush contact is not listed, and intersecting meshes, whose coal
            distance is 0, are not either): said once, checking goes on;
            ``"disabled"`` — an error the user turned off with :meth:`CollisionWorld.disable_pair`.
    """

    bodies: tuple[str, str]
    distance: float
    kind: str


@dataclass
class _Robot:
    prefix: str
    joint_ids: list[int]            # Pinocchio joint indices of this robot in the combined model
    disabled_links: set[frozenset[str]]  # SRDF-disabled link pairs, prefixed names
    adjacent_bodies: set[frozenset[str]]  # link bodies on adjacent joints before locking, prefixed


class CollisionWorld:
    """Robots and obstacles in one Pinocchio model; see the module docstring.

    Build with :meth:`from_robot`, :meth:`from_urdf` or :meth:`from_model`, then
    :meth:`add_robot`, :meth:`add_obstacle`, :meth:`attach`. Checkers built from a world keep a
    snapshot; modifying the world afterwards makes them raise :class:`WorldChangedError`.
    """

    def __init__(self) -> None:
        self._model = pin.Model()
        self._collision_model = pin.GeometryModel()
        self._robots: list[_Robot] = []
        self._owner: dict[str, str | None] = {}     # geometry name -> robot prefix or None
        self._frame_owner: dict[str, str] = {}      # frame name -> robot prefix
        self._attached: set[str] = set()            # names of bodies added with attach()
        self._user_disabled: set[frozenset[str]] = set()
        self._clouds: dict[str, PointCloud] = {}    # point-cloud obstacles by body name
        self._halfspaces: dict[str, Halfspace] = {}  # half-space obstacles by body name
        self._revision = 0
        self._built: dict | None = None
        # Guards the one shared Pinocchio Data (forward kinematics) and the world's own
        # GeometryData; see shared_data().
        self._data_lock = threading.RLock()

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_robot(cls, name: str, *, prefix: str = "", base: object = None,
                   locked_joints: Mapping[str, float] | None = None) -> "CollisionWorld":
        """A world with one example-robot-data robot (``ur3``, ``ur5``, ``ur10``, ``panda``).

        Args:
            name: registry name; unknown names raise :class:`UnknownNameError` listing the valid ones.
            prefix: prepended to every joint, frame and body name of this robot.
            base: base placement in the world (see :func:`ompl_exact.geometry.as_placement`).
            locked_joints: overrides the registry's locked joints ({joint name: value}).
        """
        world = cls()
        world.add_robot(name, prefix=prefix, base=base, locked_joints=locked_joints)
        return world

    @classmethod
    def from_urdf(cls, urdf: str | PathLike, srdf: str | PathLike | None = None,
                  package_dirs: Sequence[str | PathLike] | None = None, *, prefix: str = "",
                  base: object = None, locked_joints: Mapping[str, float] | None = None) -> "CollisionWorld":
        """A world with one robot from URDF (+ optional SRDF for self-collision pairs)."""
        world = cls()
        world.add_urdf(urdf, srdf, package_dirs, prefix=prefix, base=base, locked_joints=locked_joints)
        return world

    @classmethod
    def from_model(cls, model: pin.Model, collision_model: pin.GeometryModel, *, prefix: str = "",
                   base: object = None, disabled_links: Iterable[tuple[str, str]] = ()) -> "CollisionWorld":
        """A world with one robot given as Pinocchio objects (e.g. a model built in code).

        ``disabled_links`` plays the role of an SRDF: pairs of link (frame) names never checked.
        """
        return cls().add_model(model, collision_model, prefix=prefix, base=base, disabled_links=disabled_links)

    def add_model(self, model: pin.Model, collision_model: pin.GeometryModel, *, prefix: str = "",
                  base: object = None, disabled_links: Iterable[tuple[str, str]] = ()) -> "CollisionWorld":
        """Add a robot given as Pinocchio objects (see :meth:`from_model`); returns ``self``."""
        self._append(model, collision_model, prefix, base, disabled_links)
        return self

    def add_robot(self, name: str, *, prefix: str = "", base: object = None,
                  locked_joints: Mapping[str, float] | None = None) -> "CollisionWorld":
        """Add an example-robot-data robot by name (see :meth:`from_robot`); returns ``self``."""
        spec = _robots.robot_spec(name)
        urdf, srdf, share = _robots.robot_files(spec)
        locked = dict(spec.locked_joints) if locked_joints is None else dict(locked_joints)
        return self.add_urdf(urdf, srdf, [share], prefix=prefix, base=base, locked_joints=locked)

    def add_urdf(self, urdf: str | PathLike, srdf: str | PathLike | None = None,
                 package_dirs: Sequence[str | PathLike] | None = None, *, prefix: str = "",
                 base: object = None, locked_joints: Mapping[str, float] | None = None) -> "CollisionWorld":
        """Add a robot from URDF at ``base`` with name ``prefix``; returns ``self``.

        Raises:
            ModelFileError: URDF/SRDF missing or unreadable, or a mesh it references is missing.
            UnknownNameError: a locked joint name is not in the model.
        """
        urdf = Path(urdf)
        if not urdf.is_file():
            raise ModelFileError("URDF file not found:", urdf)
        if srdf is not None and not Path(srdf).is_file():
            raise ModelFileError("SRDF file not found:", srdf)
        dirs = [str(d) for d in (package_dirs or [])]
        if not dirs:
            dirs = [str(_robots.example_robot_data_share())]
        try:
            model, collision = pin.buildModelsFromUrdf(str(urdf), package_dirs=dirs,
                                                       geometry_types=pin.COLLISION)
        except (ValueError, RuntimeError, OSError) as exc:
            raise ModelFileError("cannot load URDF", urdf, first_line(exc)) from exc
        for go in collision.geometryObjects:
            path = go.meshPath
            if path and path not in ("BOX", "SPHERE", "CYLINDER", "CAPSULE", "CONE") and not Path(path).is_file():
                raise ModelFileError("mesh referenced by URDF not found:", path, f"(body {go.name!r} in {urdf})")
        # Adjacency is a property of the robot as built, not of which joints are locked: locking
        # the elbow must not make the upper arm "adjacent" to the wrist and drop that pair.
        adjacent = adjacent_bodies(model, collision)
        if locked_joints:
            model, collision = lock_joints(model, collision, locked_joints)
        disabled = parse_srdf(Path(srdf)) if srdf is not None else set()
        self._append(model, collision, prefix, base, [tuple(p) for p in disabled], adjacent)
        return self

    def add_obstacle(self, name: str, geometry: coal.CollisionGeometry, placement: object = None) -> "CollisionWorld":
        """Add a static obstacle; returns ``self``.

        Args:
            name: unique body name.
            geometry: a coal primitive (``coal.Box``, ``coal.Cylinder``, ...), a triangle mesh
                (:func:`ompl_exact.mesh`, :func:`ompl_exact.load_mesh`), or a ``coal.Halfspace``
                (its plane moved by ``placement``; then as :meth:`add_halfspace` with the default
                extent).
            placement: world placement (pin.SE3, 4x4 matrix, translation, or (R, t)).
        """
        self._check_new_name(name)
        if isinstance(geometry, coal.Halfspace):
            M = as_placement(placement)
            n = np.asarray(M.rotation) @ np.asarray(geometry.n, dtype=float)
            norm = float(np.linalg.norm(n))
            d = float(geometry.d) / norm if norm > 0 else float(geometry.d)
            n = n / norm if norm > 0 else n
            return self.add_halfspace(name, n, d + float(n @ np.asarray(M.translation)))
        check_geometry(geometry, name)
        go = pin.GeometryObject(name, 0, 0, as_placement(placement), clone_geometry(geometry))
        self._collision_model.addGeometryObject(go)
        self._owner[name] = None
        self._touch()
        return self

    def add_point_cloud(self, name: str, points: object, resolution: float,
                        placement: object = None) -> "CollisionWorld":
        """Add a point cloud (a depth scan) as a static obstacle; returns ``self``.

        The checker certifies against the faces of the occupied voxels of edge ``resolution``, a
        conservative stand-in for the points (:mod:`ompl_exact.pointcloud` proves η against the
        points from it): bodies are kept up to one voxel diagonal, ``√3·resolution``, farther
        from the points than needed. A body part smaller than that diagonal is seen only under
        the surface convention of meshes, narrowed to one voxel (:meth:`cloud_small_parts` lists
        them; :mod:`ompl_exact.pointcloud`). The judge (:class:`~ompl_exact.judge.Judge`) judges against
        the points themselves.

        Args:
            name: unique body name.
            points: ``(n, 3)`` points [m] in the frame ``placement`` (the world frame by default).
            resolution: voxel edge [m], > 0 (1 cm for a scan of a table, say).
            placement: the cloud's frame in the world (the sensor's pose, e.g.).

        Raises:
            InvalidGeometryError: points not an (n >= 1, 3) array of finite numbers.
            InvalidArgumentError: a bad resolution, or more than
                :data:`~ompl_exact.pointcloud.MAX_VOXELS` occupied voxels; a bad or taken name.
        """
        self._check_new_name(name)
        P, h = check_points(points, resolution, name)
        origin, voxels = voxel_grid(P, h, name)
        V, F = voxel_mesh(origin, voxels, h)
        self.add_obstacle(name, mesh(V, F), placement)
        P.setflags(write=False)
        voxels.setflags(write=False)
        self._clouds[name] = PointCloud(name, P, h, origin, voxels)
        return self

    def add_halfspace(self, name: str, normal: object, offset: float,
                      extent: float = DEFAULT_EXTENT) -> "CollisionWorld":
        """Add the half-space ``{x : normal·x ≤ offset}`` (a floor, a wall) as an obstacle; returns
        ``self``.

        Stored as a box that is the half-space wherever bodies can go (:mod:`ompl_exact.halfspace`):
        exact for every body that stays within ``extent`` [m] of the plane's point closest to the
        world origin, which is checked for every body paired with it when the world is first
        checked (:meth:`require_checkable`: an InvalidGeometryError names a body that could
        leave it and the extent it needs).

        Args:
            name: unique body name.
            normal: outward normal (3 numbers), world frame.
            offset: ``d`` [m]; a floor at height z is ``normal = (0, 0, 1), offset = z`` (a
                normal that is not a unit vector scales the offset with it: the set is
                ``{x : normal·x ≤ offset}`` as given).
            extent: the stand-in box's half size along the plane and depth [m].

        Raises:
            InvalidArgumentError: a zero or non-finite normal, a non-finite offset, a bad extent.
        """
        self._check_new_name(name)
        h = check_halfspace(name, normal, offset, extent)
        box, placement = stand_in_box(h)
        self.add_obstacle(name, box, placement)
        self._halfspaces[name] = h
        return self

    @property
    def halfspaces(self) -> dict[str, Halfspace]:
        """The half-space obstacles (:meth:`add_halfspace`) by body name."""
        return dict(self._halfspaces)

    @property
    def point_clouds(self) -> dict[str, PointCloud]:
        """The point-cloud obstacles (:meth:`add_point_cloud`) by body name."""
        return dict(self._clouds)

    def attach(self, name: str, geometry: coal.CollisionGeometry, link: str,
               placement: object = None) -> "CollisionWorld":
        """Attach a rigid body (a tool, a carried rod) to a robot link; returns ``self``.

        The body moves with ``link`` and is checked against every body not on the same joint,
        its own arm's links included: the arm's SRDF and adjacency exclusions describe the arm's
        links, not what it carries (use :meth:`disable_pair` for pairs that touch by design).

        Args:
            link: frame name (URDF link, with the robot's prefix).
            placement: placement of the body in the link frame.
        """
        self._check_new_name(name)
        check_geometry(geometry, name)
        M = as_placement(placement)
        if not self._model.existFrame(link):
            links = [f.name for f in self._model.frames if f.type == pin.FrameType.BODY]
            raise UnknownNameError("link", link, links)
        fid = self._model.getFrameId(link)
        frame = self._model.frames[fid]
        go = pin.GeometryObject(name, frame.parentJoint, fid, frame.placement * M, clone_geometry(geometry))
        self._collision_model.addGeometryObject(go)
        # The robot the link belongs to (a body on a base link hangs on the universe joint 0,
        # which belongs to no robot: the frame says whose it is).
        self._owner[name] = self._frame_owner.get(link)
        self._attached.add(name)
        self._touch()
        return self

    def disable_pair(self, body_a: str, body_b: str) -> "CollisionWorld":
        """Never check the pair of bodies ``body_a``–``body_b``; returns ``self``."""
        names = self.body_names
        for b in (body_a, body_b):
            if b not in names:
                raise UnknownNameError("body", b, names)
        self._user_disabled.add(frozenset((body_a, body_b)))
        self._touch()
        return self

    # ------------------------------------------------------------------ properties
    @property
    def model(self) -> pin.Model:
        """The combined Pinocchio model (read it, do not modify it)."""
        return self._model

    @property
    def collision_model(self) -> pin.GeometryModel:
        """The collision GeometryModel; its ``collisionPairs`` are :attr:`pairs`."""
        self._build()
        return self._collision_model

    @property
    def revision(self) -> int:
        """Incremented on every modification; checkers compare it to detect stale snapshots."""
        return self._revision

    @property
    def nq(self) -> int:
        """Dimension of the configuration vector."""
        return int(self._model.nq)

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits [rad or m], shape (nq,)."""
        return np.array(self._model.lowerPositionLimit, dtype=float)

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits [rad or m], shape (nq,)."""
        return np.array(self._model.upperPositionLimit, dtype=float)

    @property
    def joint_names(self) -> list[str]:
        """Name of the joint behind each configuration coordinate."""
        names = [""] * self.nq
        for j in range(1, self._model.njoints):
            names[self._model.joints[j].idx_q] = self._model.names[j]
        return names

    @property
    def robot_prefixes(self) -> list[str]:
        return [r.prefix for r in self._robots]

    @property
    def bodies(self) -> list[Body]:
        """All collision bodies, in geometry-object order."""
        return list(self._build()["bodies"])

    @property
    def body_names(self) -> list[str]:
        return [go.name for go in self._collision_model.geometryObjects]

    @property
    def pairs(self) -> list[tuple[str, str]]:
        """Collision pairs by body names (see module docstring for the rules)."""
        b = self._build()
        return [(b["bodies"][i].name, b["bodies"][j].name) for i, j in b["pairs"]]

    @property
    def pair_indices(self) -> list[tuple[int, int]]:
        """Collision pairs as geometry-object index pairs (same order as :attr:`pairs`)."""
        return list(self._build()["pairs"])

    @property
    def disabled_pairs(self) -> list[tuple[str, str]]:
        """Body pairs turned off with :meth:`disable_pair` (each as sorted names, sorted)."""
        return sorted(tuple(sorted(p)) for p in self._user_disabled)

    def static_overlaps(self) -> list[StaticOverlap]:
        """Every two bodies that cannot move relative to each other and are in contact.

        Bodies on the same Pinocchio joint never form a collision pair (no motion changes their
        distance), so their contact is decided here, once per world revision, instead: pairs of
        bodies of *different owners* on one joint — in practice static bodies: an obstacle, a
        robot's base link or a body attached to it, another robot's base — whose world boxes come
        within :data:`~ompl_exact.distance.MIN_MARGIN` and which coal's collision query (that margin,
        no warm start) finds in contact. A robot's own rigid parts (links merged by fixed joints, a
        tool and its link) are its design and are not listed. See :class:`StaticOverlap` for the
        kinds; checking a world with an ``"error"`` raises :class:`StaticOverlapError`.
        """
        built = self._build()
        if "overlaps" not in built:
            built["overlaps"] = self._find_static_overlaps(built)
        return list(built["overlaps"])

    def require_checkable(self) -> None:
        """Raise :class:`StaticOverlapError` when a robot's static part touches an obstacle or
        another robot (not disabled); warn once (:class:`StaticOverlapWarning`) about obstacles
        that touch each other; raise :class:`InvalidGeometryError` when a body paired with a point
        cloud has a part smaller than the cloud's voxel diagonal (:meth:`add_point_cloud`). Called
        by every checker when it is built and by :meth:`is_valid`."""
        built = self._build()
        if built.get("checkable"):
            return
        self.check_halfspace_extents()
        overlaps = self.static_overlaps()
        errors = [o for o in overlaps if o.kind == "error"]
        if errors:
            raise StaticOverlapError(errors)
        touching = [o for o in overlaps if o.kind == "warning"]
        if touching:
            listed = "; ".join(f"{a} / {b} ({d:.3g} m)" for (a, b), d, _ in
                               ((o.bodies, o.distance, o.kind) for o in touching[:5]))
            warnings.warn(f"{len(touching)} pair(s) of obstacles are in contact ({listed}): obstacles never move, so "
                          "this changes no verdict, but it may be a placement mistake", StaticOverlapWarning,
                          stacklevel=3)
        built["checkable"] = True

    def cloud_small_parts(self) -> list[tuple[str, str, float, float]]:
        """Bodies paired with a point cloud that have a connected part smaller than the cloud's
        voxel diagonal: ``(cloud, body, part diameter bound [m], voxel diagonal [m])`` each.

        For these the cloud's bound rests on the world's surface convention, narrowed to one
        voxel (:mod:`ompl_exact.pointcloud`, 2): such a part strictly inside one occupied voxel,
        touching none of its faces, while the rest of its body is outside that voxel, is not
        seen. Empty: the bound against the points needs no such convention.
        """
        built = self._build()
        if "cloud_small_parts" not in built:
            built["cloud_small_parts"] = self._find_cloud_small_parts(built)
        return list(built["cloud_small_parts"])

    def _find_cloud_small_parts(self, built: dict) -> tuple[tuple[str, str, float, float], ...]:
        if not self._clouds:
            return ()
        bodies = built["bodies"]
        geoms = self._collision_model.geometryObjects
        sizes: dict[int, float] = {}
        out = []
        for i, j in built["pairs"]:
            for c, o in ((i, j), (j, i)):
                cloud = self._clouds.get(bodies[c].name)
                if cloud is None or bodies[o].name in self._clouds:
                    continue
                if o not in sizes:
                    sizes[o] = body_parts_diameter(geoms[o].geometry)
                need = cloud.min_part_diameter
                if not sizes[o] >= need:
                    out.append((cloud.name, bodies[o].name, sizes[o], need))
        return tuple(out)

    def check_halfspace_extents(self) -> None:
        """Every body a half-space is checked against stays where its stand-in box is exact
        (:mod:`ompl_exact.halfspace`): paired moving bodies, and static parts of robots (decided
        by :meth:`static_overlaps` against the box). Part of :meth:`require_checkable`; called by
        :func:`~ompl_exact.verify` too.

        Raises:
            InvalidGeometryError: naming the body, its reach and the extent it needs.
        """
        if not self._halfspaces:
            return
        built = self._build()
        bodies = built["bodies"]
        partners: dict[str, set[int]] = {name: set() for name in self._halfspaces}
        for i, j in built["pairs"]:
            for h, o in ((i, j), (j, i)):
                if bodies[h].name in partners:
                    partners[bodies[h].name].add(o)
        for b in bodies:
            if b.is_static and b.owner is not None:
                for name in partners:
                    partners[name].add(b.index)
        reach: dict[int, float] = {}
        for name, others in partners.items():
            h = self._halfspaces[name]
            c = float(np.linalg.norm(h.anchor))
            for o in sorted(others):
                if bodies[o].name in self._halfspaces:
                    continue
                if o not in reach:
                    reach[o] = reach_radius(self._model, bodies[o].joint, self.hull(o))
                need = c + reach[o]
                if not need <= h.extent:
                    raise InvalidGeometryError(
                        f"body {bodies[o].name!r} can reach {reach[o]:.4g} m from the world origin, beyond the extent "
                        f"{h.extent:g} m of half-space {name!r} around its anchor {np.round(h.anchor, 6).tolist()} "
                        f"(needed: extent >= {need:.4g} m); pass a larger extent to add_halfspace "
                        "(ompl_exact.halfspace)")

    def _find_static_overlaps(self, built: dict) -> tuple[StaticOverlap, ...]:
        bodies = built["bodies"]
        by_joint: dict[int, list[Body]] = {}
        for body in bodies:
            by_joint.setdefault(body.joint, []).append(body)
        # Different owners (None: obstacles), or two obstacles: a robot's own rigid parts are its design.
        # Two half-spaces always meet (unless parallel): that is no placement mistake, so no pair.
        candidates = [(x, y) for group in by_joint.values() for i, x in enumerate(group) for y in group[i + 1:]
                      if (x.owner != y.owner or x.owner is None)
                      and not (x.name in self._halfspaces and y.name in self._halfspaces)]
        if not candidates:
            return ()
        # Their relative placement is the same at every configuration; the neutral one will do.
        oMg = self._placements_at(self.neutral())
        geoms = self._collision_model.geometryObjects
        corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)

        def world_box(i: int) -> tuple[np.ndarray, np.ndarray]:
            g = geoms[i].geometry
            lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
            P = lo + corners * (hi - lo)
            W = P @ np.asarray(oMg[i].rotation).T + np.asarray(oMg[i].translation)
            return W.min(axis=0) - MIN_MARGIN, W.max(axis=0) + MIN_MARGIN

        boxes = {i: world_box(i) for i in {b.index for pair in candidates for b in pair}}
        request = make_request(MIN_MARGIN, 0.0)  # contact = within the margin, as for every static check
        result = coal.CollisionResult()
        dreq, dres = coal.DistanceRequest(), coal.DistanceResult()
        out = []
        for x, y in candidates:
            (lx, hx), (ly, hy) = boxes[x.index], boxes[y.index]
            if np.any(lx > hy) or np.any(ly > hx):
                continue  # a separating axis of the boxes: farther apart than the margin
            tx, ty = coal.Transform3s(oMg[x.index]), coal.Transform3s(oMg[y.index])
            result.clear()
            coal.collide(geoms[x.index].geometry, tx, geoms[y.index].geometry, ty, request, result)
            if not result.isCollision():
                continue
            dres.clear()
            coal.distance(geoms[x.index].geometry, tx, geoms[y.index].geometry, ty, dreq, dres)
            d = float(dres.min_distance)
            obstacles = x.owner is None and y.owner is None
            if obstacles and not d < -MIN_MARGIN:
                continue  # obstacles flush against each other (walls meeting at a corner) are normal
            if frozenset((x.name, y.name)) in self._user_disabled:
                kind = "disabled"
            else:
                kind = "warning" if obstacles else "error"
            out.append(StaticOverlap((x.name, y.name), d, kind))
        return tuple(out)

    @property
    def obstacle_triangles(self) -> int:
        """Total triangle count of the static obstacles."""
        return sum(b.triangles for b in self.bodies if b.owner is None)

    def body(self, name: str) -> Body:
        """The body named ``name``."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise UnknownNameError("body", name, self.body_names)

    # ------------------------------------------------------------------ configurations
    def validate(self, q: object, what: str = "configuration") -> np.ndarray:
        """Return ``q`` as a float array after checking length, finiteness and joint limits.

        Raises:
            InvalidConfigurationError: naming the offending coordinate, its value and its limits.
        """
        try:
            a = np.array(q, dtype=float)  # a copy: checkers keep configurations in their caches
        except (TypeError, ValueError) as exc:
            raise InvalidConfigurationError(f"{what} is not a numeric vector: {q!r}") from exc
        built = self._build()
        if a.shape != built["lower_tol"].shape:
            raise InvalidConfigurationError(
                f"{what} must have length {self.nq} (joints: {', '.join(self.joint_names)}), got shape {a.shape}")
        # One combined test on the hot path (NaN fails it); diagnose only on failure.
        if within_limits(a.reshape(1, -1), built["lower_tol"], built["upper_tol"]):
            return a
        if not np.all(np.isfinite(a)):
            i = int(np.argmax(~np.isfinite(a)))
            raise InvalidConfigurationError(f"{what}[{i}] ({self.joint_names[i]}) is {a[i]}; must be finite")
        lo, hi = built["lower"], built["upper"]
        i = int(np.nonzero((a < built["lower_tol"]) | (a > built["upper_tol"]))[0][0])
        raise InvalidConfigurationError(
            f"{what}[{i}] ({self.joint_names[i]}) = {a[i]:.6g} is outside its limits [{lo[i]:.6g}, {hi[i]:.6g}]")

    def validate_path(self, path: Sequence[object], what: str = "path") -> np.ndarray:
        """Every configuration of ``path`` checked as :meth:`validate` does, as one (n, nq) float
        array (a copy; n may be 0).

        One test for the whole path (:func:`~ompl_exact._compiled.within_limits`): validating the
        two configurations of a segment one by one took ~25 us, numpy's comparisons on the whole
        array ~13 us, both more than the compiled core spends on a cached segment (~3 us). On a
        failure every configuration is validated in turn, so the error names the first bad one as
        ``what[i]``.

        Raises:
            InvalidConfigurationError: as :meth:`validate`, for ``what[i]``.
        """
        try:
            a = np.array(path, dtype=float)
        except (TypeError, ValueError):
            a = None
        if a is not None and a.ndim == 2:
            built = self._build()
            if within_limits(a, built["lower_tol"], built["upper_tol"]):  # NaN and a wrong nq fail it
                return a
        checked = [self.validate(q, f"{what}[{i}]") for i, q in enumerate(path)]
        return np.array(checked, dtype=float).reshape(-1, self.nq)

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """A configuration drawn uniformly within the joint limits."""
        b = self._build()
        return rng.uniform(b["lower"], b["upper"])

    def neutral(self) -> np.ndarray:
        """Pinocchio's neutral configuration clipped to the limits."""
        return np.clip(np.array(pin.neutral(self._model)), self.lower, self.upper)

    # ------------------------------------------------------------------ static queries
    def is_valid(self, q: object, clearance: float = 0.0) -> bool:
        """Static check: True when every pair is farther apart than ``max(clearance, MIN_MARGIN)`` [m].

        Exact in the sense of the module docstring (no setting that can miss a penetration).
        One C++ call (``pin.computeCollisions``) over all pairs, stopping at the first collision.
        """
        a = self.validate(q)
        self.require_checkable()
        checker = self._static(clearance)
        with self._data_lock:  # one cached checker per clearance, shared by the world's callers
            return checker(a)

    def _static(self, clearance: float) -> "StaticChecker":
        if not isinstance(clearance, (int, float)) or not math.isfinite(clearance) or clearance < 0:
            raise InvalidArgumentError(f"clearance must be a finite number >= 0 [m], got {clearance!r}")
        cache = self._build().setdefault("static", {})
        key = max(float(clearance), MIN_MARGIN)
        if key not in cache:
            cache[key] = StaticChecker(self, key)
        return cache[key]

    def distance(self, q: object) -> DistanceReport:
        """Exact minimum distance [m] over all pairs (coal's distance query, slow: tests and tools)."""
        a = self.validate(q)
        b = self._build()
        oMg = [coal.Transform3s(M) for M in self._placements_at(a)]
        geoms = self._collision_model.geometryObjects
        req = coal.DistanceRequest()
        res = coal.DistanceResult()
        best, best_pair = math.inf, None
        for i, j in b["pairs"]:
            res.clear()
            coal.distance(geoms[i].geometry, oMg[i], geoms[j].geometry, oMg[j], req, res)
            d = float(res.min_distance)
            if d < best:
                best, best_pair = d, (geoms[i].name, geoms[j].name)
        return DistanceReport(best, best_pair)

    def pair_distances(self, q: object) -> np.ndarray:
        """Exact distance [m] of every pair at ``q`` (order of :attr:`pairs`)."""
        a = self.validate(q)
        b = self._build()
        oMg = [coal.Transform3s(M) for M in self._placements_at(a)]
        geoms = self._collision_model.geometryObjects
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        out = np.empty(len(b["pairs"]))
        for k, (i, j) in enumerate(b["pairs"]):
            res.clear()
            coal.distance(geoms[i].geometry, oMg[i], geoms[j].geometry, oMg[j], req, res)
            out[k] = res.min_distance
        return out

    def placements(self, q: object, bodies: Sequence[int] | None = None) -> list[pin.SE3]:
        """World placement of every body at ``q`` (geometry-object order), or of the bodies
        whose geometry-object indices ``bodies`` lists (in that order)."""
        return self._placements_at(self.validate(q), bodies)

    def _placements_at(self, q: np.ndarray, bodies: Sequence[int] | None = None) -> list[pin.SE3]:
        """Copies of the bodies' world placements at a validated ``q`` (thread-safe)."""
        b = self._build()
        with self._data_lock:
            self._place_into(q, b["geom_data"])
            oMg = b["geom_data"].oMg
            if bodies is None:
                return [pin.SE3(M) for M in oMg]
            return [pin.SE3(oMg[int(i)]) for i in bodies]

    def _place_into(self, q: np.ndarray, geometry_data: pin.GeometryData) -> None:
        """Forward kinematics at ``q`` (not validated) and body placements into ``geometry_data``.

        The shared Data is used under the world's lock, so concurrent callers (one checker per
        thread) never see each other's kinematics; the result lives in the caller's own
        ``geometry_data``.
        """
        data = self._build()["data"]
        with self._data_lock:
            pin.forwardKinematics(self._model, data, q)
            pin.updateGeometryPlacements(self._model, data, self._collision_model, geometry_data)

    def _collide_all(self, q: np.ndarray, geometry_data: pin.GeometryData) -> bool:
        """``pin.computeCollisions`` at ``q`` over all pairs with ``geometry_data``'s requests,
        stopping at the first collision (kinematics under the world's lock, as _place_into)."""
        data = self._build()["data"]
        with self._data_lock:
            return pin.computeCollisions(self._model, data, self._collision_model, geometry_data, q, True)

    def hull(self, index: int) -> tuple[np.ndarray, float]:
        """Hull points and radius of body ``index`` in its parent *joint* frame (see geometry.hull_points)."""
        go = self._collision_model.geometryObjects[index]
        P, r = hull_points(go.geometry)
        M = go.placement
        return (np.asarray(M.rotation) @ P.T).T + np.asarray(M.translation), r

    # ------------------------------------------------------------------ internals
    def _touch(self) -> None:
        self._revision += 1
        self._built = None

    def _check_new_name(self, name: str) -> None:
        if not isinstance(name, str) or not name:
            raise InvalidArgumentError(f"body name must be a non-empty string, got {name!r}")
        if name in self._owner or any(go.name == name for go in self._collision_model.geometryObjects):
            raise InvalidArgumentError(f"a body named {name!r} already exists")

    def _append(self, model: pin.Model, collision: pin.GeometryModel, prefix: str, base: object,
                disabled_links: Iterable[tuple[str, str]],
                adjacent: set[frozenset[str]] | None = None) -> None:
        if not isinstance(prefix, str):
            raise InvalidArgumentError(f"prefix must be a string, got {prefix!r}")
        if any(r.prefix == prefix for r in self._robots):
            raise InvalidArgumentError(
                f"a robot with prefix {prefix!r} already exists; give each robot its own prefix "
                f"(existing: {[r.prefix for r in self._robots]})")
        check_joints(model)
        if adjacent is None:
            adjacent = adjacent_bodies(model, collision)
        model = pin.Model(model)
        collision = collision.copy()
        if prefix:
            for j in range(1, model.njoints):
                model.names[j] = prefix + model.names[j]
            for i in range(model.nframes):
                f = model.frames[i]
                if f.name != "universe":
                    f.name = prefix + f.name
                    model.frames[i] = f
            for go in collision.geometryObjects:
                go.name = prefix + go.name
        for go in collision.geometryObjects:
            self._check_new_name(go.name)
            check_geometry(go.geometry, go.name)
            try:
                check_placement(go.placement, f"body {go.name!r} placement")
            except UnsupportedModelError as exc:
                raise InvalidGeometryError(str(exc)) from None
            if not 0 <= int(go.parentJoint) < model.njoints:
                raise InvalidGeometryError(f"body {go.name!r}: parent joint {int(go.parentJoint)} is not a joint of "
                                           f"the model (0..{model.njoints - 1})")
            # The world's own copy (GeometryModel.copy shares the geometries with the caller's
            # model), with coal's local AABB computed: Pinocchio's URDF loader leaves it unset.
            go.geometry = clone_geometry(go.geometry)
        n_before = self._model.njoints
        merged, merged_geom = pin.appendModel(self._model, model, self._collision_model, collision, 0,
                                              as_placement(base))
        self._model, self._collision_model = merged, merged_geom
        joint_ids = list(range(n_before, self._model.njoints))
        # Base links of the new robot hang on the universe joint: remember them by name.
        for go in collision.geometryObjects:
            self._owner[go.name] = prefix
        for f in model.frames:
            if f.name != "universe":
                self._frame_owner[f.name] = prefix
        disabled = {frozenset((prefix + a, prefix + b)) for a, b in disabled_links}
        adjacent = {frozenset(prefix + n for n in p) for p in adjacent}
        self._robots.append(_Robot(prefix, joint_ids, disabled, adjacent))
        self._touch()

    def _build(self) -> dict:
        built = self._built
        if built is not None:
            return built
        with self._data_lock:  # two threads must not rebuild the pairs of one GeometryModel at once
            if self._built is None:
                self._built = self._build_now()
            return self._built

    def _build_now(self) -> dict:
        model, gm = self._model, self._collision_model
        bodies = []
        for idx, go in enumerate(gm.geometryObjects):
            bodies.append(Body(go.name, idx, int(go.parentJoint), model.frames[go.parentFrame].name,
                               self._owner.get(go.name), triangle_count(go.geometry), go.name in self._attached))
        pairs = []
        for i in range(len(bodies)):
            for j in range(i + 1, len(bodies)):
                if self._keep_pair(bodies[i], bodies[j]):
                    pairs.append((i, j))
        gm.removeAllCollisionPairs()
        for i, j in pairs:
            gm.addCollisionPair(pin.CollisionPair(i, j))
        data = model.createData()
        geom_data = self._new_geometry_data(MIN_MARGIN)
        lower = np.array(model.lowerPositionLimit, dtype=float)
        upper = np.array(model.upperPositionLimit, dtype=float)
        return {"bodies": tuple(bodies), "pairs": tuple(pairs), "data": data,
                "geom_data": geom_data, "lower": lower, "upper": upper,
                "lower_tol": lower - LIMIT_TOLERANCE, "upper_tol": upper + LIMIT_TOLERANCE}

    def _make_geometry_data(self, margin: float = MIN_MARGIN) -> pin.GeometryData:
        """A new GeometryData for the world's pairs (built first: a GeometryData made before the
        pairs exist has fewer requests than ``computeCollisions`` later iterates over)."""
        self._build()
        return self._new_geometry_data(margin)

    def _new_geometry_data(self, margin: float) -> pin.GeometryData:
        """GeometryData whose per-pair requests are safe for static checks through Pinocchio.

        Floor margin and no warm start: deterministic, and the margin turns GJK's "collision with
        0 < |v| < tol" into a collision (see the distance module). Pinocchio's own
        ``distance_upper_bound`` override only loosens lower bounds, which static checks ignore.
        """
        gd = pin.GeometryData(self._collision_model)
        for k in range(len(self._collision_model.collisionPairs)):
            # A fresh coal request instead of the one Pinocchio's constructor made: that one has
            # the deprecated cached-guess switch on, which overrides gjk_initial_guess, and turning
            # it off means assigning a deprecated attribute, which warns. (A catch_warnings block
            # around the assignment leaked the warning when checkers were built on several threads:
            # warning filters are process-wide.) The checker's settings (distance.make_request),
            # break distance 0: a static test needs no tight bound, only the collision flag.
            gd.collisionRequests[k] = make_request(margin, 0.0)
        return gd

    def shared_data(self) -> pin.Data:
        """The world's one Pinocchio ``Data``, shared by its Python checkers.

        A ``Data`` is large for long chains (≈ 280 MB for 180 joints: Pinocchio allocates
        nv³ tensors), hence one per world. Checkers use it only through the world's locked
        ``_place_into`` / ``_collide_all`` and keep placements in their own GeometryData, so
        several checkers (one per thread) can share a world. Code that uses this object directly
        must hold nothing across calls and is not protected against concurrent checkers.
        """
        return self._build()["data"]

    def static_checker(self, clearance: float = 0.0) -> "StaticChecker":
        """A fast unvalidated static checker with its own data (see :class:`StaticChecker`)."""
        if not isinstance(clearance, (int, float)) or not math.isfinite(clearance) or clearance < 0:
            raise InvalidArgumentError(f"clearance must be a finite number >= 0 [m], got {clearance!r}")
        return StaticChecker(self, clearance)

    def _keep_pair(self, a: Body, b: Body) -> bool:
        """The pair rule of the module docstring — the only place a pair is ever left out.

        1. Same joint: rigidly fixed to each other (or both static), they cannot move relative
           to each other, so their distance is the same at every configuration: it is decided
           once, by :meth:`static_overlaps` (a contact there refuses the world for checking).
        2. ``disable_pair``: the user's explicit choice.
        3. Exclusions that describe a robot's own links — adjacency before locking and the
           SRDF — apply only when *both* bodies are links of that robot: never to an attached
           body (a carried rod vs the forearm), an obstacle, or another robot's body.
        """
        if a.joint == b.joint:
            return False
        if frozenset((a.name, b.name)) in self._user_disabled:
            return False
        if a.owner is None or b.owner is None or a.owner != b.owner or a.attached or b.attached:
            return True
        robot = next(r for r in self._robots if r.prefix == a.owner)
        pair = frozenset((a.name, b.name))
        if pair in robot.adjacent_bodies:
            return False
        return frozenset((a.link, b.link)) not in robot.disabled_links

    def _describe(self) -> str:
        return (f"CollisionWorld(robots={self.robot_prefixes}, nq={self.nq}, bodies={len(self.bodies)}, "
                f"pairs={len(self.pairs)}, obstacle_triangles={self.obstacle_triangles})")

    __repr__ = _describe
