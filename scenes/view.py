"""The HTML page of a path in a world: what ``ompl-exact plan --html`` and ``certify --html`` write.

:func:`write_view` draws every body of the world with the shapes the checker uses
(:func:`ompl_exact.viewer.tessellate`) and animates the robots along the path
(:func:`ompl_exact.viewer.write_html`: one self-contained offline file). With the path's
:class:`~ompl_exact.PathCertificate` it also shows what the certificate proves: a colliding path
opens paused at the witness with its two bodies in red; a certified one shows its clearance lower
bound [mm] along the path under the scrub bar.

Frames are evenly spaced in configuration-space arc length (:func:`path_frames`); each knows the
segment and segment parameter it lies on, which is how the clearance plot reads the certificate.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ompl_exact.viewer import ViewerBody, tessellate, write_html

__all__ = ["write_view", "path_frames", "MAX_FRAMES"]

#: Frames of a page (more when the path has more configurations: each is a frame).
MAX_FRAMES = 300

#: Body colours of the page (RGB in [0, 1]): obstacles grey, robots orange.
_OBSTACLE_COLOR = (0.62, 0.64, 0.68)
_ROBOT_COLOR = (0.93, 0.55, 0.18)


def path_frames(path, max_frames: int = MAX_FRAMES, witness=None):
    """Configurations along ``path`` for the viewer, evenly spaced in c-space arc length.

    Args:
        path: the path's configurations, (n, nq).
        max_frames: frames when the path has fewer configurations (else one per configuration).
        witness: ``(segment, t, q)`` of a collision: its configuration ``q`` is inserted as a frame.

    Returns:
        ``(frames, where, witness_frame)``: the configurations, the ``(segment, t)`` each lies on,
        and the index of the witness frame (None without a witness).
    """
    P = np.asarray(path, dtype=float)
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1) if len(P) > 1 else np.zeros(0)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if len(P) == 1 or cum[-1] == 0:
        return [P[0]], [(0, 0.0)], (0 if witness is not None else None)
    out, where = [], []
    for s_ in np.linspace(0.0, cum[-1], max(max_frames, len(P))):
        i = min(int(np.searchsorted(cum, s_, side="right")) - 1, len(P) - 2)
        u = 0.0 if seg[i] == 0 else (s_ - cum[i]) / seg[i]
        u = min(max(u, 0.0), 1.0)
        out.append(P[i] + u * (P[i + 1] - P[i]))
        where.append((i, u))
    k = None
    if witness is not None:
        i, t, q = witness
        k = int(np.searchsorted(np.linspace(0.0, cum[-1], len(out)), cum[i] + t * seg[i]))
        out.insert(k, np.asarray(q, dtype=float))
        where.insert(k, (i, t))
    return out, where, k


def _clearance_at(entries: np.ndarray, u: float) -> float:
    """Lower bound [m] on every pair's distance at segment parameter ``u`` from certificate
    entries (rows ``pair, t_a, t_b, λ, ref_t, ref_len, η_a, η_b``): over the entries covering
    ``u``, the smallest ``(η_a + η_b − λ)/2``; 0 where none covers it."""
    e = entries[(entries[:, 1] <= u) & (u <= entries[:, 2])]
    return float(np.min(0.5 * (e[:, 6] + e[:, 7] - e[:, 3]))) if len(e) else 0.0


def write_view(path: str | Path, world, configurations, title: str, info: str, certificate=None) -> Path:
    """Write the HTML viewer for ``configurations`` of ``world`` (see :mod:`ompl_exact.viewer`).

    The camera is framed on the robots over the path. With a :class:`~ompl_exact.PathCertificate`
    of that path: a collision opens paused at the witness with its two bodies in red; a certified
    path shows its clearance lower bound [mm] along the path under the scrub bar: at each frame the
    smallest, over the pairs, of ``(η_a + η_b − λ)/2`` of the certificate entry covering it.

    Args:
        path: the HTML file to write.
        world: the :class:`~ompl_exact.CollisionWorld` the configurations are of.
        configurations: the path, (n, nq) in the world's joint order.
        title, info: the page's title and its text panel.
        certificate: optional certificate of exactly this path.

    Returns:
        The path written.
    """
    geoms = world.collision_model.geometryObjects
    bodies = []
    for body, go in zip(world.bodies, geoms, strict=True):
        V, F = tessellate(go.geometry)
        bodies.append(ViewerBody(body.name, V, F, _OBSTACLE_COLOR if body.owner is None else _ROBOT_COLOR))
    w = None if certificate is None or certificate.free else certificate.witness
    frames, where, start = path_frames(configurations, witness=None if w is None else (w.segment, w.t, w.q))
    P = np.empty((len(frames), len(bodies), 4, 4))
    for t, q in enumerate(frames):
        for k, M in enumerate(world.placements(q)):
            P[t, k] = M.homogeneous
    names = [b.name for b in world.bodies]
    robots = [k for k, b in enumerate(world.bodies) if b.owner is not None]
    extra = {}
    if w is not None:
        extra = {"start_frame": start, "highlight": [names.index(n) for n in w.pair]}
    elif certificate is not None and certificate.entries:
        extra = {"plot": [1e3 * _clearance_at(certificate.entries[i], u) for i, u in where],
                 "plot_label": "clearance lower bound [mm]"}
    return write_html(path, bodies, P, title=title, info=info, focus=robots or None, **extra)
