"""Fresh interpreter to first exact verdict (import ompl_exact + UR5 world + checker + one
segment), in new processes of the given interpreter (e.g. a just-installed venv's python):
each phase in seconds, median over the runs (ompl_exact_bench.first_check)."""

from __future__ import annotations

import argparse
import statistics
import sys

from ompl_exact_bench import first_check


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--python", default=sys.executable, help="interpreter to measure (default: this one)")
    p.add_argument("--runs", type=int, default=5, help="fresh processes (default 5)")
    args = p.parse_args(argv)
    if args.runs <= 0:
        p.error("--runs must be positive")
    runs = [first_check.measure(args.python) for _ in range(args.runs)]
    print(f"{args.python}: {runs[0].module} (backend {runs[0].backend}), {args.runs} fresh processes "
          "(median [s], first run [s])")
    for name in ("import_s", "world_s", "check_s", "total_s", "process_s"):
        values = [getattr(r, name) for r in runs]
        print(f"  {name[:-2]:8s} {statistics.median(values):.3f}   first {values[0]:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
