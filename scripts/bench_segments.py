"""Exact checker vs OMPL's DiscreteMotionValidator on the same random segments (UR5 in a cage of
thin wires), all in one run: ms per segment (medians and means) for free and colliding segments,
missed collisions of each discrete resolution, coal queries per segment, and the ratios."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ompl_exact.distance import DEFAULT_BREAK_DISTANCE
from ompl_exact_bench import segments as bench
from ompl_exact_bench.report import emit


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--robot", default="ur5", help="example-robot-data arm (default: ur5)")
    p.add_argument("--wire-radius", type=float, default=0.003, help="cage wire radius [m] (default 0.003)")
    p.add_argument("--n", type=int, default=1000, help="number of segments (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--clearances", type=float, nargs="+", default=[1e-3, 1e-2], help="exact δ values [m]")
    p.add_argument("--resolutions", type=float, nargs="+",
                   default=[0.05, 0.02, 0.01, 0.005, 0.002, 0.001, 0.0005, 0.0002, 0.0001],
                   help="discrete resolutions (fraction of the space's maximum extent)")
    p.add_argument("--break-distance", type=float, default=DEFAULT_BREAK_DISTANCE,
                   help="coal traversal break distance [m]")
    p.add_argument("--backends", nargs="+", default=["compiled", "python"], choices=["compiled", "python"],
                   help="exact checker backends to time (default: both)")
    p.add_argument("--statics", nargs="+", default=list(bench.STATIC_CHECKS), choices=list(bench.STATIC_CHECKS),
                   help="static checks for the discrete validator (default: both)")
    p.add_argument("--out", type=Path, help="also write the Markdown report here")
    args = p.parse_args(argv)
    if args.n <= 0:
        p.error(f"--n must be positive, got {args.n}")
    world = bench.cage_world(args.robot, args.wire_radius)
    segs = bench.random_segments(world, args.n, np.random.default_rng(args.seed))
    label = f"{args.robot} in a cage of {args.wire_radius * 1e3:g} mm wires, seed {args.seed}"
    result = bench.run(world, label, segs, args.clearances, args.resolutions, args.break_distance,
                       backends=args.backends, statics=args.statics)
    emit(bench.format_report(result), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
