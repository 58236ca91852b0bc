"""Planners on top of the exact checker (paper §4.2–4.3).

* :class:`ASBL` — SBL with the exact :class:`~ompl_exact.PathChecker`: certified paths.
* :class:`SBL` — the same planner with fixed-resolution discrete checking (the baseline).
* :class:`ASBLConfig` — their parameters (frozen, validated).
* :func:`smooth` — randomized shortcut smoothing with a dynamic window, exact-certified.
* :func:`random_walk` — one-DOF-per-step random walk for the linkage scenes;
  :class:`BodiesBelow` — its goal "bodies below a plane" with the DOFs still needed;
  :func:`out_of_obstacles` — the paper's Table 5 goal for a linkage scene.
* :func:`audit` — independent re-check of a path with a fresh exact checker;
  :func:`recheck` — the same through a planner's own exact checker, reusing its proofs.
* :func:`run_query` — one certified planning query on a scene (:class:`QuerySettings`,
  :class:`QueryResult`): what ``ompl-exact plan`` runs (:mod:`planners.query`).
* :func:`read_path` — a path file from any planner: plan JSON, CSV, OMPL text (:mod:`planners.path_files`).

Both planners are ``ompl.base.Planner`` subclasses usable with ``og.SimpleSetup`` and
``ompl.tools.Benchmark``; see :mod:`planners.sbl` for the algorithm and the binding caveats.
The ``ompl-exact plan`` command is :mod:`ompl_exact.cli.plan`, a thin wrapper over :func:`run_query`.
"""

from .audit import AuditResult, audit, audit_settings, recheck
from .config import ASBLConfig
from .path_files import read_path
from .query import QueryResult, QuerySettings, run_query
from .random_walk import BodiesBelow, RandomWalkResult, out_of_obstacles, random_walk
from .sbl import ASBL, SBL, SBLCore, SBLStats
from .smoothing import SmoothResult, path_length, smooth

__all__ = [
    "ASBL",
    "SBL",
    "SBLCore",
    "SBLStats",
    "ASBLConfig",
    "smooth",
    "SmoothResult",
    "path_length",
    "random_walk",
    "BodiesBelow",
    "out_of_obstacles",
    "RandomWalkResult",
    "audit",
    "recheck",
    "audit_settings",
    "AuditResult",
    "run_query",
    "QuerySettings",
    "QueryResult",
    "read_path",
]
