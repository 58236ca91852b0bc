"""Counters of one SBL / A-SBL ``solve`` call (:attr:`planners.SBLCore.last_stats`)."""

from __future__ import annotations

from dataclasses import dataclass, fields

__all__ = ["SBLStats"]


@dataclass
class SBLStats:
    """Counters of the latest ``solve`` call (cumulative over the call only).

    Attributes:
        iterations: loop iterations (one expansion attempt each).
        milestones_start, milestones_goal: tree sizes at the end.
        samples: configurations drawn for expansion; samples_rejected: of them, invalid.
        expansions_failed: expansions where all k draws were invalid.
        goal_samples: goal milestones added.
        bridges: candidate paths tested (bridges closer than the connection distance, or goal
            milestones reached in single-tree mode).
        edges_tested: unchecked edges handed to the checker (with repetitions over path tests).
        edges_proven: edges marked safe.
        bridge_collisions, edge_collisions: colliding bridges / colliding tree edges found.
        transfers, nodes_transferred: subtree transfers through a bridge and their size.
        nodes_deleted: milestones deleted (single-tree mode, or below a rejected milestone).
        vertex_rejections: milestones the static prefilter accepted but the checker's vertex
            test rejected (deleted with their subtree; rare, borderline margins).
        inconclusive: path tests the checker's work budget left undecided (nothing removed, no
            path reported; :mod:`planners.lazy`).
        pair_queries, checked_points, probes: checker work in path tests (see ``CheckStats``).
        checker_seconds: wall time inside path tests.
        milestone_seconds: wall time of milestone validity tests.
        audit_seconds: wall time of the audit.
        seconds: wall time of the call.
        path_vertices: vertices of the returned path (0 = none).
    """

    iterations: int = 0
    milestones_start: int = 0
    milestones_goal: int = 0
    samples: int = 0
    samples_rejected: int = 0
    expansions_failed: int = 0
    goal_samples: int = 0
    bridges: int = 0
    edges_tested: int = 0
    edges_proven: int = 0
    bridge_collisions: int = 0
    edge_collisions: int = 0
    transfers: int = 0
    nodes_transferred: int = 0
    nodes_deleted: int = 0
    vertex_rejections: int = 0
    inconclusive: int = 0
    pair_queries: int = 0
    checked_points: int = 0
    probes: int = 0
    checker_seconds: float = 0.0
    milestone_seconds: float = 0.0
    audit_seconds: float = 0.0
    seconds: float = 0.0
    path_vertices: int = 0

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}
