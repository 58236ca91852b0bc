"""Where a planning query spends its time, A-SBL vs SBL (edge checks, milestone checks, audit),
and the most any edge checker could speed SBL up on each scene (Amdahl's bound). Example::

    python scripts/planner_time_split.py --scenes cage cage-gun machine-tool workshop car-body \
        --resolution rule --out results/planner-time-split.md
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ompl import util as ou

from ompl_exact.errors import InvalidArgumentError
from ompl_exact_bench import report, time_split
from ompl_exact_bench.planners_compare import RULE_EPS


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenes", nargs="+", default=["cage", "workshop", "car-body"], help="built-in scenes")
    p.add_argument("--resolution", default="0.002",
                   help="SBL's ε, fraction of the maximum extent, or 'rule': the paper's ε rule per scene "
                        "(ompl_exact_bench.planners_compare.RULE_EPS)")
    p.add_argument("--clearance", type=float, default=1e-3, help="δ [m] for both planners (default 1e-3)")
    p.add_argument("--seeds", type=int, default=5, help="queries per planner and scene (default 5)")
    p.add_argument("--time", type=float, default=60.0, help="time limit per query [s] (default 60)")
    p.add_argument("--out", type=Path, help="also write the Markdown table here")
    args = p.parse_args(argv)
    if args.seeds < 1:
        raise InvalidArgumentError(f"--seeds must be >= 1, got {args.seeds}")
    if args.resolution == "rule":
        resolution = RULE_EPS
    else:
        try:
            resolution = float(args.resolution)
        except ValueError:
            resolution = math.nan
        if not 0 < resolution <= 1:
            raise InvalidArgumentError(f"--resolution must be in (0, 1] or 'rule', got {args.resolution!r}")
    ou.setLogLevel(ou.LOG_WARN)                     # one line per query from us, not OMPL's info
    result = time_split.measure(args.scenes, resolution, args.clearance, range(args.seeds), args.time,
                                progress=lambda line: print(line, file=sys.stderr))
    text = time_split.format_markdown(result, resolution, args.clearance, args.seeds)
    report.emit(text, args.out)
    return 0


if __name__ == "__main__":
    report.script_main(main, "planner_time_split")
