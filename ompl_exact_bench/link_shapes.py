"""Link representation and checking speed on the linkage scenes: the same smoothing run with the
links as surface meshes (``link_shape="prism"``, the paper's) and as the convex solids they bound
(``"convex"``, the scenes' default; :mod:`ompl_exact.linkage`).

One random walk (Table 5's: :func:`planners.random_walk` with its defaults, the paper's goal) on
the scene with convex links gives the path; :func:`planners.smooth` then shortens that same path
with a fresh exact checker on each representation, for a fixed number of steps, in alternating
rounds (the machine is shared: compare within a round). A path free for the solid links is free
for their surfaces, so both smoothers start from a valid path; their shortcuts and rejections
are reported, so that equal work is visible.
"""

from __future__ import annotations

import statistics
import time

from ompl_exact.errors import InvalidArgumentError

__all__ = ["SHAPES", "compare", "markdown"]

#: The two representations compared.
SHAPES = ("prism", "convex")


def compare(scene: str, steps: int, rounds: int = 2, seed: int = 0, clearance: float = 1e-3) -> list[dict]:
    """Rows ``{"round", "shape", "seconds", "shortcuts", "rejected", "pair_queries"}`` (smoothing
    time in [s]); ``scene`` a linkage scene (``tori``, ``lattice``, ``lattice-9``)."""
    import planners  # noqa: PLC0415
    import scenes  # noqa: PLC0415
    from ompl_exact.path import PathChecker  # noqa: PLC0415

    if "link_shape" not in scenes.options(scene):
        raise InvalidArgumentError(f"scene {scene!r} has no linkages; valid: tori, lattice, lattice-9")
    if steps < 1 or rounds < 1:
        raise InvalidArgumentError(f"steps and rounds must be >= 1, got {steps}, {rounds}")
    worlds = {shape: scenes.load(scene, link_shape=shape) for shape in SHAPES}
    convex = worlds["convex"]
    walk = planners.random_walk(convex.world, convex.start,
                                planners.out_of_obstacles(convex.world, convex.goal_region.bodies),
                                PathChecker(convex.world, clearance), rng=seed)
    rows = []
    for r in range(rounds):
        for shape in SHAPES:
            t = time.perf_counter()
            sm = planners.smooth(walk.path, PathChecker(worlds[shape].world, clearance), steps, rng=seed,
                                 patience=steps)
            rows.append({"round": r + 1, "shape": shape, "seconds": time.perf_counter() - t,
                         "shortcuts": sm.shortcuts, "rejected": sm.rejected, "pair_queries": sm.pair_queries,
                         "walk_segments": walk.segments})
    return rows


def markdown(scene: str, rows: list[dict]) -> str:
    """The rows as a table, with the prism/convex time ratio per round and its median."""
    out = [f"{scene}: smoothing the same walk path ({rows[0]['walk_segments']:,} walk segments)", "",
           "| round | links | smoothing s | shortcuts | rejected | pair queries |", "|---:|:---|---:|---:|---:|---:|"]
    for row in rows:
        out.append(f"| {row['round']} | {row['shape']} | {row['seconds']:.2f} | {row['shortcuts']:,} | "
                   f"{row['rejected']:,} | {row['pair_queries']:,} |")
    ratios = []
    for r in sorted({row["round"] for row in rows}):
        t = {row["shape"]: row["seconds"] for row in rows if row["round"] == r}
        ratios.append(t["prism"] / t["convex"])
    out += ["", "prism / convex time per round: " + ", ".join(f"{x:.2f}x" for x in ratios)
            + f" (median {statistics.median(ratios):.2f}x)"]
    return "\n".join(out) + "\n"
