"""The paper's random-walk "planner" for the linkage scenes (§4.3).

From the start configuration, each step changes one degree of freedom, chosen uniformly, by a
uniform amount in ``[-step, step]`` (clipped to the joint limits); the segment to the new
configuration is checked by the exact checker and the walk moves there only if it is free. It stops
when ``in_goal(q)`` holds (e.g. the linkage has left the obstacles) or after ``max_steps``
segments. It works in the paper's linkage scenes because the expected radius of gyration of a
random chain grows like √n, so a random walk drifts out of the channels.

Several chains (``lattice-9``: nine 20-link chains, 180 DOF): the goal "every chain out" is a
conjunction, and a plain walk keeps moving the chains already out, which wander back in — the
chance that all of them are out *at once* falls geometrically with their number. ``active``
restricts the DOF choice to the DOFs still needed — with :class:`BodiesBelow`, the chains not yet
below the plane: each chain then leaves once and stays out (every step still changes a single
DOF, as the paper's walk; the paper does not say how it chose the DOF). By default the walk takes
``active`` from its goal when the goal offers one (a :class:`BodiesBelow` does), so
``random_walk(world, start, out_of_obstacles(world, bodies))`` is the Table 5 walk with nothing
else to set; ``active=None`` is the plain walk over all DOFs.

:func:`out_of_obstacles` builds the paper's goal for a linkage scene, "retract the linkage(s)
downward out of the obstacles" (§4.3): every link below the lowest point of every obstacle other
than the base plate, one group per chain.

The default step, 1 rad: the distal joints of a 20-link chain accept nearly all small moves, so
small steps mostly spend segments on joints that could move much further (the paper does not
give its step). The measurements behind both choices: results/planner-defaults.md.

Every segment of the returned path was proven free by the checker (the rejected ones are only
counted), so the path is certified under the checker's semantics. A segment the checker's work
budget leaves *inconclusive* is not a proof: the walk does not take that step (it is counted in
``inconclusive_segments``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ompl_exact.errors import InvalidArgumentError, InvalidConfigurationError
from ompl_exact.motion import point_weights
from ompl_exact.path import PathChecker

__all__ = ["RandomWalkResult", "random_walk", "BodiesBelow", "out_of_obstacles", "FROM_GOAL", "DEFAULT_STEP",
           "DEFAULT_MAX_STEPS", "HEIGHT_SLACK"]


@dataclass(frozen=True)
class RandomWalkResult:
    """Result of :func:`random_walk`.

    Attributes:
        path: visited configurations (start first), each consecutive pair a certified segment.
        reached: True when the last configuration satisfies ``in_goal``.
        segments: segments tested (free + colliding + inconclusive), the paper's "# segs.".
        free_segments, colliding_segments: their split.
        inconclusive_segments: segments the checker's work budget left undecided (not taken).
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
    inconclusive_segments: int = 0


#: [m] :class:`BodiesBelow` decides a group's side of the plane from its motion bound only when
#: the bound clears the plane by more than this: far above the rounding of a forward-kinematics
#: height (~1e-15 m per link), so that a placed group would give the same answer.
HEIGHT_SLACK = 1e-9

#: Default ``step`` of :func:`random_walk` [rad or m] (see the module docstring).
DEFAULT_STEP = 1.0
#: Default ``max_steps`` of :func:`random_walk` (segments).
DEFAULT_MAX_STEPS = 1_000_000
#: Default ``active`` of :func:`random_walk`: the goal's own ``active`` method when it has one
#: (:meth:`BodiesBelow.active`), else every DOF.
FROM_GOAL = "from_goal"


