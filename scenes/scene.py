"""The :class:`Scene` (a world plus a planning problem) and goal regions as OMPL goals.

A scene is a :class:`~ompl_exact.CollisionWorld`, a start configuration, either a goal
configuration or a :class:`GoalRegionSpec`, the joint bounds used for planning, and metadata.
:meth:`Scene.make_goal` turns the goal into an OMPL goal: an ``ob.GoalState`` for goal
configurations, a :class:`RegionGoal` (a Python subclass of ``ob.GoalSampleableRegion``) for
regions. The OMPL 2.0.1 bindings forward ``distanceGoal``, ``isSatisfied``, ``sampleGoal`` and
``maxSampleCount`` overrides to Python, and ``og.RRTConnect`` / ``og.RRT`` / SimpleSetup use them
(tested in ``tests/test_scenes.py``); one binding detail shapes :class:`RegionGoal`: C++ planners
call ``GoalRegion::isSatisfied(state, &distance)``, which is not forwarded and tests
``distanceGoal(state) < threshold`` (strictly). The goal therefore uses the threshold
:data:`GOAL_THRESHOLD` and a ``distanceGoal`` that is exactly 0 inside the region and at least
the threshold outside, so the C++ test and the region predicate agree on every state.
"""

from __future__ import annotations

import logging
import math
import weakref
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob

from ompl_exact import CollisionWorld
from ompl_exact.errors import InvalidArgumentError, OmplExactError
from ompl_exact.geometry import hull_points

__all__ = ["Scene", "GoalRegionSpec", "RegionGoal", "GOAL_THRESHOLD"]

_log = logging.getLogger("scenes")

#: Threshold of :class:`RegionGoal` [m]; ``distanceGoal`` is 0 inside and >= this outside.
GOAL_THRESHOLD = 1e-9


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class GoalRegionSpec:
    """Goal region "every listed body lies below the plane z = ``below_z``" (world frame).

    The test is exact for the geometry the checker uses: each body is contained in the convex
    hull of its hull points dilated by a radius (``ompl_exact.geometry.hull_points``: mesh
    vertices, box corners, capsule axis + radius, ...), and the body is below the plane when the
    highest such point plus the radius is below it (computed from forward kinematics).

    Attributes:
        below_z: plane height [m].
        bodies: names of the bodies that must be below (default in files: every moving body).
        seed: a collision-free configuration inside the region (the documented goal state).
        spread: the sampler draws ``seed + uniform(-spread, spread)`` per joint [rad or m],
            clipped to the bounds, and keeps draws that are inside the region and collision-free.
    """

    below_z: float
    bodies: tuple[str, ...]
    seed: np.ndarray
    spread: float = 0.3

    def __post_init__(self) -> None:
        object.__setattr__(self, "seed", _frozen(self.seed))
        object.__setattr__(self, "bodies", tuple(self.bodies))

    def height(self, world: CollisionWorld, q: np.ndarray) -> float:
        """Highest point [m] of the listed bodies at ``q`` (exact upper bound of their geometry)."""
        return _evaluator(world, self.bodies).top(np.asarray(q, dtype=float))

    def contains(self, world: CollisionWorld, q: np.ndarray) -> bool:
        """True when every listed body lies strictly below ``z = below_z`` at ``q``."""
        return self.height(world, q) < self.below_z

    def distance(self, world: CollisionWorld, q: np.ndarray) -> float:
        """How far [m] the highest body point is above the plane; 0 inside the region."""
        return max(0.0, self.height(world, q) - self.below_z)

    def sample(self, world: CollisionWorld, rng: np.random.Generator, lower: np.ndarray,
               upper: np.ndarray, tries: int = 100, is_valid=None) -> np.ndarray:
        """A collision-free configuration inside the region (``seed`` if ``tries`` draws fail).

        Args:
            is_valid: static validity test ``q -> bool`` (default ``world.is_valid``).
        """
        valid = is_valid or world.is_valid
        for _ in range(tries):
            q = np.clip(self.seed + rng.uniform(-self.spread, self.spread, self.seed.shape), lower, upper)
            if self.contains(world, q) and valid(q):
                return q
        return np.array(self.seed)


