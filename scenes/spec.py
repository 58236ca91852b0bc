"""Scene specifications: the plain data a scene is built from, validated, and turned into a world.

A *spec* is a dict with the structure of a scene file (see :mod:`scenes.files` for the TOML
layout): ``robots``, ``linkages``, ``obstacles``, ``disable``, ``start``, ``goal`` or
``goal_region``, ``bounds`` and the metadata ``name``, ``description``, ``paper``. Built-in scenes
(:mod:`scenes.builtin`) are specs written in Python; scene files are specs written in TOML; both go
through :func:`build`, so a built-in scene exported to a file loads back identical by construction.

Every check raises :class:`~scenes.errors.SceneFileError` whose message starts with the source (file
path or built-in scene) and names the key (``obstacles[2].geometry.box``) and what was expected;
missing mesh/URDF/SRDF files raise :class:`~ompl_exact.ModelFileError` with the same context.

Procedural meshes (``{ builtin = "cage", ... }``) are built once per process and argument set
(:func:`builtin_mesh`, an LRU cache of the numpy mesh and of its coal BVH); later loads share the
same read-only coal geometry object.
"""

from __future__ import annotations

import copy
import functools
import inspect
import math
from collections.abc import Mapping
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from ompl_exact import CollisionWorld, linkage, load_mesh, mesh
from ompl_exact.distance import MIN_MARGIN, make_request
from ompl_exact.errors import ModelFileError, OmplExactError
from ompl_exact.geometry import as_placement
from ompl_exact.linkage import LINK_SHAPES
from ompl_exact.robots import robot_names

from . import meshes
from .errors import SceneFileError
from .scene import GoalRegionSpec, Scene

__all__ = [
    "FORMAT_VERSION",
    "BUILTIN_MESHES",
    "builtin_mesh",
    "builtin_bvh",
    "clear_cache",
    "build",
    "build_world",
    "parse_placement",
    "colliding_pair",
]

#: Version of the scene-file layout written by :func:`scenes.export` (key ``format``).
FORMAT_VERSION = 1

#: Procedural mesh builders usable as ``{ builtin = NAME, ... }`` (functions of :mod:`scenes.meshes`).
BUILTIN_MESHES = (
    "box", "cylinder", "torus", "revolve", "polyline_tube", "thin_rod", "cage", "torus_obstacle",
    "lattice", "lattice_stack", "welding_gun", "machine_tool", "workshop", "car_body",
)

# Upper limits on the integer arguments of the builders (tessellation, counts): a typo such as
# ``segments = 22000`` would otherwise build a billion triangles. Anything not listed: 4096.
_INT_LIMITS = {"segments": 256, "n_major": 2048, "n_minor": 256, "n_length": 1024, "n_section": 1024,
               "bend_segments": 256, "holes": 200}
_MAX_INT_ARG = 4096
_MAX_ARRAY = 1000            # entries of an array argument of a builder
_MAX_LINKS = 1000            # links over all linkages of a scene (pairs grow with the square)
_MAX_CAGE_WIRES = 20000
_MAX_ABS = 1e6               # |number| anywhere in a spec [m, rad]: beyond is a typo, and overflows
_MAX_ABS_BUILTIN = 1e4       # |float| argument of a procedural mesh builder [m]

_TOP_KEYS = ("format", "name", "description", "paper", "robots", "linkages", "obstacles", "disable",
             "start", "goal", "goal_region", "bounds")
_ROBOT_KEYS = ("robot", "urdf", "srdf", "package_dirs", "prefix", "base", "locked_joints", "tools")
_TOOL_KEYS = ("name", "link", "placement", "geometry")
_LINKAGE_KEYS = ("name", "links", "length", "radius", "axes", "limits", "shape", "sides", "base")
_OBSTACLE_KEYS = ("name", "geometry", "placement")
_MOVEIT_KEYS = ("moveit", "prefix")          # an obstacle set read from a MoveIt .scene file
_CLOUD_KEYS = ("points", "resolution")
_HALFSPACE_KEYS = ("halfspace", "extent")
#: Point-cloud generators usable as ``points = { builtin = NAME, ... }`` (functions of scenes.scan).
BUILTIN_CLOUDS = ("table_scan",)
_REGION_KEYS = ("below_z", "bodies", "seed", "spread")
_BOUNDS_KEYS = ("lower", "upper")
_SHAPES = ("box", "sphere", "cylinder", "capsule", "mesh", "builtin")
_PLACEMENT_KEYS = ("xyz", "rpy", "quat", "rotation", "matrix")


