"""Static checks (one configuration, every pair): the compiled core against ``pin.computeCollisions``.

Both sides test the same world, the same pairs and the same coal requests (security margin
``max(clearance, MIN_MARGIN)``, no GJK warm start), stop at the first colliding pair, and see the
same configurations in the same order: ````StaticChecker(world, c, backend="compiled")```` (body
boxes swept and pruned, then body capsules, then coal's traversal; the last colliding pair tried
first) and ``backend="python"`` = ``pin.computeCollisions(model, data, geometry_model,
geometry_data, q, stop_at_first_collision=True)`` over the world's pair list. Verdicts must be
equal (an inequality raises). Times are per configuration [ms], split into valid and invalid ones,
each the minimum over ``repeats`` passes.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ompl_exact.errors import InvalidArgumentError
from ompl_exact.static import StaticChecker

from .report import md_table

__all__ = ["StaticComparison", "compare", "format_report"]


@dataclass(frozen=True)
class StaticComparison:
    """Per-configuration times [ms] of both checkers on the same configurations."""

    label: str
    pairs: int
    valid: np.ndarray          # bool per configuration (equal on both sides)
    ours_ms: np.ndarray
    pinocchio_ms: np.ndarray


def _times(test, states: Sequence[np.ndarray], repeats: int) -> tuple[np.ndarray, np.ndarray]:
    best = np.full(len(states), np.inf)
    verdicts = np.zeros(len(states), dtype=bool)
    for _ in range(repeats):
        for i, q in enumerate(states):
            t0 = time.perf_counter()
            verdicts[i] = test(q)
            best[i] = min(best[i], time.perf_counter() - t0)
    return verdicts, best * 1e3


def compare(world, label: str, states: Sequence[np.ndarray], clearance: float = 0.0,
            repeats: int = 3) -> StaticComparison:
    """Time both static checkers on ``states`` (configurations inside the limits)."""
    if repeats < 1 or not len(states):
        raise InvalidArgumentError(f"need repeats >= 1 and at least one state, got {repeats} and {len(states)}")
    ours = StaticChecker(world, clearance, backend="compiled")
    pino = StaticChecker(world, clearance, backend="python")
    for q in states[:5]:  # warm-up (lazy builds, caches)
        ours(q), pino(q)
    v_ours, t_ours = _times(ours, states, repeats)
    v_pin, t_pin = _times(pino, states, repeats)
    bad = np.flatnonzero(v_ours != v_pin)
    if bad.size:
        raise AssertionError(f"{label}: verdicts differ at {bad.size} configurations (first: #{bad[0]})")
    return StaticComparison(label, len(world.pairs), v_ours, t_ours, t_pin)


def format_report(results: Sequence[StaticComparison]) -> str:

    rows = []
    for r in results:
        for kind, mask in (("valid", r.valid), ("invalid", ~r.valid)):
            if not mask.any():
                continue
            a, b = r.ours_ms[mask], r.pinocchio_ms[mask]
            rows.append([r.label, r.pairs, kind, int(mask.sum()), f"{np.median(a):.4f}", f"{np.median(b):.4f}",
                         f"{np.median(b) / np.median(a):.1f}×", f"{a.mean():.4f}", f"{b.mean():.4f}",
                         f"{b.mean() / a.mean():.1f}×"])
    return md_table(["world", "pairs", "states", "n", "ours med [ms]", "pin med [ms]", "speed-up (med)",
                     "ours mean [ms]", "pin mean [ms]", "speed-up (mean)"], rows)
