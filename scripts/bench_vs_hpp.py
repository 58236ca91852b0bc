"""Exact segment checker vs HPP's continuous validation (hpp-core 9.0.2: Dichotomy(robot, 0) and
Progressive(robot, 0.01)) on the same random segments of the same world, in one run: verdict
agreement (disagreements judged by an independent exact-distance judge) and ms per segment
(medians and means, free and colliding segments separately) with the ratios to ours.

HPP runs in its own virtual environment (a subprocess: its Pinocchio build must not meet ours).
Create it with `python3 -m venv DIR && DIR/bin/pip install hpp-core==9.0.2 hpp-python==9.0.2`,
or pass --create-hpp-venv. Method and verdict semantics: ompl_exact_bench/hpp/."""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from pathlib import Path

from ompl_exact.errors import OmplExactError
from ompl_exact_bench import hpp
from ompl_exact_bench.report import emit, environment


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenes", nargs="+", default=["cage", "machine-tool"], choices=list(hpp.SCENES),
                   help="scenes to compare (default: cage machine-tool)")
    p.add_argument("--n", type=int, default=200, help="segments per scene (default 200)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the segments (default 0)")
    p.add_argument("--wire-radius", type=float, default=0.003, help="cage wire radius [m] (default 0.003)")
    p.add_argument("--clearances", type=float, nargs="+", default=list(hpp.DEFAULT_CLEARANCES),
                   help="our δ values [m]; the first must be 0 (the reference verdict) (default: 0 0.001)")
    p.add_argument("--progressive-tolerance", type=float, default=0.01,
                   help="tolerance of HPP's Progressive validator [m] (default 0.01)")
    p.add_argument("--repeat", type=int, default=1,
                   help="time each segment this many times and keep the minimum (default 1)")
    p.add_argument("--hpp-venv", type=Path, default=None,
                   help=f"virtual environment with hpp-core/hpp-python {hpp.HPP_VERSION} "
                        f"(default: {hpp.DEFAULT_HPP_VENV})")
    p.add_argument("--create-hpp-venv", action="store_true",
                   help="create the HPP venv (pip install, minutes) if it does not exist")
    p.add_argument("--out", type=Path, help="also write the Markdown report here")
    args = p.parse_args(argv)
    if args.n <= 0:
        p.error(f"--n must be positive, got {args.n}")
    if args.repeat <= 0:
        p.error(f"--repeat must be positive, got {args.repeat}")
    venv_path = args.hpp_venv or hpp.DEFAULT_HPP_VENV
    try:
        if args.create_hpp_venv and not (Path(venv_path) / "bin" / "python").exists():
            venv = hpp.create_hpp_venv(venv_path)
        else:
            venv = hpp.find_hpp_venv(venv_path)
        env = environment()  # before the runs: the date the command started
        env["command"] = "PYTHONPATH=. " + shlex.join(
            [sys.executable, os.path.relpath(__file__), *(sys.argv[1:] if argv is None else argv)])
        validators = [("dichotomy", 0.0), ("progressive", args.progressive_tolerance)]
        results = []
        for scene in args.scenes:
            sys.stderr.write(f"{scene}:\n")
            results.append(hpp.compare(scene, args.n, args.seed, venv, clearances=args.clearances,
                                       validators=validators, wire_radius=args.wire_radius, repeat=args.repeat))
    except OmplExactError as exc:
        p.exit(2, f"{p.prog}: error: {exc}\n")
    emit(hpp.format_report(results, env), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