class _Evaluator:
    """Highest point of a set of bodies at a configuration.

    Uses :meth:`CollisionWorld.placements` (the world's own Pinocchio data): a second
    ``pin.Data`` would cost ~470 MB and 0.6-2 s for the 180-DOF scene (Pinocchio allocates
    nv^3 derivative tensors).
    """

    def __init__(self, world: CollisionWorld, bodies: tuple[str, ...]):
        self.world = world
        self.revision = world.revision
        by_name = {b.name: b for b in world.bodies}
        geoms = world.collision_model.geometryObjects
        self.index = [by_name[name].index for name in bodies]
        points, owner, radius = [], [], []
        for k, i in enumerate(self.index):
            P, r = hull_points(geoms[i].geometry)   # geometry-local frame
            points.append(np.asarray(P, dtype=float).reshape(-1, 3))
            owner.append(np.full(len(points[-1]), k))
            radius.append(np.full(len(points[-1]), float(r)))
        # All hull points in one array: the height is one product per call (the walk of Table 5
        # evaluates it after every accepted step).
        self.points = np.concatenate(points)
        self.owner = np.concatenate(owner)
        self.radius = np.concatenate(radius)

    def top(self, q: np.ndarray) -> float:
        placements = self.world.placements(q, self.index)
        rz = np.array([M.rotation[2] for M in placements])       # rows z of R
        tz = np.array([M.translation[2] for M in placements])
        z = np.einsum("ij,ij->i", self.points, rz[self.owner]) + tz[self.owner] + self.radius
        return float(z.max())


_EVALUATORS: "weakref.WeakKeyDictionary[CollisionWorld, dict]" = weakref.WeakKeyDictionary()


def _evaluator(world: CollisionWorld, bodies: tuple[str, ...]) -> _Evaluator:
    per_world = _EVALUATORS.setdefault(world, {})
    ev = per_world.get(bodies)
    if ev is None or ev.revision != world.revision:
        ev = per_world[bodies] = _Evaluator(world, bodies)
    return ev


class RegionGoal(ob.GoalSampleableRegion):
    """OMPL goal for a :class:`GoalRegionSpec` (see the module docstring for the threshold).

    ``sampleGoal`` writes collision-free configurations inside the region (from
    :meth:`GoalRegionSpec.sample`), so bidirectional planners (RRTConnect, SBL) can root a goal
    tree there. Counters ``samples`` and ``distance_calls`` are for tests and statistics.
    """

    def __init__(self, si, scene: "Scene", seed: int = 0, max_samples: int = 1_000_000):
        super().__init__(si)
        self.setThreshold(GOAL_THRESHOLD)
        self._world = scene.world
        self._region = scene.goal_region
        self._lower = np.array(scene.lower)
        self._upper = np.array(scene.upper)
        self._n = scene.world.nq
        self._rng = np.random.default_rng(seed)
        self._max = int(max_samples)
        self.samples = 0
        self.distance_calls = 0

    def _q(self, state) -> np.ndarray:
        return np.array(state[0:self._n], dtype=float)

    # A Python exception must not cross into C++ (it would end the planner or the process):
    # a malformed state is simply not in the goal.
    def distanceGoal(self, state) -> float:  # noqa: N802 (OMPL's name)
        self.distance_calls += 1
        try:
            d = self._region.distance(self._world, self._q(state))
        except OmplExactError as exc:
            _log.error("RegionGoal.distanceGoal: %s", exc)
            return math.inf
        return 0.0 if d <= 0.0 else max(d, GOAL_THRESHOLD)

    def isSatisfied(self, state) -> bool:  # noqa: N802
        try:
            return self._region.contains(self._world, self._q(state))
        except OmplExactError as exc:
            _log.error("RegionGoal.isSatisfied: %s", exc)
            return False

    def sampleGoal(self, state) -> None:  # noqa: N802
        self.samples += 1
        q = self._region.sample(self._world, self._rng, self._lower, self._upper)
        for i, x in enumerate(q):
            state[i] = float(x)

    def maxSampleCount(self) -> int:  # noqa: N802
        return self._max