def random_walk(world, start, in_goal: Callable[[np.ndarray], bool], checker: PathChecker | None = None,
                rng: np.random.Generator | int | None = None, max_steps: int = DEFAULT_MAX_STEPS, *,
                step: float = DEFAULT_STEP, time_limit: float | None = None,
                progress: Callable[[dict], None] | None = None, progress_interval: float = 10.0,
                active: Callable[[np.ndarray], Sequence[int]] | str | None = FROM_GOAL) -> RandomWalkResult:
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
        active: ``q -> DOF indices`` the walk may change at ``q``, called at the start and after
            every accepted step (the walk stops when it returns no index); None = every DOF (the
            plain walk); :data:`FROM_GOAL` (default) = ``in_goal.active`` when ``in_goal`` has
            that method (a :class:`BodiesBelow`: only the chains not yet out move), else None.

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
    if isinstance(active, str):
        if active != FROM_GOAL:
            raise InvalidArgumentError(f"active must be a callable, None or {FROM_GOAL!r}, got {active!r}")
        active = getattr(in_goal, "active", None)
        active = active if callable(active) else None
    elif active is not None and not callable(active):
        raise InvalidArgumentError(f"active must be a callable, None or {FROM_GOAL!r}, got {active!r}")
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
    free = colliding = undecided = queries = 0
    reached = bool(in_goal(q))
    n = len(q)
    dofs = None if active is None else _dofs(active(q), n)
    next_report = t0 + progress_interval
    while not reached and free + colliding + undecided < max_steps and (dofs is None or len(dofs) > 0):
        now = time.perf_counter()
        if time_limit is not None and now - t0 > time_limit:
            break
        if progress is not None and now >= next_report:
            progress({"segments": free + colliding + undecided, "free": free, "colliding": colliding,
                      "seconds": now - t0})
            next_report = now + progress_interval
        k = int(rng.integers(n)) if dofs is None else int(dofs[rng.integers(len(dofs))])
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
            if active is not None and not reached:
                dofs = _dofs(active(q), n)
        elif r.inconclusive:  # not proven free: the step is not taken
            undecided += 1
        else:
            colliding += 1
    return RandomWalkResult(path, reached, free + colliding + undecided, free, colliding, time.perf_counter() - t0,
                            queries, undecided)


def _dofs(indices, n: int) -> np.ndarray:
    d = np.asarray(indices, dtype=np.int64).reshape(-1)
    if d.size > 1 and not (d[1:] > d[:-1]).all():  # BodiesBelow.active is sorted already (np.unique: ~30 us)
        d = np.unique(d)
    if d.size and (d[0] < 0 or d[-1] >= n):
        raise InvalidArgumentError(f"active() returned DOF indices outside [0, {n})")
    return d


