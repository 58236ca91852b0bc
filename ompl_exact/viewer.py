"""Self-contained offline HTML viewer for planned paths.

:func:`write_html` writes a single HTML file that draws the scene's meshes and animates
them along a path (play/pause, scrub slider, frame counter, orbit/zoom camera).  The
file needs no network when it is opened: three.js is inlined and all geometry and
placements are embedded as base64-encoded little-endian float32 / uint16 / uint32
arrays, which keeps a 500-frame x 50-body path at a few MB.

:func:`tessellate` turns a coal collision geometry into a triangle mesh in the
geometry's local frame, so the viewer shows the shapes the collision checker uses.

Units: lengths are metres, placements are 4x4 homogeneous matrices mapping the body's
local frame to the world frame, colours are RGB in [0, 1] (sRGB), ``fps`` is frames per
second of playback.  The world's "up" axis is +z (robotics convention).

JavaScript: three.js r187 (npm ``three@0.187.0``), the subset in
``_vendor/three-bundle-entry.js`` (core renderer, standard material, helpers and
``OrbitControls``) bundled and minified with esbuild into ``_vendor/three-bundle.min.js``
(the rebuild command is in that entry file).  three.js is MIT licensed, see
``_vendor/three-LICENSE``; its licence banner is kept in the bundle and thus in every
generated HTML file.

URL fragment: opening ``view.html#frame=K`` shows frame K (1-based, as in the frame
counter) paused; without it the path plays in a loop.
"""

from __future__ import annotations

import base64
import functools
import html
import json
import math
import os
import pathlib
import re
from dataclasses import dataclass
from typing import Sequence

import coal
import numpy as np

from ._viewer_page import APP_JS as _APP_JS
from ._viewer_page import HTML_TEMPLATE as _HTML_TEMPLATE
from .errors import InvalidArgumentError, InvalidTypeError

__all__ = ["ViewerBody", "write_html", "tessellate", "THREE_JS_VERSION"]

#: Version of the inlined three.js build (npm package ``three``).
THREE_JS_VERSION = "0.187.0"

_VENDOR_DIR = pathlib.Path(__file__).resolve().with_name("_vendor")
_THREE_BUNDLE = "three-bundle.min.js"

# Tolerance on the last row of a homogeneous placement being (0, 0, 0, 1).
_HOMOGENEOUS_TOL = 1e-6


