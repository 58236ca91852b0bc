"""Planner parameters as a frozen, validated dataclass.

OMPL's parameter interface (``Planner.params()``) raises TypeError in the 2.0.1 Python bindings, so
the SBL planners take their parameters from :class:`ASBLConfig` instead. Every field states its
unit and valid range; :meth:`ASBLConfig.__post_init__` rejects anything else with
:class:`ompl_exact.InvalidArgumentError`. "c-space units" are the units of the configuration
coordinates (rad for revolute joints, m for prismatic ones); distances between configurations are
Euclidean, OMPL's RealVector metric.

Fields left at ``None`` are derived by ``planner.setup()`` from the state space (see
:meth:`ASBLConfig.resolve`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from ompl_exact.errors import InvalidArgumentError

__all__ = ["ASBLConfig", "ResolvedConfig", "PROJECTIONS", "AUDITS"]

#: Projection kinds for the density grid.
PROJECTIONS = ("first", "random")
#: Values of :attr:`ASBLConfig.audit`.
AUDITS = ("reuse", "fresh")


def _number(name: str, v, lo: float, hi: float, *, lo_open: bool = False, allow_none: bool = False) -> None:
    if v is None and allow_none:
        return
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InvalidArgumentError(f"{name} must be a finite number, got {v!r}")
    if (v <= lo if lo_open else v < lo) or v > hi:
        left = "(" if lo_open else "["
        raise InvalidArgumentError(f"{name} must be in {left}{lo:g}, {hi:g}], got {v!r}")


def _integer(name: str, v, lo: int, hi: int, *, allow_none: bool = False) -> None:
    if v is None and allow_none:
        return
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise InvalidArgumentError(f"{name} must be an integer in [{lo}, {hi}], got {v!r}")


@dataclass(frozen=True)
class ASBLConfig:
    """Parameters of :class:`planners.ASBL` and :class:`planners.SBL` (shared: the two differ only
    in their checker).

    Attributes:
        radius: ρ, the largest displacement of a new milestone from the one it expands
            [c-space units], > 0: it is drawn uniformly in the box of half-side ρ/√n around it
            (n = state dimension, so per-coordinate steps do not grow with the dimension);
            ``None`` = ``radius_fraction × maximum extent``.
        radius_fraction: ρ as a fraction of the space's maximum extent, in (0, 1].
        tries: k, draws per expansion; draw i uses radius ρ/i (adaptive shrinking), in [1, 1000].
        connect_distance: largest distance of a bridge between the two trees [c-space units], > 0;
            ``None`` = ``connect_fraction × maximum extent``.
        connect_fraction: bridge distance as a fraction of the maximum extent, in (0, 1]. Default
            0.35: with smaller bridges the trees must grow until within bridge distance, while a
            failed lazy bridge costs one path test (measurements: results/planner-defaults.md).
        projection: density-grid projection: ``"first"`` (the first ``projection_dims``
            coordinates, the proximal joints of an arm) or ``"random"`` (a random linear map).
        projection_dims: dimension of the projection, in [1, 16] and at most the state
            dimension; ``None`` = ``min(n, max(2, ceil(ln n)))`` (OMPL's default rule).
        cells_per_dim: grid cells along each projected axis over the projected joint-limit box,
            in [1, 100000] (OMPL uses 20).
        goal_sample_ratio: with sampleable goal regions, a new goal milestone is sampled while
            the number of goal samples drawn is below ``ratio × |goal tree|`` (OMPL SBL: 0.5),
            in [0, 1].
        clearance: δ [m], >= 0 (at most 1 m): the exact checker's clearance when the planner
            builds its checker, and the clearance of the audit.
        cache_size: segments kept by a checker the planner builds, in [0, 10^7].
        seed: seed of the planner's ``numpy.random.Generator``, in [0, 2^63); ``None`` = drawn
            from OMPL's RNG (``ompl.util.RNG.setSeed`` makes runs repeatable).
        log_every: seconds between progress lines on the ``planners`` logger (INFO) while
            solving (0 = none), in [0, 3600]; ``planner.progress`` is the callback alternative.
        audit: how A-SBL re-checks the path it returns (:mod:`planners.audit`): ``"reuse"``
            (default) — through its own exact checker, whose cached verdicts (keyed by the exact
            endpoint bytes) answer every segment it proved during planning and which checks any
            other segment now (:func:`planners.recheck`); ``"fresh"`` — a fresh exact checker
            without cache (:func:`planners.audit`), independent of the checker's cache too, at
            the cost of proving the path again (measured: results/planner-time-split.md). SBL's
            discrete checker has no proof to reuse: its paths always get the fresh audit.
    """

    radius: float | None = None
    radius_fraction: float = 0.15
    tries: int = 5
    connect_distance: float | None = None
    connect_fraction: float = 0.35
    projection: str = "first"
    projection_dims: int | None = None
    cells_per_dim: int = 20
    goal_sample_ratio: float = 0.5
    clearance: float = 1e-3
    cache_size: int = 1 << 16
    seed: int | None = None
    log_every: float = 0.0
    audit: str = "reuse"

    def __post_init__(self) -> None:
        _number("radius", self.radius, 0.0, math.inf, lo_open=True, allow_none=True)
        _number("radius_fraction", self.radius_fraction, 0.0, 1.0, lo_open=True)
        _integer("tries", self.tries, 1, 1000)
        _number("connect_distance", self.connect_distance, 0.0, math.inf, lo_open=True, allow_none=True)
        _number("connect_fraction", self.connect_fraction, 0.0, 1.0, lo_open=True)
        if self.projection not in PROJECTIONS:
            raise InvalidArgumentError(
                f"unknown projection {self.projection!r}; valid choices: {', '.join(PROJECTIONS)}")
        _integer("projection_dims", self.projection_dims, 1, 16, allow_none=True)
        _integer("cells_per_dim", self.cells_per_dim, 1, 100_000)
        _number("goal_sample_ratio", self.goal_sample_ratio, 0.0, 1.0)
        _number("clearance", self.clearance, 0.0, 1.0)
        _integer("cache_size", self.cache_size, 0, 10_000_000)
        _integer("seed", self.seed, 0, 2**63 - 1, allow_none=True)
        _number("log_every", self.log_every, 0.0, 3600.0)
        if self.audit not in AUDITS:
            raise InvalidArgumentError(f"unknown audit {self.audit!r}; valid choices: {', '.join(AUDITS)}")

    def replace(self, **changes) -> "ASBLConfig":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def as_dict(self) -> dict:
        return asdict(self)

    def resolve(self, dim: int, extent: float) -> "ResolvedConfig":
        """Concrete values for a state space of dimension ``dim`` and maximum extent ``extent``."""
        if dim < 1 or not (extent > 0 and math.isfinite(extent)):
            raise InvalidArgumentError(f"state space must have dimension >= 1 and a finite positive extent, "
                                       f"got dimension {dim}, extent {extent}")
        if self.projection_dims is not None and self.projection_dims > dim:
            raise InvalidArgumentError(
                f"projection_dims = {self.projection_dims} exceeds the state dimension {dim}")
        pdims = self.projection_dims or min(dim, max(2, math.ceil(math.log(dim))))
        return ResolvedConfig(
            radius=self.radius if self.radius is not None else self.radius_fraction * extent,
            connect_distance=(self.connect_distance if self.connect_distance is not None
                              else self.connect_fraction * extent),
            projection_dims=pdims,
            extent=extent,
        )


@dataclass(frozen=True)
class ResolvedConfig:
    """Values derived by ``setup()`` (c-space units)."""

    radius: float
    connect_distance: float
    projection_dims: int
    extent: float
