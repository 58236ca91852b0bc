"""The paper's random-walk "planner" for the linkage scenes (§4.3).

From the start configuration, each step changes one degree of freedom, chosen uniformly, by a
uniform amount in ``[-step, step]`` (clipped to the joint limits); the segment to the new
configuration is checked by the exact checker and the walk moves there only if it is free. It stops
when ``in_goal(q)`` holds (e.g. the linkage has left the obstacles) or after ``max_steps``
segments. It works in the paper's linkage scenes because the expected radius of gyration of a
random chain grows like √n, so a random walk drifts out of the channels.

The default step, 1 rad, was measured on the linkage scenes (goal = every link below the base
plate, 3 seeds each, ``step`` = 0.3 / 0.6 / 1.0 rad): ``lattice`` 10.1k / 12.9k / 5.7k segments
to the goal (paper Table 5: 6,795); the distal joints of a 20-link chain accept 90-99 % of
0.3 rad moves, so small steps mostly waste segments on joints that could move much further
(a per-joint adaptive step did no better: 5.9k). The paper does not give its step.

Every segment of the returned path was proven free by the checker (the rejected ones are only
counted), so the path is certified under the checker's semantics.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ompl_exact.errors import InvalidArgumentError, InvalidConfigurationError
from ompl_exact.path import PathChecker

__all__ = ["RandomWalkResult", "random_walk", "DEFAULT_STEP", "DEFAULT_MAX_STEPS"]


@dataclass(frozen=True)
class RandomWalkResult:
    """Result of :func:`random_walk`.

    Attributes:
        path: visited configurations (start first), each consecutive pair a certified segment.
        reached: True when the last configuration satisfies ``in_goal``.
        segments: segments tested (free + colliding), the paper's "# segs.".
        free_segments, colliding_segments: their split.
        seconds: wall time.
        pair_queries: checker work.
    """

    path: list
    reached: bool
    segments: int
    free_segments: int
    colliding_segments: int
    seconds: float
    pair_queries: int


#: Default ``step`` of :func:`random_walk` [rad or m] (see the module docstring).
DEFAULT_STEP = 1.0
#: Default ``max_steps`` of :func:`random_walk` (segments).
DEFAULT_MAX_STEPS = 1_000_000


def random_walk(world, start, in_goal: Callable[[np.ndarray], bool], checker: PathChecker | None = None,
                rng: np.random.Generator | int | None = None, max_steps: int = DEFAULT_MAX_STEPS, *,
                step: float = DEFAULT_STEP, time_limit: float | None = None,
                progress: Callable[[dict], None] | None = None, progress_interval: float = 10.0
                ) -> RandomWalkResult:
    """Random walk changing one DOF per step until ``in_goal`` (see module docstring).

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        start: start configuration (must pass the checker's vertex test).
        in_goal: predicate on a configuration (numpy array).
        checker: exact :class:`~ompl_exact.PathChecker` (None = a new one with default clearance).
        rng: ``numpy.random.Generator`` or seed (None = seed 0, deterministic).
        max_steps: largest number of segments tested, >= 0.
        step: largest change of one coordinate per step [rad or m], > 0.
        time_limit: seconds, > 0, or None.
        progress: optional callable receiving ``{"segments", "free", "colliding", "seconds"}``
            every ``progress_interval`` seconds [s, > 0] (long walks: 10^5 segments take minutes).

    Raises:
        InvalidConfigurationError: ``start`` is malformed, out of limits, or not free.
        InvalidArgumentError: a parameter out of range, or ``checker`` is not exact.
    """
    if checker is None:
        checker = PathChecker(world)
    if not isinstance(checker, PathChecker):
        raise InvalidArgumentError(f"random_walk needs an exact ompl_exact.PathChecker, got {type(checker).__name__}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 0:
        raise InvalidArgumentError(f"max_steps must be an integer >= 0, got {max_steps!r}")
    if isinstance(step, bool) or not isinstance(step, (int, float)) or not (step > 0 and math.isfinite(step)):
        raise InvalidArgumentError(f"step must be a finite number > 0 [rad or m], got {step!r}")
    if time_limit is not None and not (isinstance(time_limit, (int, float)) and time_limit > 0):
        raise InvalidArgumentError(f"time_limit must be > 0 seconds or None, got {time_limit!r}")
    if progress is not None and not callable(progress):
        raise InvalidArgumentError("progress must be a callable taking a dict, or None")
    if not (isinstance(progress_interval, (int, float)) and progress_interval > 0):
        raise InvalidArgumentError(f"progress_interval must be > 0 seconds, got {progress_interval!r}")
    if not callable(in_goal):
        raise InvalidArgumentError("in_goal must be a callable taking a configuration")
    if not isinstance(rng, np.random.Generator):
        rng = np.random.default_rng(0 if rng is None else rng)
    t0 = time.perf_counter()
    q = world.validate(start, "start").copy()
    r0 = checker.check([q])
    if not r0.free:
        raise InvalidConfigurationError(
            f"start configuration is in collision or within the clearance ({r0.pair[0]} / {r0.pair[1]})"
            if r0.pair else "start configuration is in collision")
    lo, hi = world.lower, world.upper
    path = [q]
    free = colliding = queries = 0
    reached = bool(in_goal(q))
    n = len(q)
    next_report = t0 + progress_interval
    while not reached and free + colliding < max_steps:
        now = time.perf_counter()
        if time_limit is not None and now - t0 > time_limit:
            break
        if progress is not None and now >= next_report:
            progress({"segments": free + colliding, "free": free, "colliding": colliding, "seconds": now - t0})
            next_report = now + progress_interval
        k = int(rng.integers(n))
        nxt = q.copy()
        nxt[k] = min(max(q[k] + rng.uniform(-step, step), lo[k]), hi[k])
        if nxt[k] == q[k]:
            continue
        r = checker.check([q, nxt])
        queries += r.stats.pair_queries
        if r.free:
            free += 1
            q = nxt
            path.append(q)
            reached = bool(in_goal(q))
        else:
            colliding += 1
    return RandomWalkResult(path, reached, free + colliding, free, colliding, time.perf_counter() - t0, queries)
