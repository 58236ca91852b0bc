"""check_many on 1 and K threads, same batch, one run: throughput and the ratio to 1 thread, for
segments (SegmentChecker) and paths (PathChecker) of the UR5 in a 3 mm wire cage (ompl_exact_bench.threads)."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ompl_exact_bench import segments as seglib
from ompl_exact_bench import threads


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n", type=int, default=600, help="segments (default 600)")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="thread counts (default 1 2)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--repeats", type=int, default=3, help="runs per setting; the fastest counts (default 3)")
    args = p.parse_args(argv)
    if args.n <= 0 or args.repeats <= 0 or min(args.threads) < 1:
        p.error("--n, --repeats and --threads must be positive")
    world = seglib.cage_world("ur5", 0.003)
    segs = seglib.random_segments(world, args.n, np.random.default_rng(args.seed))
    runs = threads.measure(world, list(zip(segs.starts, segs.ends)), args.threads, repeats=args.repeats)
    print(f"UR5 in a cage of 3 mm wires, {args.n} random segments, seed {args.seed}, "
          f"{len(world.pairs)} pairs\n")
    print(threads.format_report(runs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
