"""Planners' returned paths judged independently of the certificate: does an independent dense
check find any returned path in collision? (results/judged-paths.md)

Per scene, planner and seed, one query is solved with the scene's SimpleSetup; the path the
planner returns (no smoothing, no simplification) is handed to :class:`ompl_exact.judge.Judge`,
which shares nothing with the exact checker but the world's Pinocchio/coal objects: its own crude
motion bound, coal's exact ``distance`` per pair, conservative advancement with ``spacing`` [m]
near contact. A judgement of *contact* means some sample had exact distance 0 or less; the
smallest distance seen is reported too ("closer than δ" is that other, weaker claim).

Planners: ``ASBL`` (exact checker), ``RRTConnect[exact]`` (OMPL's RRTConnect with the exact
validator) and ``SBL`` at the paper's ε rule (:data:`ompl_exact_bench.planners_compare.RULE_EPS`, discrete
checking: its paths are the ones that can be wrong).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ompl_exact.errors import UnknownNameError

__all__ = ["PLANNERS", "JudgedPath", "judge_paths", "markdown"]

#: Planner configurations :func:`judge_paths` knows.
PLANNERS = ("ASBL", "RRTConnect[exact]", "SBL")


@dataclass(frozen=True)
class JudgedPath:
    """One query's returned path and the judge's verdict on it.

    Attributes:
        scene, planner, seed: the query.
        solved: an exact solution was returned within the time limit.
        vertices: path vertices (0 when unsolved).
        contact: the judge found a sample at exact distance <= 0 (None when unsolved).
        min_distance: smallest exact distance the judge sampled [m] (None when unsolved).
        pair: the pair at that sample.
        judge_s: the judge's wall time [s].
    """

    scene: str
    planner: str
    seed: int
    solved: bool
    vertices: int = 0
    contact: bool | None = None
    min_distance: float | None = None
    pair: tuple[str, str] | None = None
    judge_s: float = 0.0


def _solve(scene, planner: str, seed: int, time_limit: float, clearance: float) -> list[np.ndarray] | None:
    from ompl import geometric as og  # noqa: PLC0415

    import planners  # noqa: PLC0415

    from .planners_compare import RULE_EPS  # noqa: PLC0415

    cfg = planners.ASBLConfig(seed=seed, clearance=clearance)
    if planner == "SBL":
        ss = scene.make_setup("discrete", resolution=RULE_EPS[scene.name], clearance=clearance)
        p = planners.SBL(ss.getSpaceInformation(), RULE_EPS[scene.name], config=cfg, world=scene.world)
    else:
        ss = scene.make_setup("exact", clearance=clearance)
        if planner == "ASBL":
            p = planners.ASBL(ss.getSpaceInformation(), config=cfg)
        else:
            p = og.RRTConnect(ss.getSpaceInformation())
    ss.setPlanner(p)
    ss.solve(time_limit)
    if not ss.haveExactSolutionPath():
        return None
    path = ss.getSolutionPath()
    n = scene.world.nq
    return [np.array(path.getState(i)[0:n], dtype=float) for i in range(path.getStateCount())]


def judge_paths(scene_names: Sequence[str], planner_names: Iterable[str] = PLANNERS, seeds: Iterable[int] = range(5),
                *, spacing: float = 7.5e-4, time_limit: float = 20.0, clearance: float = 1e-3,
                progress: Callable[[str], None] | None = None) -> list[JudgedPath]:
    """Solve and judge every (scene, planner, seed); see the module docstring.

    Args:
        scene_names: built-in scenes with a goal configuration (the Table 4 scenes).
        planner_names: from :data:`PLANNERS`.
        seeds: planner seeds.
        spacing: the judge's sample spacing near contact [m] (default: a quarter of the 3 mm wires).
        time_limit: per query [s].
        clearance: δ [m] of the planners' checkers.
        progress: optional callable receiving one line per judged path.

    Raises:
        UnknownNameError: an unknown planner (the valid choices are listed).
    """
    from ompl import util as ou  # noqa: PLC0415

    import scenes  # noqa: PLC0415
    from ompl_exact.judge import Judge  # noqa: PLC0415

    # OMPL honours one seed per process: RRTConnect's runs are repeatable as a sequence (same
    # scenes, planners and seeds in the same order), A-SBL's and SBL's by their own seeds.
    ou.RNG.setSeed(1)
    planner_names = list(planner_names)
    for name in planner_names:
        if name not in PLANNERS:
            raise UnknownNameError("planner", name, PLANNERS)
    seeds = list(seeds)
    out = []
    for scene_name in scene_names:
        scene = scenes.load(scene_name)
        judge = Judge(scene.world, spacing)
        for planner in planner_names:
            for seed in seeds:
                path = _solve(scene, planner, seed, time_limit, clearance)
                if path is None:
                    out.append(JudgedPath(scene_name, planner, seed, False))
                else:
                    t = time.perf_counter()
                    j = judge.path(path)
                    out.append(JudgedPath(scene_name, planner, seed, True, len(path), bool(j.collides),
                                          float(j.min_distance), j.pair, time.perf_counter() - t))
                if progress is not None:
                    r = out[-1]
                    progress(f"{scene_name} {planner} seed {seed}: " + (
                        "unsolved" if not r.solved else
                        f"{'CONTACT' if r.contact else 'no contact'}, min distance {1e3 * r.min_distance:.3f} mm "
                        f"({r.pair[0]} / {r.pair[1]}), judged in {r.judge_s:.1f} s"))
    return out


def markdown(results: Sequence[JudgedPath], spacing: float, clearance: float | None = None) -> str:
    """Per scene and planner: solved, paths in contact (judge), smallest distance [mm].

    ``clearance``: the planners' δ [m], stated in the text when given.
    """
    from . import report  # noqa: PLC0415

    rows, keys = [], []
    for r in results:
        if (r.scene, r.planner) not in keys:
            keys.append((r.scene, r.planner))
    for scene, planner in keys:
        rs = [r for r in results if (r.scene, r.planner) == (scene, planner)]
        solved = [r for r in rs if r.solved]
        rows.append([scene, planner, f"{len(solved)}/{len(rs)}",
                     f"{sum(bool(r.contact) for r in solved)}/{len(solved)}",
                     1e3 * min(r.min_distance for r in solved) if solved else None,
                     float(np.median([r.judge_s for r in solved])) if solved else None])
    return "\n".join([
        "# Returned paths judged independently of the certificate", "",
        f"`ompl_exact.judge.Judge` (coal's exact distances, conservative advancement, spacing {1e3 * spacing:g} mm "
        "near contact) on every returned path, unsmoothed. \"in contact\" = some sample at exact distance ≤ 0." +
        ("" if clearance is None else f" Planners' checkers at δ = {clearance:g} m."), "",
        report.md_table(["scene", "planner", "solved", "in contact (judge)", "smallest distance mm",
                         "judge s (median)"], rows)]) + "\n"
