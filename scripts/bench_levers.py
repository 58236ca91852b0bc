"""Each speed lever of the compiled core switched off in turn, on the same segments in one run:
medians and means of free and colliding segments, and the ratio to the default (ompl_exact_bench.levers)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import scenes
from ompl_exact_bench import levers
from ompl_exact_bench import segments as seglib
from ompl_exact_bench.report import emit


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--scene", default="ur5-cage",
                   help="'ur5-cage' (UR5 in a 3 mm wire cage) or a built-in scene name (default ur5-cage)")
    p.add_argument("--walk", action="store_true",
                   help="segments of a one-joint random walk from the scene's start "
                        "(ompl_exact_bench.segments.walk_segments) instead of random segments (for cluttered scenes "
                        "such as car-body and lattice-9)")
    p.add_argument("--n", type=int, default=200, help="number of segments (default 200)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--repeats", type=int, default=3, help="runs per segment and variant; the minimum counts")
    p.add_argument("--variants", nargs="+", default=list(levers.VARIANTS), choices=list(levers.VARIANTS))
    p.add_argument("--out", type=Path, help="also write the Markdown report here")
    args = p.parse_args(argv)
    if args.n <= 0 or args.repeats <= 0:
        p.error("--n and --repeats must be positive")
    if args.scene == "ur5-cage":
        world, label = seglib.cage_world("ur5", 0.003), "UR5 in a cage of 3 mm wires"
    else:
        scene = scenes.load(args.scene)
        world, label = scene.world, f"scene {args.scene}"
    rng = np.random.default_rng(args.seed)
    if args.walk:
        if args.scene == "ur5-cage":
            p.error("--walk needs a built-in scene (it starts at the scene's start)")
        segs = seglib.walk_segments(world, scene.start, args.n, rng)
        label += ", one-joint walk segments"
    else:
        segs = seglib.random_segments(world, args.n, rng)
    result = levers.measure(world, list(zip(segs.starts, segs.ends)), variants=args.variants, repeats=args.repeats)
    emit(levers.format_report(f"{label}, seed {args.seed}", result), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