def _as_vertices(vertices, what: str) -> np.ndarray:
    try:
        v = np.array(vertices, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(f"{what} must be a numeric (n, 3) array: {exc}") from None
    if v.size == 0:
        v = v.reshape(0, 3)
    if v.ndim != 2 or v.shape[1] != 3:
        raise InvalidArgumentError(f"{what} must have shape (n, 3), got {v.shape}")
    if not np.all(np.isfinite(v)):
        bad = np.argwhere(~np.isfinite(v))[0]
        raise InvalidArgumentError(
            f"{what} has a non-finite value {float(v[tuple(bad)])} at index {tuple(bad.tolist())}")
    return v


def _as_triangles(triangles, n_vertices: int, what: str) -> np.ndarray:
    t = np.asarray(triangles)
    if t.size == 0:
        t = t.reshape(0, 3)
    if t.ndim != 2 or t.shape[1] != 3:
        raise InvalidArgumentError(f"{what} must have shape (m, 3), got {t.shape}")
    if t.dtype.kind not in "iu":
        # Accept integer-valued floats (e.g. from a loader) but never silently truncate.
        if t.dtype.kind != "f" or not np.all(np.isfinite(t)) or not np.all(t == np.round(t)):
            raise InvalidArgumentError(f"{what} must contain integer vertex indices, got dtype {t.dtype}")
    t = t.astype(np.int64)
    if t.size and (t.min() < 0 or t.max() >= n_vertices):
        bad = t[(t < 0) | (t >= n_vertices)][0]
        raise InvalidArgumentError(f"{what} has vertex index {int(bad)} outside [0, {n_vertices}) (number of vertices)")
    return t


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class ViewerBody:
    """One rigid triangle mesh of the scene.

    Attributes:
        name: label of the body (shown nowhere prominent, kept for debugging / mesh names).
        vertices: (n, 3) float array, metres, in the body's local frame.
        triangles: (m, 3) int array of indices into ``vertices``; any winding (faces are
            drawn double-sided with flat shading).
        color: RGB in [0, 1] (sRGB).
        opacity: in [0, 1]; below 1 the body is drawn transparent.

    The arrays are copied and made read-only on construction; invalid input raises
    :class:`~ompl_exact.errors.InvalidArgumentError` (a ``ValueError``).
    """

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    color: tuple[float, float, float] = (0.6, 0.6, 0.65)
    opacity: float = 1.0

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise InvalidArgumentError(f"ViewerBody name must be a str, got {type(self.name).__name__}")
        what = f"ViewerBody {self.name!r}"
        v = _as_vertices(self.vertices, f"{what} vertices")
        t = _as_triangles(self.triangles, len(v), f"{what} triangles")
        try:
            c = tuple(float(x) for x in self.color)
        except (TypeError, ValueError):
            raise InvalidArgumentError(f"{what} color must be 3 numbers in [0, 1], got {self.color!r}") from None
        if len(c) != 3 or not all(0.0 <= x <= 1.0 for x in c):  # also rejects NaN
            raise InvalidArgumentError(f"{what} color must be 3 numbers in [0, 1], got {self.color!r}")
        try:
            o = float(self.opacity)
        except (TypeError, ValueError):
            raise InvalidArgumentError(f"{what} opacity must be a number in [0, 1], got {self.opacity!r}") from None
        if not 0.0 <= o <= 1.0:
            raise InvalidArgumentError(f"{what} opacity must be in [0, 1], got {self.opacity!r}")
        object.__setattr__(self, "vertices", _readonly(v))
        object.__setattr__(self, "triangles", _readonly(t))
        object.__setattr__(self, "color", c)
        object.__setattr__(self, "opacity", o)


# --------------------------------------------------------------------------------------
# HTML writer
# --------------------------------------------------------------------------------------


def _b64(a: np.ndarray, dtype: str) -> str:
    # Explicit little-endian: JS typed arrays use the platform's byte order, which is
    # little-endian on every platform a browser runs on in practice.
    return base64.b64encode(np.ascontiguousarray(a, dtype=dtype).tobytes()).decode("ascii")


@functools.lru_cache(maxsize=1)
def _three_js() -> str:
    bundle = _VENDOR_DIR / _THREE_BUNDLE
    try:
        code = bundle.read_text(encoding="utf-8")
    except FileNotFoundError:
        # Happens when the package was installed without its data files.
        raise RuntimeError(
            f"the vendored three.js bundle {bundle} is missing; reinstall ompl-exact with its "
            "package data (ompl_exact/_vendor/*)"
        ) from None
    return _inline_script(code)


def _inline_script(code: str) -> str:
    """Make JS safe to place between ``<script>`` tags.

    ``</script`` would end the element early; ``<\\/script`` means the same inside JS
    strings, regexes and comments (the only places it can occur).  ``<!--`` would switch
    the HTML parser into the "escaped" script state, so it must not appear at all.
    """
    code = re.sub(r"</(script)", r"<\\/\1", code, flags=re.IGNORECASE)
    if "<!--" in code:
        raise RuntimeError("inlined JavaScript contains '<!--', which cannot be embedded in <script>")
    return code


def _json_for_script(obj) -> str:
    # Escape <, >, & so names / titles can never close the <script> element.
    s = json.dumps(obj, separators=(",", ":"), allow_nan=False)
    return s.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _validate_placements(placements, n_bodies: int) -> np.ndarray:
    try:
        p = np.asarray(placements, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(f"placements must be a numeric (T, n_bodies, 4, 4) array: {exc}") from None
    if p.ndim != 4 or p.shape[1:] != (n_bodies, 4, 4):
        raise InvalidArgumentError(
            f"placements must have shape (T, n_bodies={n_bodies}, 4, 4), got {p.shape}"
        )
    if p.shape[0] < 1:
        raise InvalidArgumentError(f"placements must have at least one frame (T >= 1), got T={p.shape[0]}")
    if not np.all(np.isfinite(p)):
        f, b, i, j = np.argwhere(~np.isfinite(p))[0]
        raise InvalidArgumentError(
            f"placements has a non-finite value {float(p[f, b, i, j])} at frame {f}, body {b}, entry ({i}, {j})"
        )
    err = np.abs(p[:, :, 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=-1)
    if np.any(err > _HOMOGENEOUS_TOL):
        f, b = np.argwhere(err > _HOMOGENEOUS_TOL)[0]
        raise InvalidArgumentError(
            f"placements[{f}, {b}] is not homogeneous: last row is {p[f, b, 3].tolist()}, expected [0, 0, 0, 1]"
        )
    return p


def _scene_bounds(bodies: Sequence[ViewerBody], p: np.ndarray, only=None) -> list[float] | None:
    """World AABB over all frames, [xmin, ymin, zmin, xmax, ymax, zmax] in metres (of the
    bodies whose indices are in ``only``, default all).

    Uses the 8 corners of each body's local AABB (cheap: T x n x 8 points) instead of
    all vertices; the result contains the true bounds, which is all camera framing needs.
    """
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for k, body in enumerate(bodies):
        if len(body.vertices) == 0 or (only is not None and k not in only):
            continue
        vmin, vmax = body.vertices.min(axis=0), body.vertices.max(axis=0)
        corners = np.array([[(vmin, vmax)[(c >> a) & 1][a] for a in range(3)] for c in range(8)])
        world = np.einsum("tij,cj->tci", p[:, k, :3, :3], corners) + p[:, k, None, :3, 3]
        lo = np.minimum(lo, world.reshape(-1, 3).min(axis=0))
        hi = np.maximum(hi, world.reshape(-1, 3).max(axis=0))
    if not np.all(np.isfinite(lo)):
        return None
    return [float(x) for x in (*lo, *hi)]


def write_html(
    path: str | os.PathLike,
    bodies: Sequence[ViewerBody],
    placements: np.ndarray,
    *,
    title: str = "ompl-exact path",
    fps: float = 30.0,
    info: str = "",
    focus: Sequence[int] | None = None,
    start_frame: int | None = None,
    highlight: Sequence[int] = (),
    plot: Sequence[float] | None = None,
    plot_label: str = "",
) -> pathlib.Path:
    """Write a self-contained HTML file animating ``bodies`` along ``placements``.

    Args:
        path: output file (UTF-8 HTML).  Its directory must exist; an unwritable path
            raises the ``OSError`` from opening it (whose message names the path).
        bodies: the meshes, at least one.
        placements: (T, len(bodies), 4, 4) homogeneous world placement of every body at
            every frame (metres); static bodies simply repeat the same matrix (they are
            stored once).  T >= 1.
        title: page title and overlay heading (HTML-escaped).
        fps: playback rate in frames per second, > 0.
        info: free text (e.g. a planner summary) shown in a small overlay, HTML-escaped,
            line breaks kept.
        focus: indices of the bodies the camera opens framed on, over all frames (default:
            every body), e.g. the robots rather than the whole cell.
        start_frame: open paused at this frame (0-based; a ``#frame=K`` URL still wins), e.g.
            a collision witness.
        highlight: indices of bodies drawn in red, e.g. the witness's two bodies.
        plot: one finite number per frame, drawn as a small curve under the scrub bar with a
            cursor at the current frame (e.g. a clearance bound in mm); ``plot_label`` names it.

    Returns:
        The path written, as ``pathlib.Path``.

    Raises:
        InvalidArgumentError: bad shapes, non-finite values, T < 1, non-homogeneous placements,
            fps <= 0, non-str title/info.
    """
    bodies = list(bodies)
    if not bodies:
        raise InvalidArgumentError("bodies is empty: the viewer needs at least one ViewerBody")
    for i, b in enumerate(bodies):
        if not isinstance(b, ViewerBody):
            raise InvalidArgumentError(f"bodies[{i}] must be a ViewerBody, got {type(b).__name__}")
    p = _validate_placements(placements, len(bodies))
    try:
        fps_f = float(fps)
    except (TypeError, ValueError):
        raise InvalidArgumentError(f"fps must be a positive number, got {fps!r}") from None
    if not (math.isfinite(fps_f) and fps_f > 0):
        raise InvalidArgumentError(f"fps must be a positive finite number, got {fps!r}")
    if not isinstance(title, str):
        raise InvalidArgumentError(f"title must be a str, got {type(title).__name__}")
    if not isinstance(info, str):
        raise InvalidArgumentError(f"info must be a str, got {type(info).__name__}")
    n_frames = p.shape[0]
    for name, idx in (("focus", focus if focus is not None else ()), ("highlight", highlight)):
        if not all(isinstance(i, (int, np.integer)) and 0 <= i < len(bodies) for i in idx):
            raise InvalidArgumentError(f"{name} must be body indices in [0, {len(bodies)}), got {list(idx)!r}")
    if start_frame is not None and not (isinstance(start_frame, (int, np.integer)) and 0 <= start_frame < n_frames):
        raise InvalidArgumentError(f"start_frame must be a frame index in [0, {n_frames}), got {start_frame!r}")
    if plot is not None:
        plot = np.asarray(plot, dtype=float)
        if plot.shape != (n_frames,) or not np.all(np.isfinite(plot)):
            raise InvalidArgumentError(f"plot must be {n_frames} finite numbers (one per frame), got shape "
                                       f"{plot.shape}")

    # 3x4 affine rows per body and frame (the last row is always 0 0 0 1).
    affine = p[:, :, :3, :].reshape(n_frames, len(bodies), 12)
    is_static = np.all(affine == affine[:1], axis=(0, 2))
    static_idx = np.flatnonzero(is_static)
    dynamic_idx = np.flatnonzero(~is_static)

    # Bodies sharing identical geometry (e.g. repeated obstacles) share one buffer.
    meshes: list[dict] = []
    mesh_of: dict[bytes, int] = {}
    body_data = []
    for k, b in enumerate(bodies):
        v32 = b.vertices.astype("<f4")
        index_dtype = "<u2" if len(b.vertices) <= 65536 else "<u4"
        key = v32.tobytes() + b"|" + b.triangles.astype("<i8").tobytes()
        if key not in mesh_of:
            mesh_of[key] = len(meshes)
            meshes.append(
                {
                    "vertices": _b64(v32, "<f4"),
                    "index": _b64(b.triangles, index_dtype),
                    "indexType": "u16" if index_dtype == "<u2" else "u32",
                }
            )
        slot = int(np.searchsorted(static_idx if is_static[k] else dynamic_idx, k))
        body_data.append(
            {
                "name": b.name,
                "mesh": mesh_of[key],
                "color": list(b.color),
                "opacity": b.opacity,
                "static": bool(is_static[k]),
                "slot": slot,
                "highlight": k in set(int(i) for i in highlight),
            }
        )

    data = {
        "title": title,
        "fps": fps_f,
        "nFrames": n_frames,
        "bounds": (focus is not None and _scene_bounds(bodies, p, {int(i) for i in focus})) or _scene_bounds(bodies, p),
        "startFrame": None if start_frame is None else int(start_frame),
        "plot": None if plot is None else {"values": [float(x) for x in plot], "label": str(plot_label)},
        "meshes": meshes,
        "bodies": body_data,
        "nDynamic": int(len(dynamic_idx)),
        "staticPlacements": _b64(affine[0, static_idx], "<f4"),
        "dynamicPlacements": _b64(affine[:, dynamic_idx], "<f4"),
    }

    parts = {
        "TITLE": html.escape(title),
        "INFO": html.escape(info),
        "INFO_HIDDEN": "" if info.strip() else " hidden",
        "DATA": _json_for_script(data),
        "APP": _inline_script(_APP_JS),
        "THREE": _three_js(),
    }
    # One pass, so text inserted for one marker (e.g. an info string containing
    # "@@DATA@@") is never substituted again.
    page = re.sub(r"@@([A-Z_]+)@@", lambda m: parts[m.group(1)], _HTML_TEMPLATE)
    out = pathlib.Path(path)
    out.write_text(page, encoding="utf-8")
    return out


# --------------------------------------------------------------------------------------
# Tessellation of coal geometries
# --------------------------------------------------------------------------------------

_SUPPORTED = (
    "BVHModelOBBRSS / BVHModelBase, Box, Sphere, Ellipsoid, Cylinder, Capsule, Cone, "
    "Convex, TriangleP"
)


def _revolve(profile: np.ndarray, segments: int) -> tuple[np.ndarray, np.ndarray]:
    """Surface of revolution about z of a profile [(r, z), ...] going from bottom to top.

    Profile points with r == 0 become single pole vertices; consecutive rings are joined
    with quads (two triangles), rings and poles with fans.  Triangles wind
    counter-clockwise seen from outside for a bottom-to-top profile.
    """
    ang = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    cos, sin = np.cos(ang), np.sin(ang)
    verts, rings = [], []  # rings[i] = index of first vertex, or -(index+1) for a pole
    for r, z in profile:
        if r == 0.0:
            rings.append(-(len(verts) + 1))
            verts.append((0.0, 0.0, z))
        else:
            rings.append(len(verts))
            verts.extend(zip(r * cos, r * sin, np.full(segments, z)))
    tris = []
    j = np.arange(segments)
    jn = (j + 1) % segments
    for a, b in zip(rings[:-1], rings[1:]):
        if a >= 0 and b >= 0:
            tris.append(np.stack([a + j, a + jn, b + jn], axis=1))
            tris.append(np.stack([a + j, b + jn, b + j], axis=1))
        elif a < 0 and b >= 0:  # bottom pole -> ring
            tris.append(np.stack([np.full(segments, -a - 1), b + jn, b + j], axis=1))
        elif a >= 0 and b < 0:  # ring -> top pole
            tris.append(np.stack([a + j, a + jn, np.full(segments, -b - 1)], axis=1))
    return np.array(verts, dtype=np.float64), np.concatenate(tris).astype(np.int64)


def _hemisphere_profile(radius: float, z0: float, sign: float, n: int) -> list[tuple[float, float]]:
    # Quarter circle from the pole (r=0) to the equator (r=radius), centred at z0;
    # sign=-1 for the bottom cap (returned bottom-to-top), +1 for the top cap.
    t = np.linspace(0.0, np.pi / 2, n + 1)
    pts = [(radius * math.sin(a), z0 + sign * radius * math.cos(a)) for a in t]
    pts[0] = (0.0, pts[0][1])
    return pts if sign < 0 else pts[::-1]


def tessellate(geometry, *, segments: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """Triangle mesh of a coal collision geometry, in the geometry's local frame.

    Args:
        geometry: a coal geometry: ``BVHModelOBBRSS`` (or any ``BVHModelBase``; its own
            vertices and triangles, a point-cloud model gives no triangles), ``Box``
            (``halfSide``), ``Sphere`` (``radius``), ``Ellipsoid`` (``radii``),
            ``Cylinder`` / ``Capsule`` (``radius``, ``halfLength``, axis z), ``Cone``
            (base disc at z = -halfLength, apex at +halfLength), ``Convex`` (points and
            polygons, fan-triangulated) or ``TriangleP``.
        segments: number of segments around the axis of curved primitives (>= 3); the
            polyline is inscribed, so curved shapes come out up to
            ``1 - cos(pi / segments)`` of their radius smaller (0.5 % for 32).

    Returns:
        ``(vertices, triangles)``: (n, 3) float64 in metres, (m, 3) int64.

    Raises:
        InvalidTypeError: unsupported geometry type (the message lists the supported ones).
        InvalidArgumentError: ``segments`` < 3.
    """
    segments = int(segments)
    if segments < 3:
        raise InvalidArgumentError(f"segments must be >= 3, got {segments}")
    lat = max(2, segments // 4)  # latitude steps per quarter circle

    if isinstance(geometry, coal.BVHModelBase):
        n_v = int(geometry.num_vertices)
        v = np.array(geometry.vertices(), dtype=np.float64).reshape(n_v, 3) if n_v else np.zeros((0, 3))
        # tri_indices(i) is the only triangle accessor of coal 3's Python API.
        tris = [geometry.tri_indices(i) for i in range(int(geometry.num_tris))]
        t = np.array([[tr[0], tr[1], tr[2]] for tr in tris], dtype=np.int64).reshape(-1, 3)
        return v, t
    if isinstance(geometry, coal.Box):
        h = np.asarray(geometry.halfSide, dtype=np.float64)
        v = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float) * h
        # Vertex index = 4*ix + 2*iy + iz; faces wound counter-clockwise from outside.
        t = np.array(
            [
                [0, 1, 3], [0, 3, 2],  # -x
                [4, 6, 7], [4, 7, 5],  # +x
                [0, 4, 5], [0, 5, 1],  # -y
                [2, 3, 7], [2, 7, 6],  # +y
                [0, 2, 6], [0, 6, 4],  # -z
                [1, 5, 7], [1, 7, 3],  # +z
            ],
            dtype=np.int64,
        )
        return v, t
    if isinstance(geometry, coal.Sphere):
        r = float(geometry.radius)
        return _revolve(_hemisphere_profile(r, 0.0, -1, lat) + _hemisphere_profile(r, 0.0, 1, lat)[1:], segments)
    if isinstance(geometry, coal.Ellipsoid):
        v, t = _revolve(_hemisphere_profile(1.0, 0.0, -1, lat) + _hemisphere_profile(1.0, 0.0, 1, lat)[1:], segments)
        return v * np.asarray(geometry.radii, dtype=np.float64), t
    if isinstance(geometry, coal.Capsule):
        r, h = float(geometry.radius), float(geometry.halfLength)
        return _revolve(_hemisphere_profile(r, -h, -1, lat) + _hemisphere_profile(r, h, 1, lat), segments)
    if isinstance(geometry, coal.Cylinder):
        r, h = float(geometry.radius), float(geometry.halfLength)
        return _revolve([(0.0, -h), (r, -h), (r, h), (0.0, h)], segments)
    if isinstance(geometry, coal.Cone):
        r, h = float(geometry.radius), float(geometry.halfLength)
        return _revolve([(0.0, -h), (r, -h), (0.0, h)], segments)
    if isinstance(geometry, coal.TriangleP):
        v = np.array([geometry.a, geometry.b, geometry.c], dtype=np.float64)
        return v, np.array([[0, 1, 2]], dtype=np.int64)
    if isinstance(geometry, coal.ConvexBase) and hasattr(geometry, "polygons"):
        v = np.array(geometry.points(), dtype=np.float64).reshape(int(geometry.num_points), 3)
        tris = []
        for i in range(int(geometry.num_polygons)):
            poly = geometry.polygons(i)
            idx = [int(poly[k]) for k in range(int(poly.size()))]
            tris.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
        return v, np.array(tris, dtype=np.int64).reshape(-1, 3)
    raise InvalidTypeError(f"tessellate: unsupported geometry type {type(geometry).__name__}; supported: {_SUPPORTED}")
