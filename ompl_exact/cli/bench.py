"""``ompl-exact bench``: the paper's experiments, from the benchmark package :mod:`ompl_exact_bench`.

The options and the runner are :mod:`ompl_exact_bench.run`'s (``ompl-exact bench list`` lists the
experiments); this module imports it on use, so the command line and the core load without the
benchmarks.
"""

from __future__ import annotations

import argparse

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``ompl-exact bench`` (:func:`ompl_exact_bench.run.add_arguments`)."""
    from ompl_exact_bench import run as bench  # noqa: PLC0415 (the CLI imports the upper floors on use)

    parser.description = bench.__doc__.split("\n\n")[0]
    bench.add_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Run ``ompl-exact bench``; returns the exit code (:func:`ompl_exact_bench.run.run`)."""
    from ompl_exact_bench import run as bench  # noqa: PLC0415

    return bench.run(args)