@dataclass(frozen=True, eq=False)
class Scene:
    """A world and a planning problem in it; build with :func:`scenes.load`.

    Attributes:
        name: scene name (``cage``, ... or the file's ``name``).
        description: one line; for built-in scenes it says which example-robot-data arm stands in
            for the paper's robot.
        paper: where the scene comes from in the paper (``"Fig. 6(a)"``), or "".
        world: the :class:`~ompl_exact.CollisionWorld` (do not modify it: build a new scene).
        start: start configuration (collision-free, inside the bounds).
        goal: goal configuration (arm scenes), or ``None``.
        goal_region: goal region (linkage scenes), or ``None``.
        lower, upper: joint bounds for planning (inside the world's joint limits).
        spec: the validated scene data (what :func:`scenes.export` writes).
    """

    name: str
    description: str
    paper: str
    world: CollisionWorld
    start: np.ndarray
    goal: np.ndarray | None
    goal_region: GoalRegionSpec | None
    lower: np.ndarray
    upper: np.ndarray
    spec: dict = field(repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        for k in ("start", "lower", "upper"):
            object.__setattr__(self, k, _frozen(getattr(self, k)))
        if self.goal is not None:
            object.__setattr__(self, "goal", _frozen(self.goal))
        if (self.goal is None) == (self.goal_region is None):
            raise InvalidArgumentError("a scene has exactly one of goal and goal_region")

    @property
    def figures(self) -> dict:
        """``dof``, ``bodies``, ``pairs``, ``obstacle_triangles``, ``robot_triangles``."""
        bodies = self.world.bodies
        return {
            "dof": self.world.nq,
            "bodies": len(bodies),
            "pairs": len(self.world.pairs),
            "obstacle_triangles": sum(b.triangles for b in bodies if b.owner is None),
            "robot_triangles": sum(b.triangles for b in bodies if b.owner is not None),
        }

    def in_goal(self, q: np.ndarray, tolerance: float = 1e-6) -> bool:
        """Whether ``q`` satisfies the goal: inside the region, or within ``tolerance`` (max-norm,
        [rad or m]) of the goal configuration."""
        q = np.asarray(q, dtype=float)
        if self.goal_region is not None:
            return self.goal_region.contains(self.world, q)
        return bool(np.max(np.abs(q - self.goal)) <= tolerance)

    def make_goal(self, si, seed: int = 0) -> ob.Goal:
        """The OMPL goal: ``ob.GoalState`` at :attr:`goal`, or a :class:`RegionGoal`.

        Args:
            si: the planner's SpaceInformation (RealVector space of dimension ``world.nq``).
            seed: seed of the region goal's sampler.
        """
        dim = si.getStateDimension()
        if dim != self.world.nq:
            raise InvalidArgumentError(f"state space has dimension {dim}, scene {self.name!r} has "
                                       f"{self.world.nq} joints")
        if self.goal_region is not None:
            return RegionGoal(si, self, seed)
        g = ob.GoalState(si)
        s = si.allocState()
        for i, x in enumerate(self.goal):
            s[i] = float(x)
        g.setState(s)        # copies; ``s`` is owned by Python (never si.freeState it)
        return g

    def make_setup(self, validator: str = "exact", **kwargs):
        """An ``og.SimpleSetup`` over the scene's bounds with start and goal set.

        ``validator`` and ``kwargs`` go to :func:`ompl_exact.make_setup`.
        """
        from ompl_exact import make_setup  # noqa: PLC0415 (keeps import of scenes light)
        from ompl_exact.validator import array_to_state  # noqa: PLC0415

        kwargs.setdefault("lower", self.lower)
        kwargs.setdefault("upper", self.upper)
        ss = make_setup(self.world, validator, **kwargs)
        si = ss.getSpaceInformation()
        ss.setStartState(array_to_state(si, self.start))
        ss.setGoal(self.make_goal(si))
        return ss

    def __repr__(self) -> str:
        f = self.figures
        return (f"Scene({self.name!r}, dof={f['dof']}, bodies={f['bodies']}, pairs={f['pairs']}, "
                f"obstacle_triangles={f['obstacle_triangles']})")