class _Ctx:
    """Where a spec came from (for messages) and where its relative paths point to."""

    def __init__(self, source: str, base_dir: Path | None):
        self.source = source
        self.base_dir = base_dir

    def error(self, key: str, expected: str, got: object = ...) -> SceneFileError:
        msg = f"{self.source}: {key}: expected {expected}"
        if got is not ...:
            msg += f", got {_short(got)}"
        return SceneFileError(msg)

    def fail(self, key: str, message: str) -> SceneFileError:
        return SceneFileError(f"{self.source}: {key}: {message}")

    def path(self, key: str, value: object, what: str) -> Path:
        if not isinstance(value, str) or not value:
            raise self.error(key, f"a {what} path (string)", value)
        try:
            p = Path(value).expanduser()
            if not p.is_absolute() and self.base_dir is not None:
                p = self.base_dir / p
            p = p.resolve()
            ok = p.is_file()
        except (OSError, ValueError, RuntimeError) as exc:
            raise ModelFileError(f"{self.source}: {key}: bad {what} path", value, str(exc)) from exc
        if not ok:
            raise ModelFileError(f"{self.source}: {key}: {what} file not found:", p)
        return p


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


# ---------------------------------------------------------------------- typed getters
def _table(ctx: _Ctx, value: object, key: str, allowed: tuple[str, ...]) -> dict:
    if not isinstance(value, Mapping):
        raise ctx.error(key, "a table", value)
    for k in value:
        if k not in allowed:
            raise ctx.fail(f"{key}.{k}" if key else str(k),
                           f"unknown key; valid keys here: {', '.join(allowed)}")
    return dict(value)


