"""Randomized shortcut smoothing with a dynamic window (paper §4.3), certified by the exact checker.

At each step two configurations are drawn on the path — anywhere, not only at vertices — inside a
window of the path's arc length, and the section of the path between them is replaced by the
straight segment joining them if that is collision-free. Drawing the pair from the whole path
would be rejected most of the time in cluttered scenes, so the window adapts: it grows after a
successful shortcut and shrinks after a rejected one (between ``min_window`` and the whole path).

Guarantees:

* **never longer**: a shortcut is taken only when it shortens the path (by the triangle
  inequality the straight segment is never longer than the section it replaces; equal-length
  replacements are refused);
* **never invalid**: every shortcut ``a → b`` is checked by the exact checker, and so are the two
  pieces ``v_i → a`` and ``b → v_{j+1}`` cut out of the old segments, so that the new vertices
  pass the checker's vertex test and a later independent re-check of the whole path gives the
  same verdict, segment by segment (a vertex shortcut, below, cuts no pieces). Only a free
  verdict from an exact :class:`~ompl_exact.PathChecker` is accepted; discrete checkers are
  refused. An *inconclusive* verdict (the checker's work budget ran out) is not a proof: the
  shortcut is not taken (counted as rejected, and in ``inconclusive``), and a deferred piece
  left inconclusive is treated as refused (the replay below).

Lazy pieces (``defer``, default): a shortcut is taken when ``a → b`` is proven free; its two cut
pieces lie on segments already proven free, and they are checked only if they are still in the
path every :data:`DEFER_BATCH` steps and after the last one (most are cut away by later
shortcuts, so most are never checked). The checker can still refuse a piece of a segment it
proved: with the default (non-strict) clearance a free verdict guarantees δ only at the
configurations the checker evaluated, and the piece's own test evaluates others, which may be
closer than δ. Then the run goes back to the last state whose pieces were all proven and does
those steps again with the pieces checked at once. The returned path
is therefore always certified segment by segment; with no refusal the result is the same as
with ``defer=False``.

Vertex shortcuts (``vertex_shortcuts``, default 0.8): with that probability a step joins the
path *vertices* nearest (in arc length) to its two draws instead of the draws themselves. Such a
shortcut removes the vertices between its ends and cuts no pieces (nothing is deferred); the
others cut corners inside segments. Vertex shortcuts are cheaper steps: many snapped draws land
on one vertex or one segment and cost nothing, and a vertex shortcut needs no piece checks. So at
a given number of steps the mix does fewer checks; given equal work it is not a worse smoother
than drawing anywhere. The measurements behind the default share (Table 5's walks, the paper's
smoother beside it): results/smoothing.md and results/planner-defaults.md. ``vertex_shortcuts=0`` is the
paper's smoother, step for step (no extra random draw). OMPL's ``PathSimplifier`` likewise has a
vertex-to-vertex move (``reduceVertices``) besides shortcuts between points inside segments. When
both draws snap to one vertex or to the two ends of one segment there is nothing to shortcut, and
the step is counted like a draw on a single segment.

Anytime: it stops after ``steps`` steps, or earlier when the length has not improved by more than
``tolerance`` (relative) over the last ``patience`` steps, or when ``time_limit`` seconds are spent.
Lengths are Euclidean in c-space (OMPL's RealVector metric), in c-space units.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ompl_exact.errors import EmptyPathError, InvalidArgumentError
from ompl_exact.path import PathChecker

__all__ = ["SmoothResult", "smooth", "path_length", "DEFER_BATCH", "VERTEX_SHORTCUTS"]

#: With ``defer``, the cut pieces still in the path are certified every this many steps
#: (and after the last); a refused piece rolls the run back to the previous certified state.
DEFER_BATCH = 400

#: Default share of steps whose shortcut joins the path vertices nearest to the two draws
#: (module docstring, "Vertex shortcuts"); 0 = the paper's smoother.
VERTEX_SHORTCUTS = 0.8


def path_length(path: Sequence[np.ndarray]) -> float:
    """Euclidean c-space length of a polyline."""
    P = np.asarray(path, dtype=float)
    if len(P) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())


def _lengths(path: Sequence[np.ndarray]) -> np.ndarray:
    """Euclidean length of every segment of a polyline (c-space units)."""
    return np.linalg.norm(np.diff(np.asarray(path, dtype=float), axis=0), axis=1)


@dataclass(frozen=True)
class SmoothResult:
    """Result of :func:`smooth`.

    Attributes:
        path: the smoothed path (list of arrays).
        length_before, length_after: c-space lengths.
        steps: steps done (shortcut attempts, including degenerate draws).
        shortcuts: accepted shortcuts.
        rejected: shortcuts the checker rejected.
        stopped: ``"steps"``, ``"converged"``, ``"time"`` or ``"trivial"`` (fewer than 2 vertices or zero length).
        seconds: wall time.
        pair_queries: checker work.
        pieces_checked: deferred cut pieces checked (``defer``).
        replayed: a deferred piece was refused and steps were done again (module docstring).
        inconclusive: checks the checker's work budget left undecided (shortcuts not taken,
            pieces treated as refused).
    """

    path: list
    length_before: float
    length_after: float
    steps: int
    shortcuts: int
    rejected: int
    stopped: str
    seconds: float
    pair_queries: int
    pieces_checked: int = 0
    replayed: bool = False
    inconclusive: int = 0

    @property
    def ratio(self) -> float:
        """length_after / length_before (1.0 for a zero-length path)."""
        return self.length_after / self.length_before if self.length_before > 0 else 1.0


def _locate(cum: np.ndarray, s: float) -> int:
    """Index i of the segment [v_i, v_{i+1}] holding arc length s."""
    i = int(np.searchsorted(cum, s, side="right")) - 1
    return min(max(i, 0), len(cum) - 2)


def _point(path, cum, i: int, s: float) -> np.ndarray:
    L = cum[i + 1] - cum[i]
    u = 0.0 if L <= 0 else (s - cum[i]) / L
    u = min(max(u, 0.0), 1.0)
    if u == 0.0:
        return path[i]
    if u == 1.0:
        return path[i + 1]
    return path[i] + u * (path[i + 1] - path[i])


def smooth(path: Sequence[object], checker: PathChecker, steps: int = 200, *,
           rng: np.random.Generator | int | None = None, window: float = 0.5, min_window: float = 0.02,
           grow: float = 1.5, shrink: float = 0.7, patience: int | None = None, tolerance: float = 1e-4,
           time_limit: float | None = None, defer: bool = True,
           vertex_shortcuts: float = VERTEX_SHORTCUTS) -> SmoothResult:
    """Shorten ``path`` by certified random shortcuts (see module docstring).

    Args:
        path: configurations (the path is assumed free under ``checker``'s semantics; smoothing
            never adds a segment the checker did not prove free).
        checker: an exact :class:`~ompl_exact.PathChecker`.
        steps: maximum number of shortcut attempts, >= 0.
        rng: ``numpy.random.Generator`` or a seed (None = seed 0, deterministic).
        window: initial window as a fraction of the path length, in (0, 1].
        min_window: smallest window fraction, in (0, window].
        grow: window factor after a successful shortcut, >= 1.
        shrink: window factor after a rejected one, in (0, 1].
        patience: stop when the last ``patience`` steps improved the length by less than
            ``tolerance`` relative (None = max(50, steps // 5)); >= 1.
        tolerance: relative improvement threshold for convergence, >= 0.
        time_limit: seconds, > 0, or None.
        defer: certify the two cut pieces of a shortcut lazily (module docstring); False = with
            the shortcut, at every step.
        vertex_shortcuts: probability in [0, 1] that a step's shortcut joins the vertices nearest
            to its two draws (module docstring); 0 = always the draws themselves (the paper's).

    Raises:
        InvalidArgumentError: a parameter out of range, or ``checker`` is not an exact PathChecker.
        EmptyPathError: the path is empty.
    """
    if not isinstance(checker, PathChecker):
        raise InvalidArgumentError(
            f"smooth needs an exact ompl_exact.PathChecker (every shortcut must be certified), got "
            f"{type(checker).__name__}")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
        raise InvalidArgumentError(f"steps must be an integer >= 0, got {steps!r}")
    if not (isinstance(window, (int, float)) and 0 < window <= 1):
        raise InvalidArgumentError(f"window must be in (0, 1], got {window!r}")
    if not (isinstance(min_window, (int, float)) and 0 < min_window <= window):
        raise InvalidArgumentError(f"min_window must be in (0, window], got {min_window!r}")
    if not (isinstance(grow, (int, float)) and grow >= 1 and math.isfinite(grow)):
        raise InvalidArgumentError(f"grow must be a finite number >= 1, got {grow!r}")
    if not (isinstance(shrink, (int, float)) and 0 < shrink <= 1):
        raise InvalidArgumentError(f"shrink must be in (0, 1], got {shrink!r}")
    if patience is None:
        patience = max(50, steps // 5)
    if isinstance(patience, bool) or not isinstance(patience, int) or patience < 1:
        raise InvalidArgumentError(f"patience must be an integer >= 1, got {patience!r}")
    if not (isinstance(tolerance, (int, float)) and tolerance >= 0):
        raise InvalidArgumentError(f"tolerance must be >= 0, got {tolerance!r}")
    if time_limit is not None and not (isinstance(time_limit, (int, float)) and time_limit > 0):
        raise InvalidArgumentError(f"time_limit must be > 0 seconds or None, got {time_limit!r}")
    if not (isinstance(vertex_shortcuts, (int, float)) and not isinstance(vertex_shortcuts, bool)
            and 0 <= vertex_shortcuts <= 1):
        raise InvalidArgumentError(f"vertex_shortcuts must be a probability in [0, 1], got {vertex_shortcuts!r}")
    if path is None or len(path) == 0:
        raise EmptyPathError("smooth needs a path with at least one configuration")
    if not isinstance(rng, np.random.Generator):
        rng = np.random.default_rng(0 if rng is None else rng)

    t0 = time.perf_counter()
    P = list(checker.world.validate_path(path))
    before = path_length(P)
    if len(P) < 2 or before == 0.0:
        return SmoothResult(P, before, before, 0, 0, 0, "trivial", time.perf_counter() - t0, 0)

    # Segment lengths are kept incrementally: rebuilding them from the vertices every step costs
    # O(vertices x dimension) (a 180-DOF walk path has ~10^4-10^5 vertices: tens of ms per step).
    seg_len = _lengths(P)
    proven = [True] * len(seg_len)      # segment k proven free (input segments: assumed, see Args)
    length = float(seg_len.sum())
    w = float(window)
    shortcuts = rejected = queries = pieces_checked = done = step = inconclusive = 0
    history = [length]                  # length after each step
    # Arc length at each vertex, for the segment lengths it was summed from: rebuilt only when a
    # shortcut (or a replay) replaced ``seg_len`` — never changed in place — not at every step
    # (most steps are rejected or degenerate; the sum is O(vertices) and a 180-DOF walk path
    # starts with ~60,000 of them).
    cum_of: list = [None, None]         # [seg_len it belongs to, cum]
    stopped = "steps"
    replayed = False

    def check(qs: list):
        """The checker's verdict on ``qs``, its work counted (``free`` only when proven)."""
        nonlocal queries, inconclusive
        r = checker.check(qs)
        queries += r.stats.pair_queries
        inconclusive += bool(r.inconclusive)
        return r

    def attempt(lazy: bool) -> None:
        """One shortcut attempt (``lazy``: the cut pieces are left unproven)."""
        nonlocal done
        done += 1
        if cum_of[0] is not seg_len:
            cum_of[:] = [seg_len, np.concatenate([[0.0], np.cumsum(seg_len)])]
        cum = cum_of[1]
        total = cum[-1]
        width = w * total
        lo = rng.uniform(0.0, max(total - width, 0.0))
        s1, s2 = np.sort(rng.uniform(lo, min(lo + width, total), size=2))
        i, j = _locate(cum, s1), _locate(cum, s2)
        # A vertex shortcut? (No draw at 0 or 1, so that 0 repeats the paper's smoother exactly.)
        if vertex_shortcuts >= 1 or (vertex_shortcuts > 0 and rng.uniform() < vertex_shortcuts):
            # The vertices nearest to the draws; u + 1 == v is the segment itself: no gain.
            u = i if s1 - cum[i] <= cum[i + 1] - s1 else i + 1
            v = j if s2 - cum[j] <= cum[j + 1] - s2 else j + 1
            if v - u < 2 or float(np.linalg.norm(P[v] - P[u])) >= (cum[v] - cum[u]) * (1.0 - 1e-9):
                history.append(length)   # (or straight already: collinear vertices)
                return
            r = check([P[u], P[v]])
            conclude(r.free, u, v, [P[u], P[v]], [True])
            return
        if i == j:                        # both on one segment: nothing to shortcut
            history.append(length)
            return
        a, b = _point(P, cum, i, s1), _point(P, cum, j, s2)
        if float(np.linalg.norm(b - a)) >= (s2 - s1) * (1.0 - 1e-9):
            history.append(length)       # straight already (collinear vertices): no gain
            return
        chain = [P[i]]
        for q in (a, b):
            if not np.array_equal(q, chain[-1]):
                chain.append(q)
        if not np.array_equal(P[j + 1], chain[-1]):
            chain.append(P[j + 1])
        r = None
        if lazy or (len(chain) == 4 and checker.cache_size > 0):
            # The shortcut first: it is the piece that can collide (the cut pieces lie on
            # segments already proven free); when free its verdict is in the checker's cache for
            # the chain test below (2-8 % less time on tori than the chain alone).
            r = check([a, b])
        if not lazy and (r is None or r.free):
            r = check(chain)
        pieces = [not lazy or (np.array_equal(x, a) and np.array_equal(y, b))
                  for x, y in zip(chain[:-1], chain[1:])]
        conclude(r.free, i, j + 1, chain, pieces)

    def conclude(free: bool, lo: int, hi: int, chain: list, pieces: list) -> None:
        """After a check: when ``free``, replace vertices ``lo..hi`` by ``chain`` (the same two ends;
        ``pieces``: which of its segments are proven) if that shortens the path; adapt the window."""
        nonlocal P, seg_len, proven, length, w, shortcuts, rejected
        if free:
            new_seg = np.concatenate([seg_len[:lo], _lengths(chain), seg_len[hi:]])
            new_length = float(new_seg.sum())
            if new_length < length:     # (rounding can eat a tiny gain: then nothing changes)
                proven = proven[:lo] + pieces + proven[hi:]
                P, seg_len, length = P[:lo + 1] + chain[1:-1] + P[hi:], new_seg, new_length
                shortcuts += 1
                w = min(1.0, w * grow)
        else:
            rejected += 1
            w = max(min_window, w * shrink)
        history.append(length)

    def certify_pending() -> bool:
        """Check the deferred pieces still in the path; True when every one is proven free."""
        nonlocal proven, pieces_checked
        pending = [k for k, ok in enumerate(proven) if not ok]
        for k in pending:
            r = check([P[k], P[k + 1]])
            pieces_checked += 1
            if not r.free:
                return False
        if pending:
            proven = [True] * len(proven)
        return True

    # Every path update builds new lists and arrays: references make a snapshot.
    def snapshot():
        return (step, P, seg_len, proven, length, w, shortcuts, rejected, done, len(history),
                rng.bit_generator.state)

    def restore(snap) -> None:
        nonlocal step, P, seg_len, proven, length, w, shortcuts, rejected, done
        step, P, seg_len, proven, length, w, shortcuts, rejected, done, n_hist, state = snap
        del history[n_hist:]
        rng.bit_generator.state = state

    saved = snapshot()
    eager_until = 0                     # steps up to this one check their pieces at once
    while step < steps:
        if defer and step - saved[0] >= DEFER_BATCH:
            if certify_pending():
                saved = snapshot()
            else:                       # a refused piece: back to the last certified state,
                redo = step             # and the same steps again, checked at once
                restore(saved)
                eager_until, replayed = redo, True
                continue
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            stopped = "time"
            break
        if step >= patience and history[-patience - 1] - length <= tolerance * history[-patience - 1]:
            stopped = "converged"
            break
        step += 1
        attempt(defer and step > eager_until)
    if defer and not certify_pending():
        last = step
        restore(saved)
        replayed = True
        while step < last:
            step += 1
            attempt(False)
    return SmoothResult(P, before, length, done, shortcuts, rejected, stopped, time.perf_counter() - t0, queries,
                        pieces_checked, replayed, inconclusive)
