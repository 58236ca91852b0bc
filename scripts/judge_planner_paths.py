"""Judge planners' returned paths independently of the certificate (ompl_exact.judge: coal's exact
distances, dense near contact): A-SBL, RRTConnect with the exact validator, and SBL at the
paper's ε rule, per Table 4 scene and seed (ompl_exact_bench.judge_paths). Example::

    python scripts/judge_planner_paths.py --seeds 5 --out results/judged-paths.md
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ompl import util as ou

from ompl_exact_bench import judge_paths, report

TABLE4 = ["cage", "cage-gun", "machine-tool", "workshop", "car-body"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenes", nargs="+", default=TABLE4, help="built-in scenes (default: Table 4's)")
    p.add_argument("--planners", nargs="+", default=list(judge_paths.PLANNERS),
                   help=f"from {', '.join(judge_paths.PLANNERS)} (default: all)")
    p.add_argument("--seeds", type=int, default=5, help="queries per planner and scene (default 5)")
    p.add_argument("--spacing", type=float, default=7.5e-4, help="judge's spacing near contact [m] (default 7.5e-4)")
    p.add_argument("--time", type=float, default=20.0, help="time limit per query [s] (default 20)")
    p.add_argument("--clearance", type=float, default=1e-3,
                   help="δ of the planners' checkers [m] (default 1e-3; the paper ran A-SBL at 0.01)")
    p.add_argument("--out", type=Path, help="also write the Markdown table here")
    args = p.parse_args(argv)
    if args.seeds < 1:
        p.error("--seeds must be >= 1")
    if not 0.0 <= args.clearance <= 1.0:
        p.error(f"--clearance must be in [0, 1] m, got {args.clearance}")
    ou.setLogLevel(ou.LOG_WARN)                     # one line per path from us, not OMPL's info
    results = judge_paths.judge_paths(args.scenes, args.planners, range(args.seeds), spacing=args.spacing,
                                      time_limit=args.time, clearance=args.clearance,
                                      progress=lambda line: print(line, file=sys.stderr))
    report.emit(judge_paths.markdown(results, args.spacing, args.clearance), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