def _require(ctx: _Ctx, table: Mapping, key: str, where: str) -> object:
    if key not in table:
        raise ctx.fail(_join(where, key), "missing required key")
    return table[key]


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def _number(ctx: _Ctx, value: object, key: str, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ctx.error(key, "a number", value)
    x = float(value)
    if not math.isfinite(x) or abs(x) > _MAX_ABS:
        raise ctx.error(key, f"a finite number with |value| <= {_MAX_ABS:g}", value)
    if positive and not x > 0:
        raise ctx.error(key, "a number > 0", value)
    if nonneg and x < 0:
        raise ctx.error(key, "a number >= 0", value)
    return x


def _integer(ctx: _Ctx, value: object, key: str, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ctx.error(key, f"an integer in [{lo}, {hi}]", value)
    if not lo <= value <= hi:
        raise ctx.error(key, f"an integer in [{lo}, {hi}]", value)
    return int(value)


def _string(ctx: _Ctx, value: object, key: str, *, nonempty: bool = True) -> str:
    if not isinstance(value, str) or (nonempty and not value):
        raise ctx.error(key, "a non-empty string" if nonempty else "a string", value)
    return value


def _vector(ctx: _Ctx, value: object, key: str, n: int | None = None) -> np.ndarray:
    what = f"an array of {n} numbers" if n is not None else "an array of numbers"
    if not isinstance(value, (list, tuple)):
        raise ctx.error(key, what, value)
    if n is not None and len(value) != n:
        raise ctx.error(key, what, f"{len(value)} entries")
    out = np.empty(len(value))
    for i, v in enumerate(value):
        out[i] = _number(ctx, v, f"{key}[{i}]")
    return out


def _matrix(ctx: _Ctx, value: object, key: str, rows: int, cols: int) -> np.ndarray:
    what = f"a {rows}x{cols} array of numbers"
    if not isinstance(value, (list, tuple)) or len(value) != rows:
        raise ctx.error(key, what, value)
    return np.array([_vector(ctx, r, f"{key}[{i}]", cols) for i, r in enumerate(value)])


# ---------------------------------------------------------------------- placements
def parse_placement(ctx: _Ctx, value: object, key: str) -> pin.SE3:
    """A placement from a spec value.

    Forms: ``[x, y, z]`` (translation [m]); a table ``{ xyz = [..], rpy = [roll, pitch, yaw] }``
    (radians, ``R = Rz(yaw) Ry(pitch) Rx(roll)``), or with ``quat = [x, y, z, w]`` (unit) or
    ``rotation = [[3x3]]`` instead of ``rpy``; or ``{ matrix = [[4x4]] }``. Missing ``xyz`` is 0.
    """
    if value is None:
        return pin.SE3.Identity()
    if isinstance(value, (list, tuple)):
        t = _vector(ctx, value, key, 3)
        return pin.SE3(np.eye(3), t)
    p = _table(ctx, value, key, _PLACEMENT_KEYS)
    rot_keys = [k for k in ("rpy", "quat", "rotation", "matrix") if k in p]
    if len(rot_keys) > 1:
        raise ctx.fail(key, f"give at most one of rpy, quat, rotation, matrix (got {', '.join(rot_keys)})")
    try:
        if "matrix" in p:
            if "xyz" in p:
                raise ctx.fail(key, "matrix already holds the translation: drop xyz")
            M = _matrix(ctx, p["matrix"], f"{key}.matrix", 4, 4)
            return as_placement(M)
        t = _vector(ctx, p["xyz"], f"{key}.xyz", 3) if "xyz" in p else np.zeros(3)
        if "rpy" in p:
            r = _vector(ctx, p["rpy"], f"{key}.rpy", 3)
            R = pin.rpy.rpyToMatrix(float(r[0]), float(r[1]), float(r[2]))
        elif "quat" in p:
            qv = _vector(ctx, p["quat"], f"{key}.quat", 4)
            norm = float(np.linalg.norm(qv))
            if abs(norm - 1.0) > 1e-6:
                raise ctx.error(f"{key}.quat", "a unit quaternion [x, y, z, w]", p["quat"])
            R = pin.Quaternion(qv[3], qv[0], qv[1], qv[2]).normalized().toRotationMatrix()
        elif "rotation" in p:
            R = _matrix(ctx, p["rotation"], f"{key}.rotation", 3, 3)
        else:
            R = np.eye(3)
        return as_placement((np.asarray(R, dtype=float), t))
    except OmplExactError as exc:
        if isinstance(exc, SceneFileError):
            raise
        raise ctx.fail(key, f"bad placement: {exc}") from exc


# ---------------------------------------------------------------------- procedural meshes
def _freeze(value: object) -> object:
    """Hashable, canonical form of builder arguments (lists -> tuples, ints stay ints)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(_freeze(v) for v in value)
    if isinstance(value, Mapping):
        return tuple(sorted((k, _freeze(v)) for k, v in value.items()))
    if isinstance(value, np.generic):
        return value.item()
    return value


@functools.lru_cache(maxsize=64)
def _builtin_mesh_cached(name: str, args: tuple) -> meshes.Mesh:
    return getattr(meshes, name)(**dict(args))


@functools.lru_cache(maxsize=64)
def _builtin_bvh_cached(name: str, args: tuple) -> coal.BVHModelOBBRSS:
    m = _builtin_mesh_cached(name, args)
    return mesh(m.vertices, m.triangles)


def builtin_mesh(name: str, **args) -> meshes.Mesh:
    """The :mod:`scenes.meshes` mesh ``name(**args)``, built once per process (LRU cache)."""
    return _builtin_mesh_cached(name, _freeze(args))


def builtin_bvh(name: str, **args) -> coal.BVHModelOBBRSS:
    """The coal BVH of :func:`builtin_mesh` (cached; shared read-only between worlds)."""
    return _builtin_bvh_cached(name, _freeze(args))


def clear_cache() -> None:
    """Drop the cached procedural meshes (the next load rebuilds them)."""
    _builtin_mesh_cached.cache_clear()
    _builtin_bvh_cached.cache_clear()


def _check_builtin_args(ctx: _Ctx, name: str, args: dict, key: str) -> dict:
    func = getattr(meshes, name)
    params = inspect.signature(func).parameters
    out = {}
    for k, v in args.items():
        if k not in params:
            raise ctx.fail(f"{key}.{k}", f"unknown argument of builtin {name!r}; valid: {', '.join(params)}")
        out[k] = _check_builtin_value(ctx, v, f"{key}.{k}", _INT_LIMITS.get(k, _MAX_INT_ARG))
    if name == "cage":
        # Wire count of scenes.meshes.cage_wire_axes: posts, rings and roof wires.
        size = out.get("size", params["size"].default)
        spacing = out.get("spacing", params["spacing"].default)
        if isinstance(spacing, (int, float)) and not isinstance(spacing, bool) and not spacing > 0:
            raise ctx.fail(f"{key}.spacing", f"must be > 0 m, got {spacing!r}")
        try:
            n = np.maximum(1.0, np.round(np.asarray(size, dtype=float).reshape(3) / float(spacing)))
            wires = float(3 * (n[0] + n[1]) + 4 * n[2])
        except (TypeError, ValueError, ZeroDivisionError, OverflowError):
            wires = 0.0  # malformed: the builder reports it
        if not math.isfinite(wires) or wires > _MAX_CAGE_WIRES:
            raise ctx.fail(key, f"cage size / spacing gives too many wires (limit {_MAX_CAGE_WIRES})")
    return out


def _check_builtin_value(ctx: _Ctx, value: object, key: str, int_limit: int) -> object:
    # Types are checked by the builder itself; here only what could make it hang or explode.
    if isinstance(value, bool):
        return value
    if isinstance(value, int):
        if abs(value) > int_limit:
            raise ctx.error(key, f"an integer with |value| <= {int_limit}", value)
        return value
    if isinstance(value, float):
        if not math.isfinite(value) or abs(value) > _MAX_ABS_BUILTIN:
            raise ctx.error(key, f"a finite number with |value| <= {_MAX_ABS_BUILTIN:g}", value)
        return value
    if isinstance(value, (list, tuple)):
        if len(value) > _MAX_ARRAY:
            raise ctx.error(key, f"an array of at most {_MAX_ARRAY} entries", f"{len(value)} entries")
        return [_check_builtin_value(ctx, v, f"{key}[{i}]", int_limit) for i, v in enumerate(value)]
    if isinstance(value, str):
        return value
    raise ctx.error(key, "a number, string, boolean or array", value)


def _points(ctx: _Ctx, value: object, key: str) -> np.ndarray:
    """Points ``(n, 3)`` [m] from a file path (``.npy``, or text: one ``x y z`` per line, spaces or
    commas, ``#`` comments) or ``{ builtin = "table_scan", args... }`` (:mod:`scenes.scan`)."""
    if isinstance(value, Mapping):
        args = dict(value)
        name = args.pop("builtin", None)
        if name not in BUILTIN_CLOUDS:
            raise ctx.fail(f"{key}.builtin",
                           f"unknown point-cloud generator {name!r}; valid: {', '.join(BUILTIN_CLOUDS)}")
        from . import scan  # noqa: PLC0415 (only scenes with a simulated scan need it)

        params = inspect.signature(getattr(scan, name)).parameters
        for k, v in args.items():
            if k not in params:
                raise ctx.fail(f"{key}.{k}", f"unknown argument of {name!r}; valid: {', '.join(params)}")
            _check_builtin_value(ctx, v, f"{key}.{k}", _MAX_INT_ARG)
        try:
            return getattr(scan, name)(**args)
        except (ValueError, TypeError, ArithmeticError) as exc:
            raise ctx.fail(key, f"{name!r} rejected its arguments: {exc}") from exc
    path = ctx.path(key, value, "point cloud")
    try:
        if path.suffix.lower() == ".npy":
            P = np.load(path, allow_pickle=False)
        else:
            text = path.read_text(encoding="utf-8")
            rows = []
            for n, line in enumerate(text.splitlines(), 1):
                line = line.split("#", 1)[0].replace(",", " ").strip()
                if not line:
                    continue
                parts = line.split()
                if len(parts) != 3:
                    raise ctx.fail(key, f"{path}:{n}: expected 3 numbers (x y z), got {len(parts)}")
                try:
                    rows.append([float(x) for x in parts])
                except ValueError:
                    raise ctx.fail(key, f"{path}:{n}: expected numbers, got {line!r}") from None
            P = np.array(rows, dtype=float).reshape(-1, 3)
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        if isinstance(exc, SceneFileError):
            raise
        raise ModelFileError(f"{ctx.source}: {key}: cannot read point cloud", path, str(exc)) from exc
    return P


def _add_special_obstacle(ctx: _Ctx, world: CollisionWorld, name: str, g: Mapping, key: str,
                          placement: pin.SE3) -> dict:
    """``{ points = ..., resolution = h }`` or ``{ halfspace = [nx, ny, nz, d], extent = E }``
    (the half-space's plane moved by the placement); returns the spec to export."""
    if "points" in g:
        t = _table(ctx, g, key, _CLOUD_KEYS)
        h = _number(ctx, _require(ctx, t, "resolution", key), f"{key}.resolution", positive=True)
        P = _points(ctx, t["points"], f"{key}.points")
        out = dict(t)
        if isinstance(t["points"], str):
            out["points"] = str(ctx.path(f"{key}.points", t["points"], "point cloud"))
        try:
            world.add_point_cloud(name, P, h, placement)
        except OmplExactError as exc:
            raise ctx.fail(key, str(exc)) from exc
        return out
    t = _table(ctx, g, key, _HALFSPACE_KEYS)
    v = _vector(ctx, t["halfspace"], f"{key}.halfspace", 4)
    extent = _number(ctx, t["extent"], f"{key}.extent", positive=True) if "extent" in t else None
    try:
        n = np.asarray(placement.rotation) @ v[:3]
        norm = float(np.linalg.norm(n))
        if not norm > 0:
            raise ctx.error(f"{key}.halfspace", "[nx, ny, nz, d] with a non-zero normal", t["halfspace"])
        d = float(v[3]) / norm + float((n / norm) @ np.asarray(placement.translation))
        kw = {} if extent is None else {"extent": extent}
        world.add_halfspace(name, n / norm, d, **kw)
    except SceneFileError:
        raise
    except OmplExactError as exc:
        raise ctx.fail(key, str(exc)) from exc
    return dict(t)


def _geometry(ctx: _Ctx, value: object, key: str) -> tuple[coal.CollisionGeometry, dict]:
    """A coal geometry from ``{ box = [..] }``, ``{ sphere = r }``, ``{ cylinder = [r, l] }``,
    ``{ capsule = [r, l] }``, ``{ mesh = "file", scale = s }``, ``{ builtin = "name", args... }``.

    Returns the geometry and the spec (with mesh paths resolved to absolute paths).
    """
    if not isinstance(value, Mapping):
        raise ctx.error(key, "a geometry table such as { box = [0.1, 0.2, 0.3] }", value)
    g = dict(value)
    kinds = [k for k in _SHAPES if k in g]
    if len(kinds) != 1:
        found = f"{', '.join(kinds)}" if kinds else f"keys {', '.join(map(str, g)) or '(none)'}"
        raise ctx.fail(key, f"expected exactly one shape key among {', '.join(_SHAPES)}; got {found}")
    kind = kinds[0]
    if kind != "builtin":
        extra = [k for k in g if k != kind and not (kind == "mesh" and k == "scale")]
        if extra:
            raise ctx.fail(f"{key}.{extra[0]}", f"unknown key for a {kind}" +
                           ("; valid: mesh, scale" if kind == "mesh" else f"; valid: {kind}"))
    k = f"{key}.{kind}"
    if kind == "box":
        s = _vector(ctx, g["box"], k, 3)
        if np.any(s <= 0):
            raise ctx.error(k, "3 full side lengths > 0 [m]", g["box"])
        return coal.Box(*map(float, s)), g
    if kind == "sphere":
        return coal.Sphere(_number(ctx, g["sphere"], k, positive=True)), g
    if kind in ("cylinder", "capsule"):
        r, length = _vector(ctx, g[kind], k, 2)
        if r <= 0 or length <= 0:
            raise ctx.error(k, "[radius, length] with both > 0 [m]", g[kind])
        cls = coal.Cylinder if kind == "cylinder" else coal.Capsule
        return cls(float(r), float(length)), g
    if kind == "mesh":
        path = ctx.path(k, g["mesh"], "mesh")
        scale = g.get("scale", 1.0)
        if isinstance(scale, (list, tuple)):
            sv = _vector(ctx, scale, f"{key}.scale", 3)
            if np.any(sv <= 0):
                raise ctx.error(f"{key}.scale", "scale factors > 0", scale)
            s_arg = sv
        else:
            s_arg = _number(ctx, scale, f"{key}.scale", positive=True)
        try:
            geom = load_mesh(path, s_arg)
        except ModelFileError as exc:
            raise ModelFileError(f"{ctx.source}: {k}: cannot load mesh", path, str(exc)) from exc
        out = dict(g)
        out["mesh"] = str(path)
        return geom, out
    name = g["builtin"]
    if not isinstance(name, str) or name not in BUILTIN_MESHES:
        raise ctx.fail(k, f"unknown builtin mesh {name!r}; valid: {', '.join(BUILTIN_MESHES)}")
    args = _check_builtin_args(ctx, name, {a: v for a, v in g.items() if a != "builtin"}, key)
    try:
        geom = builtin_bvh(name, **args)
    except (ValueError, TypeError, IndexError, ArithmeticError, OmplExactError) as exc:
        raise ctx.fail(key, f"builtin mesh {name!r} rejected its arguments: {exc}") from exc
    return geom, g


# ---------------------------------------------------------------------- world assembly
def _linkage_models(ctx: _Ctx, items: object) -> tuple[pin.Model, pin.GeometryModel, list[dict]] | None:
    if items is None:
        return None
    if not isinstance(items, list) or not items:
        raise ctx.error("linkages", "a non-empty array of tables ([[linkages]])", items)
    model = geom = None
    specs = []
    names = set()
    total = 0
    for i, item in enumerate(items):
        key = f"linkages[{i}]"
        t = _table(ctx, item, key, _LINKAGE_KEYS)
        name = _string(ctx, _require(ctx, t, "name", key), f"{key}.name")
        if name in names:
            raise ctx.fail(f"{key}.name", f"duplicate linkage name {name!r}")
        names.add(name)
        n = _integer(ctx, _require(ctx, t, "links", key), f"{key}.links", 1, _MAX_LINKS)
        total += n
        if total > _MAX_LINKS:
            raise ctx.fail(f"{key}.links", f"more than {_MAX_LINKS} links over all linkages")
        kw = {}
        if "length" in t:
            kw["length"] = _number(ctx, t["length"], f"{key}.length", positive=True)
        if "radius" in t:
            kw["radius"] = _number(ctx, t["radius"], f"{key}.radius", positive=True)
        if "axes" in t:
            axes = _string(ctx, t["axes"], f"{key}.axes")
            if any(a not in "xyz" for a in axes) or len(axes) > _MAX_LINKS:
                raise ctx.error(f"{key}.axes", "a string of the letters x, y, z (e.g. \"zy\")", axes)
            kw["axes"] = axes
        if "limits" in t:
            lo, hi = _vector(ctx, t["limits"], f"{key}.limits", 2)
            if not lo < hi:
                raise ctx.error(f"{key}.limits", "[lower, upper] with lower < upper [rad]", t["limits"])
            kw["limits"] = (float(lo), float(hi))
        if "shape" in t:
            shape = _string(ctx, t["shape"], f"{key}.shape")
            if shape not in LINK_SHAPES:
                raise ctx.fail(f"{key}.shape", f"unknown link shape {shape!r}; valid: {', '.join(LINK_SHAPES)}")
            kw["shape"] = shape
        if "sides" in t:
            kw["sides"] = _integer(ctx, t["sides"], f"{key}.sides", 3, 64)
        base = parse_placement(ctx, t.get("base"), f"{key}.base")
        try:
            m, g = linkage(n, base=base, name=name, **kw)
        except OmplExactError as exc:
            raise ctx.fail(key, str(exc)) from exc
        if model is None:
            model, geom = m, g
        else:
            model, geom = pin.appendModel(model, m, geom, g, 0, pin.SE3.Identity())
        specs.append(t)
    return model, geom, specs


def _add_robot(ctx: _Ctx, world: CollisionWorld | None, item: object, i: int,
               prefixes: set[str]) -> tuple[CollisionWorld, dict]:
    key = f"robots[{i}]"
    t = _table(ctx, item, key, _ROBOT_KEYS)
    out = dict(t)
    prefix = _string(ctx, t.get("prefix", ""), f"{key}.prefix", nonempty=False)
    if prefix in prefixes:
        raise ctx.fail(f"{key}.prefix", f"prefix {prefix!r} is already used (linkages use the prefix \"\"); "
                                          "give every robot its own prefix, e.g. \"r1/\"")
    prefixes.add(prefix)
    base = parse_placement(ctx, t.get("base"), f"{key}.base")
    locked = None
    if "locked_joints" in t:
        lj = t["locked_joints"]
        if not isinstance(lj, Mapping):
            raise ctx.error(f"{key}.locked_joints", "a table { joint_name = value }", lj)
        locked = {str(n): _number(ctx, v, f"{key}.locked_joints.{n}") for n, v in lj.items()}
    world = world if world is not None else CollisionWorld()
    if ("robot" in t) == ("urdf" in t):
        raise ctx.fail(key, "give exactly one of robot (an example-robot-data name: "
                            f"{', '.join(robot_names())}) or urdf (a URDF file path)")
    try:
        if "robot" in t:
            for k in ("srdf", "package_dirs"):
                if k in t:
                    raise ctx.fail(f"{key}.{k}", "only valid with urdf")
            name = _string(ctx, t["robot"], f"{key}.robot")
            if name not in robot_names():
                raise ctx.fail(f"{key}.robot", f"unknown robot {name!r}; valid: {', '.join(robot_names())}")
            world.add_robot(name, prefix=prefix, base=base, locked_joints=locked)
        else:
            urdf = ctx.path(f"{key}.urdf", t["urdf"], "URDF")
            out["urdf"] = str(urdf)
            srdf = None
            if "srdf" in t:
                srdf = ctx.path(f"{key}.srdf", t["srdf"], "SRDF")
                out["srdf"] = str(srdf)
            dirs = None
            if "package_dirs" in t:
                pd = t["package_dirs"]
                if not isinstance(pd, list) or not all(isinstance(d, str) and d for d in pd):
                    raise ctx.error(f"{key}.package_dirs", "an array of directory paths", pd)
                dirs = [str((ctx.base_dir / d).resolve()) if ctx.base_dir and not Path(d).is_absolute() else d
                        for d in pd]
                out["package_dirs"] = dirs
            world.add_urdf(urdf, srdf, dirs, prefix=prefix, base=base, locked_joints=locked)
    except ModelFileError as exc:
        raise ModelFileError(f"{ctx.source}: {key}: cannot load robot", getattr(exc, "path", ""), str(exc)) from exc
    except SceneFileError:
        raise
    except OmplExactError as exc:
        raise ctx.fail(key, str(exc)) from exc
    tools = t.get("tools")
    if tools is not None:
        if not isinstance(tools, list):
            raise ctx.error(f"{key}.tools", "an array of tables ([[robots.tools]])", tools)
        out_tools = []
        for j, tool in enumerate(tools):
            tk = f"{key}.tools[{j}]"
            tt = _table(ctx, tool, tk, _TOOL_KEYS)
            name = _string(ctx, _require(ctx, tt, "name", tk), f"{tk}.name")
            link = _string(ctx, _require(ctx, tt, "link", tk), f"{tk}.link")
            geom, gspec = _geometry(ctx, _require(ctx, tt, "geometry", tk), f"{tk}.geometry")
            placement = parse_placement(ctx, tt.get("placement"), f"{tk}.placement")
            try:
                world.attach(prefix + name, geom, prefix + link, placement)
            except OmplExactError as exc:
                raise ctx.fail(tk, f"cannot attach (link names are given without the robot prefix): {exc}") from exc
            out_tools.append({**tt, "geometry": gspec})
        out["tools"] = out_tools
    return world, out


def _add_moveit(ctx: _Ctx, world: CollisionWorld, item: Mapping, key: str) -> dict:
    """``{ moveit = "cell.scene", prefix = "" }``: every shape of a MoveIt .scene file as an
    obstacle (:mod:`scenes.moveit`); returns the entry with the path made absolute."""
    from . import moveit  # noqa: PLC0415

    t = _table(ctx, item, key, _MOVEIT_KEYS)
    prefix = _string(ctx, t.get("prefix", ""), f"{key}.prefix", nonempty=False)
    path = ctx.path(f"{key}.moveit", t["moveit"], "MoveIt scene")
    moveit.add_to_world(world, moveit.read_scene(path), prefix)
    return {**t, "moveit": str(path)}


def colliding_pair(world: CollisionWorld, q: np.ndarray) -> tuple[str, str] | None:
    """The first pair closer than the static floor margin at ``q`` (``None`` when ``q`` is free)."""
    placements = world.placements(q)
    geoms = world.collision_model.geometryObjects
    req = make_request(MIN_MARGIN)
    res = coal.CollisionResult()
    for i, j in world.pair_indices:
        res.clear()
        coal.collide(geoms[i].geometry, coal.Transform3s(placements[i]), geoms[j].geometry,
                     coal.Transform3s(placements[j]), req, res)
        if res.isCollision():
            return geoms[i].name, geoms[j].name
    return None


def _configuration(ctx: _Ctx, world: CollisionWorld, value: object, key: str,
                   lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    q = _vector(ctx, value, key, world.nq)
    bad = np.nonzero((q < lower - 1e-9) | (q > upper + 1e-9))[0]
    if bad.size:
        i = int(bad[0])
        raise ctx.fail(f"{key}[{i}]", f"{q[i]:.6g} is outside the bounds [{lower[i]:.6g}, {upper[i]:.6g}] "
                                       f"of joint {world.joint_names[i]}")
    if not world.is_valid(q):
        pair = colliding_pair(world, q)
        what = f"bodies {pair[0]} and {pair[1]} touch or penetrate" if pair else "in collision"
        raise ctx.fail(key, f"expected a collision-free configuration; {what}")
    return q


def _build_world(ctx: _Ctx, top: dict, out: dict):
    """World and bounds of a validated top-level table; fills ``out``."""
    if "format" in top:
        fmt = _integer(ctx, top["format"], "format", 1, 1_000_000)
        if fmt > FORMAT_VERSION:
            raise ctx.fail("format", f"file format {fmt} is newer than this reader ({FORMAT_VERSION})")
        out["format"] = fmt
    name = _string(ctx, top.get("name", Path(ctx.source).stem or "scene"), "name")
    description = _string(ctx, top.get("description", ""), "description", nonempty=False)
    paper = _string(ctx, top.get("paper", ""), "paper", nonempty=False)
    out.update(name=name, description=description, paper=paper)

    world = None
    prefixes: set[str] = set()
    links = _linkage_models(ctx, top.get("linkages"))
    if links is not None:
        model, geom, lspecs = links
        try:
            world = CollisionWorld.from_model(model, geom)
        except OmplExactError as exc:
            raise ctx.fail("linkages", str(exc)) from exc
        prefixes.add("")
        out["linkages"] = lspecs
    robots = top.get("robots")
    if robots is not None:
        if not isinstance(robots, list) or not robots:
            raise ctx.error("robots", "a non-empty array of tables ([[robots]])", robots)
        out["robots"] = []
        for i, r in enumerate(robots):
            world, rspec = _add_robot(ctx, world, r, i, prefixes)
            out["robots"].append(rspec)
    if world is None:
        raise ctx.fail("robots", "a scene needs at least one [[robots]] or [[linkages]] entry")
    obstacles = top.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise ctx.error("obstacles", "an array of tables ([[obstacles]])", obstacles)
    out_obs = []
    for i, item in enumerate(obstacles):
        key = f"obstacles[{i}]"
        if isinstance(item, Mapping) and "moveit" in item:
            out_obs.append(_add_moveit(ctx, world, item, key))
            continue
        t = _table(ctx, item, key, _OBSTACLE_KEYS)
        oname = _string(ctx, _require(ctx, t, "name", key), f"{key}.name")
        g = _require(ctx, t, "geometry", key)
        placement = parse_placement(ctx, t.get("placement"), f"{key}.placement")
        if isinstance(g, Mapping) and ("points" in g or "halfspace" in g):
            out_obs.append({**t, "geometry": _add_special_obstacle(ctx, world, oname, g, f"{key}.geometry",
                                                                   placement)})
            continue
        geom, gspec = _geometry(ctx, g, f"{key}.geometry")
        try:
            world.add_obstacle(oname, geom, placement)
        except OmplExactError as exc:
            raise ctx.fail(key, str(exc)) from exc
        out_obs.append({**t, "geometry": gspec})
    if "obstacles" in top:
        out["obstacles"] = out_obs
    if "disable" in top:
        dis = top["disable"]
        if not isinstance(dis, list):
            raise ctx.error("disable", "an array of [body_a, body_b] pairs", dis)
        for i, pair in enumerate(dis):
            if (not isinstance(pair, list) or len(pair) != 2
                    or not all(isinstance(b, str) for b in pair)):
                raise ctx.error(f"disable[{i}]", "a pair of body names [\"a\", \"b\"]", pair)
            try:
                world.disable_pair(pair[0], pair[1])
            except OmplExactError as exc:
                raise ctx.fail(f"disable[{i}]", str(exc)) from exc
        out["disable"] = [list(p) for p in dis]

    wl, wu = world.lower, world.upper
    lower, upper = wl.copy(), wu.copy()
    if "bounds" in top:
        b = _table(ctx, top["bounds"], "bounds", _BOUNDS_KEYS)
        if "lower" in b:
            lower = _vector(ctx, b["lower"], "bounds.lower", world.nq)
        if "upper" in b:
            upper = _vector(ctx, b["upper"], "bounds.upper", world.nq)
        for i in range(world.nq):
            if not (wl[i] - 1e-9 <= lower[i] < upper[i] <= wu[i] + 1e-9):
                raise ctx.fail(f"bounds (joint {i}, {world.joint_names[i]})",
                               f"expected joint-limit {wl[i]:.6g} <= lower < upper <= {wu[i]:.6g}, "
                               f"got [{lower[i]:.6g}, {upper[i]:.6g}]")
        lower, upper = np.maximum(lower, wl), np.minimum(upper, wu)
        out["bounds"] = b
    try:  # a robot's base cut by an obstacle collides everywhere: the file is wrong, say where
        world.require_checkable()
    except OmplExactError as exc:
        raise ctx.fail("obstacles / disable", str(exc)) from exc
    return world, lower, upper


def build_world(spec: Mapping, source: str, base_dir: Path | None = None):
    """The world and planning bounds of ``spec`` without checking its start and goal.

    Returns ``(world, lower, upper)``; for tools that search configurations in a scene.
    """
    ctx = _Ctx(source, base_dir)
    top = _table(ctx, spec, "", _TOP_KEYS)
    return _build_world(ctx, top, {})


def build(spec: Mapping, source: str, base_dir: Path | None = None):
    """Validate ``spec`` and build the :class:`~scenes.Scene` it describes.

    Args:
        spec: the scene data (a parsed scene file or a built-in scene's spec).
        source: how to name the spec in error messages (file path or "built-in scene 'cage'").
        base_dir: directory relative mesh/URDF paths are resolved against (the file's folder).

    Returns:
        The :class:`~scenes.scene.Scene`; its ``spec`` holds the validated spec with file paths
        made absolute (what :func:`scenes.export` writes).
    """
    ctx = _Ctx(source, base_dir)
    top = _table(ctx, spec, "", _TOP_KEYS)
    out: dict = {}
    world, lower, upper = _build_world(ctx, top, out)
    start = _configuration(ctx, world, _require(ctx, top, "start", ""), "start", lower, upper)
    out["start"] = top["start"]
    goal = region = None
    if ("goal" in top) == ("goal_region" in top):
        raise ctx.fail("goal", "give exactly one of goal (a configuration) or [goal_region]")
    if "goal" in top:
        goal = _configuration(ctx, world, top["goal"], "goal", lower, upper)
        out["goal"] = top["goal"]
    else:
        r = _table(ctx, top["goal_region"], "goal_region", _REGION_KEYS)
        z = _number(ctx, _require(ctx, r, "below_z", "goal_region"), "goal_region.below_z")
        moving = [b.name for b in world.bodies if not b.is_static]
        if "bodies" in r:
            bl = r["bodies"]
            if not isinstance(bl, list) or not bl or not all(isinstance(x, str) for x in bl):
                raise ctx.error("goal_region.bodies", "a non-empty array of body names", bl)
            for x in bl:
                if x not in moving:
                    raise ctx.fail("goal_region.bodies", f"{x!r} is not a moving body; valid: {', '.join(moving)}")
            bodies = tuple(bl)
        else:
            bodies = tuple(moving)
        spread = _number(ctx, r.get("spread", 0.3), "goal_region.spread", nonneg=True)
        seed = _configuration(ctx, world, _require(ctx, r, "seed", "goal_region"), "goal_region.seed",
                              lower, upper)
        region = GoalRegionSpec(below_z=z, bodies=bodies, seed=seed, spread=spread)
        if not region.contains(world, seed):
            raise ctx.fail("goal_region.seed", f"expected a configuration inside the region (every body "
                                               f"below z = {z}); it is {region.distance(world, seed):.4g} m above")
        out["goal_region"] = r
    return Scene(name=out["name"], description=out["description"], paper=out["paper"], world=world,
                 start=start, goal=goal,
                 goal_region=region, lower=lower, upper=upper, spec=copy.deepcopy(out))
