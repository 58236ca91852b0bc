"""OMPL glue: the exact MotionValidator and a SimpleSetup factory.

Swap the exact checker into an existing ``og.SimpleSetup`` over a RealVector space whose
dimensions are the world's joints::

    si = ss.getSpaceInformation()
    si.setMotionValidator(ompl_exact.ExactMotionValidator(si, world))

or build everything with :func:`make_setup`.

Limits of the OMPL 2.0.1 Python bindings (nanobind) that shape this module:

* only the 2-argument ``checkMotion(s1, s2)`` reaches Python; the 3-argument ``lastValid``
  variant is forwarded to it and never filled (KPIECE's partial motions are lost, upstream PR
  ompl#1442). Use :meth:`SegmentChecker.last_free` directly when you need it.
* the validator must not keep a reference to the SpaceInformation: the SpaceInformation owns the
  validator, and a cycle through C++ makes nanobind report leaked instances at exit. Create the
  setup inside a function (or ``del`` it) for a clean interpreter exit.
* OMPL's built-in counters stay 0 for Python validators; ours are :attr:`valid_count` /
  :attr:`invalid_count`.

Thread safety: the validator's checker owns its mutable data and refuses concurrent calls
(:class:`~ompl_exact.errors.ConcurrentUseError`); give each planner running in its own thread its
own validator (validators of one world can run concurrently).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from .constants import DEFAULT_BREAK_DISTANCE, DEFAULT_CLEARANCE
from .errors import InvalidArgumentError, OmplExactError, UnknownNameError
from .path import PathChecker, PathResult

__all__ = ["ExactMotionValidator", "make_setup", "make_space", "state_to_array", "array_to_state",
           "VALIDATORS"]

_log = logging.getLogger("ompl_exact")

#: Names accepted by :func:`make_setup`.
VALIDATORS = ("exact", "discrete")


def state_to_array(state, n: int) -> np.ndarray:
    """Copy the first ``n`` coordinates of an OMPL RealVector state into a float array."""
    return np.array(state[0:n], dtype=float)


def array_to_state(si, q: np.ndarray):
    """A new OMPL state (allocated by ``si``) holding ``q``.

    Do not pass it to ``si.freeState``: the 2.0.1 bindings free it with its Python object
    (freeing it by hand is a double free).
    """
    s = si.allocState()
    for i, x in enumerate(np.asarray(q, dtype=float)):
        s[i] = float(x)
    return s


class ExactMotionValidator(ob.MotionValidator):
    """OMPL MotionValidator whose verdicts are proofs (see :class:`~ompl_exact.PathChecker`).

    Args:
        si: the SpaceInformation (RealVector space with one dimension per world joint).
        world: the :class:`~ompl_exact.CollisionWorld`, or an existing :class:`PathChecker`.
        clearance: δ in [m] (>= 0): a motion is accepted only when it is proven collision-free
            and every configuration evaluated on it is ≥ δ from collision (paper §3.1; with
            ``strict`` the whole motion keeps more than δ, paper §5). Ignored when a checker is given.
        strict, pair_clearance, break_distance, cache_size: checker settings, ignored when a
            checker is given (:class:`~ompl_exact.CheckerConfig`): ``pair_clearance`` maps
            (body, body) names to a δ in [m] for that pair; ``break_distance`` in [m] is coal's
            traversal break distance (larger = tighter bounds, slower on fine meshes);
            ``cache_size`` = segments whose partial work is kept (0 disables).
        max_pair_queries, max_seconds: work budget of each ``checkMotion`` call, in coal pair
            queries (an integer >= 1) and in wall time [s] (finite, > 0); None = unlimited (see
            :class:`~ompl_exact.CheckerConfig`, "Work budget"). Ignored when a checker is given.
            A motion whose check runs out of budget is *inconclusive* and is **rejected**
            (``checkMotion`` returns False: only a proof accepts a motion); its partial work
            stays in the checker's cache, so the same motion asked again resumes it (compiled
            core; the Python backend keeps nothing between calls and starts over).

    Attributes:
        valid_count, invalid_count: motions accepted / rejected (rejected ones include the
            inconclusive and the malformed ones).
        inconclusive_count: motions rejected because the work budget ran out before a verdict.
        error_count: motions rejected because the states were malformed (logged).
        last_result: the :class:`PathResult` of the latest call.
    """

    def __init__(self, si, world, clearance: float = DEFAULT_CLEARANCE, *, strict: bool = False,
                 pair_clearance: Mapping[tuple[str, str], float] | None = None,
                 break_distance: float = DEFAULT_BREAK_DISTANCE, cache_size: int = 1024,
                 max_pair_queries: int | None = None, max_seconds: float | None = None):
        super().__init__(si)
        if isinstance(world, PathChecker):
            self.checker = world
        else:
            self.checker = PathChecker(world, clearance, strict=strict, pair_clearance=pair_clearance,
                                       break_distance=break_distance, cache_size=cache_size,
                                       max_pair_queries=max_pair_queries, max_seconds=max_seconds)
        self._n = self.checker.world.nq
        dim = si.getStateDimension()
        if dim != self._n:
            raise InvalidArgumentError(
                f"state space has dimension {dim} but the world has {self._n} joints "
                f"({', '.join(self.checker.world.joint_names)})")
        self.valid_count = 0
        self.invalid_count = 0
        self.inconclusive_count = 0
        self.error_count = 0
        self.last_result: PathResult | None = None

    def checkMotion(self, s1, s2) -> bool:  # noqa: N802 (OMPL's name)
        n = self._n
        try:
            result = self.checker.check([np.array(s1[0:n], dtype=float), np.array(s2[0:n], dtype=float)])
        except OmplExactError as exc:
            # Rejecting is the safe answer; raising into C++ would abort the planner.
            self.error_count += 1
            self.invalid_count += 1
            _log.error("ExactMotionValidator: rejected a motion with malformed states: %s", exc)
            return False
        self.last_result = result
        if result.free:
            self.valid_count += 1
            return True
        if result.inconclusive:  # not proven free: rejected (the cache keeps the work done)
            self.inconclusive_count += 1
        self.invalid_count += 1
        return False


def _planning_bounds(world, lower, upper) -> tuple[np.ndarray, np.ndarray]:
    lo = world.lower if lower is None else world.validate(lower, "lower bound")
    hi = world.upper if upper is None else world.validate(upper, "upper bound")
    if np.any(lo >= hi):
        i = int(np.argmax(lo >= hi))
        raise InvalidArgumentError(f"planning bounds must satisfy lower < upper; joint {world.joint_names[i]}: "
                                   f"[{lo[i]}, {hi[i]}]")
    return lo, hi


def make_space(world, lower=None, upper=None) -> ob.RealVectorStateSpace:
    """A RealVector state space bounded by ``lower``/``upper`` (default: the world's joint limits).

    Custom bounds must lie within the joint limits (the motion bounds assume the limits hold).
    """
    lo, hi = _planning_bounds(world, lower, upper)
    space = ob.RealVectorStateSpace(world.nq)
    bounds = ob.RealVectorBounds(world.nq)
    for i, (low, high) in enumerate(zip(lo, hi)):
        bounds.setLow(i, float(low))
        bounds.setHigh(i, float(high))
    space.setBounds(bounds)
    return space


def make_setup(world, validator: str = "exact", *, resolution: float = 0.01, clearance: float = DEFAULT_CLEARANCE,
               lower=None, upper=None, strict: bool = False,
               pair_clearance: Mapping[tuple[str, str], float] | None = None,
               break_distance: float = DEFAULT_BREAK_DISTANCE, cache_size: int = 1024,
               max_pair_queries: int | None = None, max_seconds: float | None = None) -> og.SimpleSetup:
    """An ``og.SimpleSetup`` for ``world`` with the static checker and the chosen motion validator.

    Args:
        validator: ``"exact"`` (:class:`ExactMotionValidator`) or ``"discrete"`` (OMPL's
            DiscreteMotionValidator at ``resolution``).
        resolution: OMPL's state validity checking resolution, a fraction of the space's maximum
            extent (OMPL default 0.01); used by the discrete validator and by planners that
            discretise motions themselves.
        lower, upper: planning bounds in joint units ([rad] revolute, [m] prismatic; default:
            joint limits), within the joint limits.
        clearance: δ in [m]: valid states are farther than δ from collision (both validators),
            and the exact validator's clearance.
        strict, pair_clearance, break_distance, cache_size: exact checker settings (see
            :class:`ExactMotionValidator`; distances in [m]).
        max_pair_queries, max_seconds: the exact validator's work budget per motion (pair
            queries; wall time [s]; None = unlimited): a motion not decided within it is rejected
            (see :class:`ExactMotionValidator`).
    """
    if validator not in VALIDATORS:
        raise UnknownNameError("validator", validator, VALIDATORS)
    if not (isinstance(resolution, (int, float)) and 0 < resolution <= 1):
        raise InvalidArgumentError(f"resolution must be in (0, 1] (fraction of the maximum extent), got {resolution!r}")
    ss = og.SimpleSetup(make_space(world, lower, upper))
    # Valid states keep the same clearance the exact checker demands at the configurations it
    # evaluates, so a planner's milestones are never pseudo-collisions for its edges.
    static = world.static_checker(clearance)
    n = world.nq

    def is_valid(state) -> bool:
        return static(np.array(state[0:n], dtype=float))

    ss.setStateValidityChecker(is_valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(float(resolution))
    if validator == "exact":
        si.setMotionValidator(ExactMotionValidator(si, world, clearance, strict=strict,
                                                   pair_clearance=pair_clearance,
                                                   break_distance=break_distance, cache_size=cache_size,
                                                   max_pair_queries=max_pair_queries, max_seconds=max_seconds))
    return ss
