"""MoveIt's ``.scene`` text format: read into a world, written from one.

The grammar is the one of moveit_core's ``PlanningScene::loadGeometryFromStream`` and
geometric_shapes' ``constructShapeFromText`` (whitespace-separated tokens, read like a C++
``istream``; names are whole lines)::

    <scene name>                         # the first line, whole
    * <object id>                        # the rest of the line, trimmed
    <x y z>                              # object pose (newer format only: see below)
    <qx qy qz qw>
    <n>                                  # number of shapes
    <shape>                              # n times: a shape, its pose, its colour
    <x y z>
    <qx qy qz qw>
    <r g b a>
    <m>                                  # subframes (newer format only), m times:
    <subframe name> <x y z> <qx qy qz qw>
    ...                                  # more objects
    .                                    # the end

Shapes: ``box sx sy sz`` (full sides), ``sphere r``, ``cylinder r l`` and ``cone r l`` (along
local z, centred, a cone's tip at +l/2), ``mesh nv nt`` then ``nv`` vertices ``x y z`` and ``nt``
triangles ``i j k``, ``plane a b c d``. As MoveIt does, the format is told by the line after the
first ``*`` line: with a space it is an object pose (newer format, shape poses relative to it,
subframes after the shapes), without one a shape count (older format, shape poses in the world).

Into a world (:func:`add_to_world`): each shape becomes one obstacle named ``<prefix><object id>``
(``<object id>/<k>`` when the object has several shapes) at ``object pose · shape pose``. A
``plane`` (``a·x + b·y + c·z + d = 0``, two-sided and thin in MoveIt) becomes the half-space
``a·x + b·y + c·z + d ≤ 0`` (:meth:`~ompl_exact.CollisionWorld.add_halfspace`): a superset of the
plane, so every contact with the plane is one with the half-space (sound, conservative on the
negative side). Colours and subframes are read and kept, not used. Quaternions are normalised when
within ``1e-3`` of unit length (files print 6 significant digits), refused otherwise.

Errors: :class:`~scenes.errors.SceneFileError` naming the file and the line
(``cell.scene:12: box: expected 3 numbers > 0 ...``) for anything malformed, truncated or
non-finite; :class:`~ompl_exact.errors.ModelFileError` for a missing or unreadable file.

:func:`write_scene` writes a world's obstacles in the newer format with full float precision
(``repr``), so a world read back has the same geometry: boxes, spheres, cylinders, cones, meshes
(a point cloud as its voxel mesh), half-spaces as planes; other kinds raise a typed error.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from ompl_exact import CollisionWorld, mesh
from ompl_exact.errors import InvalidGeometryError, ModelFileError, OmplExactError

from .errors import SceneFileError

__all__ = ["SceneShape", "SceneObject", "MoveItScene", "read_scene", "parse_scene", "add_to_world", "write_scene",
           "dumps_scene", "obstacle_names", "MAX_MESH_ENTRIES"]

#: Largest vertex or triangle count of one mesh shape (a typo must not allocate gigabytes).
MAX_MESH_ENTRIES = 5_000_000

_SHAPE_ARITY = {"box": 3, "sphere": 1, "cylinder": 2, "cone": 2, "plane": 4}
_QUAT_TOLERANCE = 1e-3


@dataclass(frozen=True)
class SceneShape:
    """One shape of an object.

    Attributes:
        kind: ``box``, ``sphere``, ``cylinder``, ``cone``, ``mesh`` or ``plane``.
        params: the shape's numbers (box sides, radius, radius and length, plane a b c d) [m].
        pose: placement relative to the object (newer format) or the world (older).
        color: ``(r, g, b, a)``.
        vertices, triangles: a mesh's ``(n, 3)`` arrays (``None`` otherwise).
        line: line of the shape's type word (messages).
    """

    kind: str
    params: tuple[float, ...]
    pose: pin.SE3
    color: tuple[float, float, float, float]
    vertices: np.ndarray | None = None
    triangles: np.ndarray | None = None
    line: int = 0


@dataclass(frozen=True)
class SceneObject:
    """One ``* id`` block: its pose (identity in the older format), shapes and subframes."""

    id: str
    pose: pin.SE3
    shapes: tuple[SceneShape, ...]
    subframes: dict[str, pin.SE3] = field(default_factory=dict)
    line: int = 0


@dataclass(frozen=True)
class MoveItScene:
    """A parsed ``.scene`` file."""

    name: str
    objects: tuple[SceneObject, ...]
    new_format: bool
    source: str = "<string>"


# ---------------------------------------------------------------------- reading
class _Tokens:
    """Whitespace tokens with their line numbers, and whole-line reads where MoveIt uses getline."""

    def __init__(self, text: str, source: str):
        self.lines = text.splitlines()
        self.source = source
        self.row = 1      # 0-based index of the line being read (the name line is done)
        self.col = 0

    def error(self, line: int, message: str) -> SceneFileError:
        return SceneFileError(f"{self.source}:{line}: {message}")

    def _skip(self) -> None:
        while self.row < len(self.lines):
            text = self.lines[self.row]
            while self.col < len(text) and text[self.col].isspace():
                self.col += 1
            if self.col < len(text):
                return
            self.row += 1
            self.col = 0

    def next(self, what: str) -> tuple[str, int]:
        self._skip()
        if self.row >= len(self.lines):
            raise self.error(len(self.lines), f"file ends where {what} was expected (a scene ends with a '.' line)")
        text = self.lines[self.row]
        end = self.col
        while end < len(text) and not text[end].isspace():
            end += 1
        tok, line = text[self.col:end], self.row + 1
        self.col = end
        return tok, line

    def rest_of_line(self) -> str:
        text = self.lines[self.row] if self.row < len(self.lines) else ""
        out = text[self.col:]
        self.row += 1
        self.col = 0
        return out.strip()

    def number(self, what: str) -> tuple[float, int]:
        tok, line = self.next(what)
        try:
            x = float(tok)
        except ValueError:
            raise self.error(line, f"{what}: expected a number, got {tok!r}") from None
        if not math.isfinite(x):
            raise self.error(line, f"{what}: expected a finite number, got {tok!r}")
        return x, line

    def numbers(self, n: int, what: str) -> tuple[list[float], int]:
        out, first = [], 0
        for _ in range(n):
            x, line = self.number(what)
            first = first or line
            out.append(x)
        return out, first

    def count(self, what: str, limit: int) -> tuple[int, int]:
        tok, line = self.next(what)
        if not tok.isdigit() or int(tok) > limit:
            raise self.error(line, f"{what}: expected a whole number in [0, {limit}], got {tok!r}")
        return int(tok), line

    def pose(self, what: str) -> pin.SE3:
        t, _ = self.numbers(3, f"{what} translation (x y z)")
        q, line = self.numbers(4, f"{what} rotation (quaternion qx qy qz qw)")
        norm = math.sqrt(sum(x * x for x in q))
        if not abs(norm - 1.0) <= _QUAT_TOLERANCE:
            raise self.error(line, f"{what} rotation: quaternion {q} has norm {norm:.6g}; expected a unit "
                                   f"quaternion (within {_QUAT_TOLERANCE:g})")
        R = pin.Quaternion(q[3] / norm, q[0] / norm, q[1] / norm, q[2] / norm).toRotationMatrix()
        return pin.SE3(np.asarray(R), np.asarray(t, dtype=float))


def _shape(tok: _Tokens, what: str) -> SceneShape:
    kind, line = tok.next(f"{what} type")
    if kind == "mesh":
        nv, _ = tok.count(f"{what} (mesh) vertex count", MAX_MESH_ENTRIES)
        nt, _ = tok.count(f"{what} (mesh) triangle count", MAX_MESH_ENTRIES)
        if nv < 3 or nt < 1:
            raise tok.error(line, f"{what}: a mesh needs at least 3 vertices and 1 triangle, got {nv} and {nt}")
        V = np.array([tok.numbers(3, f"{what} (mesh) vertex {i}")[0] for i in range(nv)], dtype=float)
        F = np.empty((nt, 3), dtype=np.int64)
        for i in range(nt):
            for k in range(3):
                idx, iline = tok.count(f"{what} (mesh) triangle {i}", MAX_MESH_ENTRIES)
                if idx >= nv:
                    raise tok.error(iline, f"{what} (mesh) triangle {i}: vertex index {idx} out of range [0, {nv})")
                F[i, k] = idx
        params: tuple[float, ...] = ()
        vertices, triangles = V, F
    elif kind in _SHAPE_ARITY:
        values, _ = tok.numbers(_SHAPE_ARITY[kind], f"{what} ({kind})")
        if kind != "plane" and not all(x > 0 for x in values):
            raise tok.error(line, f"{what} ({kind}): sizes must be > 0 [m], got {values}")
        if kind == "plane" and not math.sqrt(sum(x * x for x in values[:3])) > 0:
            raise tok.error(line, f"{what} (plane): normal (a, b, c) must not be zero, got {values}")
        params, vertices, triangles = tuple(values), None, None
    else:
        raise tok.error(line, f"{what}: unknown shape type {kind!r}; valid: box, sphere, cylinder, cone, mesh, plane")
    pose = tok.pose(f"{what} pose")
    color, _ = tok.numbers(4, f"{what} colour (r g b a)")
    return SceneShape(kind, params, pose, tuple(color), vertices, triangles, line)


def parse_scene(text: str, source: str = "<string>") -> MoveItScene:
    """Parse ``.scene`` text (module docstring); ``source`` names it in errors."""
    if not isinstance(text, str):
        raise SceneFileError(f"{source}: expected text, got {type(text).__name__}")
    lines = text.splitlines()
    if not lines:
        raise SceneFileError(f"{source}:1: empty file; a scene starts with its name line")
    tok = _Tokens(text, source)
    # The format, told as MoveIt tells it: the line after the first '*' line.
    new_format = False
    for i in range(1, len(lines)):
        if lines[i].startswith("*"):
            following = lines[i + 1].strip() if i + 1 < len(lines) else ""
            new_format = " " in following
            break
    objects, ids = [], set()
    while True:
        marker, line = tok.next("'*' (an object) or '.' (the end)")
        if marker == ".":
            break
        if marker != "*":
            raise tok.error(line, f"unknown marker {marker!r}; expected '*' (an object) or '.' (the end)")
        oid = tok.rest_of_line()
        if not oid:
            raise tok.error(line, "object id missing after '*'")
        if oid in ids:
            raise tok.error(line, f"object id {oid!r} appears twice")
        ids.add(oid)
        what = f"object {oid!r}"
        pose = tok.pose(f"{what} pose") if new_format else pin.SE3.Identity()
        n, _ = tok.count(f"{what} shape count", 100_000)
        shapes = tuple(_shape(tok, f"{what} shape {k}") for k in range(n))
        subframes = {}
        if new_format:
            m, _ = tok.count(f"{what} subframe count", 100_000)
            for _k in range(m):
                sname, _ = tok.next(f"{what} subframe name")
                subframes[sname] = tok.pose(f"{what} subframe {sname!r} pose")
        objects.append(SceneObject(oid, pose, shapes, subframes, line))
    return MoveItScene(lines[0].strip(), tuple(objects), new_format, source)


def read_scene(path: str | os.PathLike) -> MoveItScene:
    """Read a ``.scene`` file.

    Raises:
        ModelFileError: the file is missing or unreadable; SceneFileError: malformed (file:line).
    """
    p = Path(path)
    if not p.is_file():
        raise ModelFileError("MoveIt scene file not found:", p)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelFileError("cannot read MoveIt scene file", p, str(exc)) from exc
    return parse_scene(text, str(p))


# ---------------------------------------------------------------------- into a world
def _geometry(s: SceneShape) -> coal.CollisionGeometry:
    if s.kind == "box":
        return coal.Box(*s.params)
    if s.kind == "sphere":
        return coal.Sphere(s.params[0])
    if s.kind == "cylinder":
        return coal.Cylinder(s.params[0], s.params[1])
    if s.kind == "cone":
        return coal.Cone(s.params[0], s.params[1])
    return mesh(s.vertices, s.triangles)


def obstacle_names(scene: MoveItScene, prefix: str = "") -> list[str]:
    """The obstacle name of every shape, in file order (module docstring)."""
    out = []
    for obj in scene.objects:
        for k in range(len(obj.shapes)):
            out.append(f"{prefix}{obj.id}" if len(obj.shapes) == 1 else f"{prefix}{obj.id}/{k}")
    return out


def add_to_world(world: CollisionWorld, scene: MoveItScene, prefix: str = "") -> list[str]:
    """Add every shape of ``scene`` to ``world`` as an obstacle; returns the names added.

    Raises:
        SceneFileError: a shape the world refuses (naming the file, line and the world's reason).
    """
    names = iter(obstacle_names(scene, prefix))
    added = []
    for obj in scene.objects:
        for s in obj.shapes:
            name = next(names)
            M = obj.pose * s.pose
            try:
                if s.kind == "plane":
                    a, b, c, d = s.params
                    norm = math.sqrt(a * a + b * b + c * c)
                    n_local = np.array([a, b, c]) / norm
                    n = np.asarray(M.rotation) @ n_local
                    world.add_halfspace(name, n, -d / norm + float(n @ np.asarray(M.translation)))
                else:
                    world.add_obstacle(name, _geometry(s), M)
            except OmplExactError as exc:
                raise SceneFileError(f"{scene.source}:{s.line}: object {obj.id!r}: {exc}") from exc
            added.append(name)
    return added


# ---------------------------------------------------------------------- writing
def _fmt(values) -> str:
    return " ".join(repr(float(x)) for x in values)


def _pose_lines(M: pin.SE3) -> list[str]:
    q = pin.Quaternion(np.asarray(M.rotation))
    q.normalize()
    return [_fmt(np.asarray(M.translation)), _fmt([q.x, q.y, q.z, q.w])]


def _shape_lines(world: CollisionWorld, name: str, g: coal.CollisionGeometry) -> list[str]:
    halfspaces = world.halfspaces
    if name in halfspaces:
        h = halfspaces[name]
        return ["plane", _fmt([*h.normal, -h.offset])]
    if isinstance(g, coal.Box):
        return ["box", _fmt(2.0 * np.asarray(g.halfSide))]
    if isinstance(g, coal.Sphere):
        return ["sphere", _fmt([g.radius])]
    if isinstance(g, (coal.Cylinder, coal.Cone)):
        return ["cylinder" if isinstance(g, coal.Cylinder) else "cone", _fmt([g.radius, 2.0 * g.halfLength])]
    if isinstance(g, coal.BVHModelBase):
        V = np.array(g.vertices(), dtype=float).reshape(-1, 3)
        F = [[g.tri_indices(i)[k] for k in range(3)] for i in range(g.num_tris)]
        return ["mesh", f"{len(V)} {len(F)}", *(_fmt(v) for v in V), *(" ".join(str(int(i)) for i in f) for f in F)]
    raise InvalidGeometryError(f"obstacle {name!r} is a {type(g).__name__}, which MoveIt's .scene format cannot "
                               "hold; valid: box, sphere, cylinder, cone, mesh, half-space (plane)")


def dumps_scene(world: CollisionWorld, name: str = "scene") -> str:
    """The world's obstacles as ``.scene`` text (newer format; one object per obstacle).

    Raises:
        InvalidGeometryError: an obstacle kind the format cannot hold (capsule, ellipsoid, ...).
    """
    lines = [name]
    for body in world.bodies:
        if body.owner is not None:
            continue
        go = world.collision_model.geometryObjects[body.index]
        h = world.halfspaces.get(body.name)
        lines.append(f"* {body.name}")
        lines += _pose_lines(pin.SE3.Identity() if h is not None else go.placement)
        lines.append("1")
        lines += _shape_lines(world, body.name, go.geometry)
        lines += _pose_lines(pin.SE3.Identity())
        lines += ["0 0 0 0", "0"]
    lines.append(".")
    return "\n".join(lines) + "\n"


def write_scene(path: str | os.PathLike, world: CollisionWorld, name: str = "scene") -> Path:
    """Write :func:`dumps_scene` to ``path``; returns the path."""
    p = Path(path)
    p.write_text(dumps_scene(world, name), encoding="utf-8")
    return p