class BodiesBelow:
    """Goal "every body of every group lies strictly below the plane z = ``z``" for a walk, with
    the DOFs still needed (:meth:`active`).

    The height test is exact for the checker's geometry, like :class:`scenes.GoalRegionSpec`:
    each body is inside the convex hull of its hull points dilated by a radius
    (:func:`ompl_exact.geometry.hull_points`), placed by forward kinematics
    (:meth:`CollisionWorld.placements`).

    Most calls place nothing. A group's top height ``h`` is evaluated at some configuration
    ``q_e`` and kept with it. At a later ``q``, ``|h(q) - h(q_e)| <= w_g · |q - q_e|``. Here
    ``w_g`` is the largest of the group's bodies' motion weights (:func:`ompl_exact.motion.point_weights`:
    no point of a body travels farther than ``w · |Δq|`` on the straight segment from ``q_e`` to
    ``q``, which lies within the limits), and a height changes no more than the points it is
    the top of. When that bound keeps ``h`` on the same side of the plane (with
    :data:`HEIGHT_SLACK` for rounding), the answer is unchanged and nothing is placed. Otherwise
    the group is placed at ``q``. On the lattice-9 walk the bound decides ~80 % of the accepted
    steps (a chain far above the plane stays above for many steps); placing a chain from Python
    costs ~0.4 ms, against ~1 ms for the checker's test of a walk segment.

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        groups: ``{name: [body names]}`` (e.g. one group per chain).
        z: plane height [m].

    A DOF moves a group when its joint is the parent joint of one of the group's bodies or an
    ancestor of it. :meth:`active` returns the DOFs that move no group already below (so those
    stay below) and move at least one group not yet below.

    Attributes:
        names: group names.
        z: plane height [m].
        moves: (groups, nq) bool, DOF moves group.
        heights: per group, its top height [m] at its last evaluation (``evaluated_at``).
        evaluated_at: (groups, nq) the configuration of each group's last evaluation.
        weights: (groups, nq) the groups' motion weights [m per rad or m per m].
        evaluations: groups placed so far (each costs a forward-kinematics call).
    """

    def __init__(self, world, groups: dict, z: float):
        from ompl_exact.geometry import hull_points  # noqa: PLC0415

        if not groups:
            raise InvalidArgumentError("BodiesBelow needs at least one group of bodies")
        if not (isinstance(z, (int, float)) and math.isfinite(z)):
            raise InvalidArgumentError(f"z must be a finite height [m], got {z!r}")
        self.world, self.z = world, float(z)
        self.names = list(groups)
        model = world.model
        by_name = {b.name: b for b in world.bodies}
        geoms = world.collision_model.geometryObjects
        self._index, self._points, self._radius, self._owner = [], [], [], []
        moves = np.zeros((len(self.names), world.nq), dtype=bool)
        for g, name in enumerate(self.names):
            idx, pts, rad, own = [], [], [], []
            for k, body in enumerate(groups[name]):
                if body not in by_name:
                    raise InvalidArgumentError(f"BodiesBelow: unknown body {body!r}")
                b = by_name[body]
                P, r = hull_points(geoms[b.index].geometry)
                P = np.asarray(P, dtype=float).reshape(-1, 3)
                idx.append(b.index)
                pts.append(P)
                rad.append(np.full(len(P), float(r)))
                own.append(np.full(len(P), k))
                j = b.joint
                while j > 0:
                    nq = model.nqs[j]
                    moves[g, model.idx_qs[j]:model.idx_qs[j] + nq] = True
                    j = model.parents[j]
            self._index.append(idx)
            self._points.append(np.concatenate(pts))
            self._radius.append(np.concatenate(rad))
            self._owner.append(np.concatenate(own))
        self.moves = moves                      # (groups, nq): DOF moves group
        self.weights = np.zeros((len(self.names), world.nq))
        for g in range(len(self.names)):
            for i in self._index[g]:
                P, r = world.hull(i)        # the same set as above, in its parent joint's frame
                self.weights[g] = np.maximum(self.weights[g], point_weights(model, int(geoms[i].parentJoint), P, r))
        self.heights = np.full(len(self.names), math.inf)
        self.evaluated_at = np.full((len(self.names), world.nq), np.nan)   # NaN: never evaluated
        self.evaluations = 0

    def _update(self, q: np.ndarray) -> None:
        # Validated first: the weights bound motion within the joint limits only.
        q = self.world.validate(q, "q")
        # Largest change of each group's height since its evaluation (class docstring); NaN for a
        # group never evaluated, and NaN fails both tests below.
        reach = np.einsum("gi,gi->g", self.weights, np.abs(q - self.evaluated_at))
        side = self.heights - self.z
        todo = np.flatnonzero(~((side - reach > HEIGHT_SLACK) | (side + reach < -HEIGHT_SLACK)))
        for g in todo:
            M = self.world.placements(q, self._index[g])
            rz = np.array([m.rotation[2] for m in M])
            tz = np.array([m.translation[2] for m in M])
            own = self._owner[g]
            z = np.einsum("ij,ij->i", self._points[g], rz[own]) + tz[own] + self._radius[g]
            self.heights[g] = float(z.max())
            self.evaluated_at[g] = q
        self.evaluations += len(todo)

    def below(self, q: np.ndarray) -> np.ndarray:
        """Per group: True when all its bodies are below the plane at ``q``."""
        self._update(q)
        return self.heights < self.z

    def __call__(self, q: np.ndarray) -> bool:
        """The goal: every group below the plane."""
        return bool(np.all(self.below(q)))

    def active(self, q: np.ndarray) -> np.ndarray:
        """DOF indices that move some group not yet below and no group already below."""
        done = self.below(q)
        needed = self.moves[~done].any(axis=0)
        frozen = self.moves[done].any(axis=0)
        return np.flatnonzero(needed & ~frozen)


def out_of_obstacles(world, bodies: Sequence[str], *, plate: str = "plate",
                     below_z: float | None = None) -> BodiesBelow:
    """The paper's Table 5 goal for a linkage scene (§4.3, "retract the linkage(s) downward out of
    the obstacles") as a :class:`BodiesBelow`.

    Every body in ``bodies`` lies strictly below ``below_z``; default: the lowest point of the
    static bodies other than ``plate`` (their hull points minus radius, world frame — an exact
    lower bound of their geometry). One group per chain: the body-name prefix before the last
    "/" (``"c3/link7"`` → chain ``"c3"``), so :meth:`BodiesBelow.active` freezes a chain once it
    is out. For a built-in linkage scene: ``out_of_obstacles(scene.world, scene.goal_region.bodies)``.

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        bodies: names of the moving bodies that must get out.
        plate: name of the static body the chains hang from (not an obstacle to leave).
        below_z: plane height [m], or None for the default above.

    Raises:
        InvalidArgumentError: no bodies, an unknown body, or no static body besides ``plate``.
    """
    if below_z is None:
        lows = []
        for b in world.bodies:
            if b.is_static and b.name != plate:
                P, r = world.hull(b.index)
                lows.append(float(np.min(np.asarray(P)[:, 2])) - float(r))
        if not lows:
            raise InvalidArgumentError(f"out_of_obstacles: no static body besides {plate!r} to get out of")
        below_z = min(lows)
    groups: dict[str, list[str]] = {}
    for name in bodies:
        groups.setdefault(name.rsplit("/", 1)[0] if "/" in name else "", []).append(name)
    return BodiesBelow(world, groups, below_z)
