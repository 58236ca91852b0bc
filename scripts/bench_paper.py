"""Re-run the paper's experiments (Tables 1-5, Fig. 5) and write JSON, CSV, Markdown tables with the
paper's numbers beside ours, PNG plots, OMPL benchmark logs and a Planner Arena database.

Same as ``ompl-exact bench``; for example ``python scripts/bench_paper.py all --workers 2 --out results``
or ``python scripts/bench_paper.py free-segments --scenes cage --n 100 --out /tmp/b``.
"""

from __future__ import annotations

import argparse
import sys

from ompl_exact.errors import OmplExactError
from ompl_exact_bench import run as bench_run


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    bench_run.add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return bench_run.run(args)
    except OmplExactError as exc:
        print(f"bench_paper: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
