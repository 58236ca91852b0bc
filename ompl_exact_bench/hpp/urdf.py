"""Our world's obstacles and tools as URDF text and binary STL meshes for HPP's loader."""

from __future__ import annotations

import math
import struct
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ompl_exact.errors import InvalidArgumentError

from .common import HPP_OBSTACLES_NAME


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
        f.write(b"ompl-exact ompl_exact_bench.hpp".ljust(80, b" "))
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
