"""Scene files (TOML): reading with :mod:`tomllib`, writing with a small writer of our own.

Layout (every key is optional unless marked *required*; lengths in metres, angles in radians)::

    format = 1                      # layout version
    name = "my-cell"                # default: the file name without extension
    description = "UR5 next to a post"
    paper = ""
    start = [0.0, -1.2, 1.4, 0.0, 0.0, 0.0]     # required, one value per joint
    goal = [1.5, -1.2, 1.4, 0.0, 0.0, 0.0]      # a goal configuration, or a [goal_region]
    disable = [["post", "base_link_0"]]          # body pairs never checked

    [bounds]                        # planning bounds inside the joint limits (default: limits)
    lower = [...]
    upper = [...]

    [goal_region]                   # instead of goal: every body below a plane
    below_z = -0.005                # required
    seed = [...]                    # required: a collision-free configuration inside the region
    spread = 0.4                    # goal sampler: seed +- spread per joint
    bodies = ["a/link1", ...]       # default: every moving body

    [[robots]]                      # one table per robot
    robot = "ur5"                   # example-robot-data name (ur3, ur5, ur10, panda), or:
    # urdf = "arm.urdf"  srdf = "arm.srdf"  package_dirs = ["."]   (paths relative to this file)
    prefix = "r1/"                  # prepended to the robot's joint, link and body names
    base = { xyz = [0, 0, 0], rpy = [0, 0, 0] }
    locked_joints = { finger_joint = 0.0 }

    [[robots.tools]]                # rigid bodies attached to a link of the robot above
    name = "gun"                    # body name (the robot prefix is prepended)
    link = "tool0"                  # link (frame) name without the prefix
    placement = { xyz = [0, 0, 0] }
    geometry = { builtin = "welding_gun", torch_length = 0.3 }

    [[linkages]]                    # skinny revolute chains (ompl_exact.linkage), all in one model
    name = "a/link"                 # joints a/link_joint1.., bodies a/link1..
    links = 20                      # required
    length = 0.07
    radius = 0.005
    axes = "zy"
    limits = [-3.14159, 3.14159]
    shape = "prism"                 # prism | convex | capsule | box
    sides = 5
    base = { xyz = [0, 0, -0.2], rpy = [0, -1.5707963, 0] }

    [[obstacles]]
    name = "post"                   # required, unique
    geometry = { box = [0.1, 0.1, 1.0] }         # required
    placement = [0.6, 0.0, 0.5]

Geometry: ``{ box = [sx, sy, sz] }`` (full sides), ``{ sphere = r }``, ``{ cylinder = [r, length] }``
and ``{ capsule = [r, length] }`` (along local z, centred), ``{ mesh = "part.stl", scale = 0.001 }``
(any format assimp reads; ``scale`` a number or 3 numbers; a DAE file's unit is applied),
``{ builtin = "cage", wire_radius = 0.003, ... }`` (a procedural mesh of :mod:`scenes.meshes` with
its keyword arguments). Obstacles only: ``{ points = "scan.xyz", resolution = 0.01 }`` (a point
cloud, :meth:`~ompl_exact.CollisionWorld.add_point_cloud`; points from a ``.npy`` file, a text
file of ``x y z`` lines, or ``{ builtin = "table_scan", seed = 0 }`` of :mod:`scenes.scan`, in the
placement's frame) and ``{ halfspace = [nx, ny, nz, d], extent = 10.0 }`` (``n·x ≤ d`` in the
placement's frame, :meth:`~ompl_exact.CollisionWorld.add_halfspace`). An ``[[obstacles]]`` entry
``moveit = "cell.scene"`` (with an optional ``prefix``) adds every shape of a MoveIt ``.scene``
file instead (:mod:`scenes.moveit`).

Placement: ``[x, y, z]``, or ``{ xyz = [..], rpy = [r, p, y] }`` (``R = Rz(y) Ry(p) Rx(r)``), or
``quat = [x, y, z, w]`` / ``rotation = [[3x3]]`` instead of ``rpy``, or ``{ matrix = [[4x4]] }``.

Linkages are built first (configuration coordinates first, robot prefix ""), then robots in file
order, so every robot of a file with linkages needs a non-empty prefix.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ompl_exact.errors import ModelFileError

from .errors import SceneFileError
from .spec import FORMAT_VERSION, build

__all__ = ["load_file", "export", "dumps", "loads_spec"]

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_MAX_FILE_BYTES = 64 * 2**20


def loads_spec(text: str | bytes, source: str) -> dict:
    """Parse TOML text into a spec dict; syntax errors name ``source`` and the line."""
    try:
        if isinstance(text, bytes):
            text = text.decode("utf-8")
        return tomllib.loads(text)
    except UnicodeDecodeError as exc:
        raise SceneFileError(f"{source}: not UTF-8 text (byte {exc.start}): a scene file must be TOML") from exc
    except tomllib.TOMLDecodeError as exc:
        raise SceneFileError(f"{source}: TOML syntax error: {exc}") from exc
    except RecursionError as exc:
        raise SceneFileError(f"{source}: TOML nesting too deep") from exc


def load_file(path: str | os.PathLike):
    """Load a scene file (TOML, see the module docstring) into a :class:`~scenes.Scene`.

    Raises:
        SceneFileError: syntax errors, missing keys, wrong types, unknown names, bad placements,
            start or goal in collision; the message names the file, the key and what was expected.
        ModelFileError: the file, a mesh, URDF or SRDF it references does not exist.
    """
    p = Path(path)
    if p.is_dir():
        raise SceneFileError(f"{p}: is a directory, expected a TOML scene file")
    if not p.is_file():
        raise ModelFileError("scene file not found:", p)
    size = p.stat().st_size
    if size > _MAX_FILE_BYTES:
        raise SceneFileError(f"{p}: file too large for a scene file ({size} bytes)")
    data = loads_spec(p.read_bytes(), str(p))
    return build(data, str(p), p.resolve().parent)


def export(scene, path: str | os.PathLike) -> Path:
    """Write ``scene`` as a TOML scene file that :func:`load_file` reads back identical.

    Mesh, URDF and SRDF paths are written absolute. Returns the path written.
    """
    spec = dict(scene.spec)
    spec["format"] = FORMAT_VERSION
    p = Path(path)
    p.write_text(dumps(spec, header=f"ompl-exact scene file: {scene.name}" +
                       (f" ({scene.paper})" if scene.paper else "")), encoding="utf-8")
    return p


# ---------------------------------------------------------------------- writer
_ORDER = ("format", "name", "description", "paper", "start", "goal", "disable", "bounds", "goal_region",
          "robots", "linkages", "obstacles")


def dumps(doc: Mapping, header: str | None = None) -> str:
    """TOML text for ``doc`` (strings, booleans, ints, floats, arrays, tables, arrays of tables).

    Floats are written with ``repr`` (shortest text that reads back to the same float), so
    ``tomllib.loads(dumps(d)) == d`` for every document made of those types. Top-level tables
    become ``[section]``s and arrays of tables ``[[section]]``s (nested arrays of tables, e.g.
    ``[[robots.tools]]``, follow their parent); other tables are written inline.
    """
    lines: list[str] = []
    if header:
        lines += [f"# {line}" for line in header.splitlines()]
    keys = sorted(doc, key=lambda k: (_ORDER.index(k) if k in _ORDER else len(_ORDER), str(k)))
    simple = [k for k in keys if not _is_table(doc[k]) and not _is_table_array(doc[k])]
    for k in simple:
        lines.append(f"{_key(k)} = {_value(doc[k], multiline=True)}")
    for k in keys:
        v = doc[k]
        if _is_table(v):
            lines.append("")
            lines.append(f"[{_key(k)}]")
            _emit_body(lines, [k], v)
        elif _is_table_array(v):
            for item in v:
                lines.append("")
                lines.append(f"[[{_key(k)}]]")
                _emit_body(lines, [k], item)
    return "\n".join(lines) + "\n"


def _emit_body(lines: list[str], path: list[str], table: Mapping) -> None:
    nested = []
    for k, v in table.items():
        if _is_table_array(v):
            nested.append((k, v))
        else:
            lines.append(f"{_key(k)} = {_value(v, multiline=True)}")
    for k, v in nested:
        for item in v:
            lines.append("")
            lines.append(f"[[{'.'.join(_key(p) for p in [*path, k])}]]")
            _emit_body(lines, [*path, k], item)


def _is_table(v: object) -> bool:
    return isinstance(v, Mapping)


def _is_table_array(v: object) -> bool:
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, Mapping) for x in v)


def _key(k: object) -> str:
    k = str(k)
    return k if _BARE_KEY.fullmatch(k) else _string(k)


def _string(s: str) -> str:
    out = ['"']
    for ch in s:
        o = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif o < 0x20 or o == 0x7F:
            out.append(f"\\u{o:04x}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _value(v: object, multiline: bool = False) -> str:
    if isinstance(v, np.ndarray):
        v = v.tolist()
    elif isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, Mapping):
        if not v:
            return "{}"
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        items = [_value(x) for x in v]
        one = "[" + ", ".join(items) + "]"
        if not multiline or len(one) <= 100:
            return one
        rows, row = [], []
        for it in items:
            if row and len(", ".join(row + [it])) > 92:
                rows.append(", ".join(row) + ",")
                row = []
            row.append(it)
        rows.append(", ".join(row) + ",")
        return "[\n" + "\n".join("    " + r for r in rows) + "\n]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")
