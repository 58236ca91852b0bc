"""Judge Table 5's smoothed (and walk) paths independently of the certificate (ompl_exact.judge:
coal's exact distances, dense near contact), regenerating each run from the smoothing
experiment's seeds (ompl_exact_bench.judge_smoothing). Examples::

    python scripts/judge_smoothed_paths.py tori --runs 3
    python scripts/judge_smoothed_paths.py lattice --runs 3 --walks
    python scripts/judge_smoothed_paths.py lattice-9 --runs 1 --segments 0 180   # one slice per process
    python scripts/judge_smoothed_paths.py tori --runs 3 --param vertex_shortcuts=0   # the paper's smoother
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ompl_exact.errors import InvalidArgumentError
from ompl_exact_bench import judge_smoothing, report


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", help="linkage scene of Table 5 (tori, lattice, lattice-9)")
    p.add_argument("--runs", type=int, default=1, help="runs 0..N-1 of the experiment (default 1)")
    p.add_argument("--walks", action="store_true", help="judge the walk paths too")
    p.add_argument("--segments", nargs=2, type=int, metavar=("LO", "HI"), help="judge only segments [LO, HI)")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="smoothing-experiment parameter (JSON value), repeatable")
    p.add_argument("--spacing", type=float, default=judge_smoothing.DEFAULT_SPACING,
                   help=f"judge's spacing near contact [m] (default {judge_smoothing.DEFAULT_SPACING:g})")
    p.add_argument("--out", type=Path, help="also write the Markdown table here")
    args = p.parse_args(argv)
    params = {}
    for item in args.param:
        if "=" not in item:
            raise InvalidArgumentError(f"--param expects KEY=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        try:
            params[k.strip()] = json.loads(v)
        except json.JSONDecodeError:
            params[k.strip()] = v
    if not args.spacing > 0:
        raise InvalidArgumentError(f"--spacing must be > 0 m, got {args.spacing}")
    runs = judge_smoothing.judge_table5(args.scene, args.runs, walks=args.walks, params=params,
                                        segments=tuple(args.segments) if args.segments else None,
                                        spacing=args.spacing, progress=lambda line: print(line, file=sys.stderr))
    report.emit(judge_smoothing.markdown(runs, args.spacing), args.out)
    return 1 if any(r.contact for r in runs) else 0


if __name__ == "__main__":
    report.script_main(main, "judge_smoothed_paths")
