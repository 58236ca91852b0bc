"""Run one planning query on a scene and certify the path: ``ompl-exact plan``.

    ompl-exact plan --scene cage --planner asbl --time 30 --seed 1 --smooth 200 \\
        --out path.json --html view.html
    ompl-exact plan --scene cell.scene --robot ur5 --start 0,-1.2,1.4,0,0,0 --goal 1.5,-1.2,1.4,0,0,0

A MoveIt ``.scene`` file holds obstacles only: ``--robot`` names the robot (at the origin) and
``--start``/``--goal`` are required; a TOML scene can include one as ``obstacles = [{ moveit =
"cell.scene" }]`` with its own robots, start and goal.

Planners: ``asbl`` (SBL with the exact checker), ``sbl`` (the same with discrete checking at
``--resolution``) and OMPL's geometric planners (``rrtconnect``, ``prm``, ``kpiece``, ...) with the
motion validator chosen by ``--validator`` (``exact``: :class:`~ompl_exact.ExactMotionValidator`;
``discrete``: OMPL's DiscreteMotionValidator at ``--resolution``). Whatever produced it, the path is
re-checked by a fresh exact checker (:func:`planners.audit`) before it counts as a solution, and
again after ``--smooth`` (the smoother certifies every shortcut with the exact checker). The query
itself is :func:`planners.query.run_query`; this command parses, prints and writes files.

Exit codes: 0 = certified exact solution; 1 = no solution (time-out, approximate solution,
planner crash); 2 = bad input (unknown scene/planner/validator, bad values, unwritable output
path; printed as one error line); 3 = invalid start or goal (INVALID_START / INVALID_GOAL);
4 = a path was returned but the exact checker rejects it (not certified).

``--out`` writes the query's JSON (``"schema": "ompl-exact/plan/1"``, its fields in
:mod:`planners.query`): ``path`` is the final (smoothed) path, ``raw_path`` the planner's.
``--certificate OUT.json`` writes the replayable certificate of ``path`` (:func:`ompl_exact.certify`;
check it with ``ompl-exact verify --scene NAME OUT.json``).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from ompl_exact.certify import certify
from ompl_exact.errors import InvalidArgumentError, UnknownNameError

from ._output import ProgressLines, check_writable, write_text

__all__ = ["add_arguments", "run", "EXIT_BAD_INPUT"]

EXIT_BAD_INPUT = 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``ompl-exact plan`` (see the module docstring)."""
    from planners.query import PLANNERS  # noqa: PLC0415 (the CLI imports the upper floors on use)

    parser.add_argument("--scene", required=True, metavar="NAME",
                        help="built-in scene name (see 'ompl-exact scenes'), scene file (.toml), or MoveIt "
                             ".scene file (then with --robot, --start and --goal)")
    parser.add_argument("--robot", default=None, metavar="NAME",
                        help="robot for a MoveIt .scene file, which holds obstacles only (an example-robot-data "
                             "name, standing at the origin)")
    parser.add_argument("--planner", default="asbl", metavar="NAME",
                        help=f"planner: {', '.join(PLANNERS)} (default asbl)")
    parser.add_argument("--validator", default=None, metavar="NAME",
                        help="motion validator of OMPL planners: exact (default) or discrete; asbl is always "
                             "exact, sbl always discrete")
    parser.add_argument("--resolution", type=float, default=0.01, metavar="EPS",
                        help="discrete checking resolution, fraction of the space's maximum extent "
                             "(OMPL's meaning; default 0.01)")
    parser.add_argument("--clearance", type=float, default=1e-3, metavar="DELTA",
                        help="exact checker clearance delta in metres (default 0.001)")
    parser.add_argument("--time", type=float, default=10.0, metavar="S", help="planning time limit in seconds")
    parser.add_argument("--seed", type=int, default=0, metavar="N", help="random seed (default 0)")
    parser.add_argument("--smooth", type=int, default=0, metavar="STEPS",
                        help="shortcut-smoothing steps after planning (default 0 = none)")
    parser.add_argument("--start", default=None, metavar="Q",
                        help="start configuration overriding the scene's, comma-separated")
    parser.add_argument("--goal", default=None, metavar="Q",
                        help="goal configuration overriding the scene's, comma-separated")
    parser.add_argument("--out", default=None, metavar="PATH.json", help="write the result as JSON")
    parser.add_argument("--html", default=None, metavar="VIEW.html",
                        help="write a self-contained HTML page animating the path")
    parser.add_argument("--certificate", default=None, metavar="OUT.json",
                        help="write the certificate of the returned path (ompl_exact.certify; replay with "
                             "ompl-exact verify)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def _check_args(args) -> None:
    """The options, named as the user typed them (:class:`planners.query.QuerySettings` checks the
    same values again in its own terms)."""
    from planners.query import PLANNERS, VALIDATORS  # noqa: PLC0415

    if args.planner not in PLANNERS:
        raise UnknownNameError("planner", args.planner, PLANNERS)
    if args.validator is not None and args.validator not in VALIDATORS:
        raise UnknownNameError("validator", args.validator, VALIDATORS)
    if args.planner == "asbl" and args.validator == "discrete":
        raise InvalidArgumentError("--planner asbl always checks exactly; use --planner sbl for discrete checking")
    if args.planner == "sbl" and args.validator == "exact":
        raise InvalidArgumentError("--planner sbl always checks discretely at --resolution; use --planner asbl "
                                   "for exact checking")
    if not (math.isfinite(args.time) and args.time > 0):
        raise InvalidArgumentError(f"--time must be a positive number of seconds, got {args.time!r}")
    if not (math.isfinite(args.resolution) and 0 < args.resolution <= 1):
        raise InvalidArgumentError(f"--resolution must be in (0, 1] (fraction of the maximum extent), "
                                   f"got {args.resolution!r}")
    if not (math.isfinite(args.clearance) and 0 <= args.clearance <= 1):
        raise InvalidArgumentError(f"--clearance must be in [0, 1] metres, got {args.clearance!r}")
    if args.seed < 0:
        raise InvalidArgumentError(f"--seed must be >= 0, got {args.seed}")
    if args.smooth < 0:
        raise InvalidArgumentError(f"--smooth must be >= 0 steps, got {args.smooth}")
    for opt in ("out", "html", "certificate"):
        check_writable(f"--{opt}", getattr(args, opt))


def _parse_numbers(text: str, what: str) -> list[float]:
    try:
        return [float(x) for x in text.replace(",", " ").split()]
    except ValueError:
        raise InvalidArgumentError(f"--{what} must be comma-separated numbers, got {text!r}") from None


def _parse_q(text: str, what: str, n: int) -> np.ndarray:
    try:
        q = np.array([float(x) for x in text.replace(",", " ").split()], dtype=float)
    except ValueError:
        raise InvalidArgumentError(f"--{what} must be {n} comma-separated numbers, got {text!r}") from None
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise InvalidArgumentError(f"--{what} must be {n} finite comma-separated numbers, got {text!r}")
    return q


def run(args) -> int:
    """Run ``ompl-exact plan``; returns the exit code (module docstring)."""
    t_start = time.perf_counter()
    _check_args(args)

    from ompl import util as ou  # noqa: PLC0415

    import scenes  # noqa: PLC0415 (heavy imports after the checks)
    from planners.query import QuerySettings, run_query  # noqa: PLC0415
    from scenes.view import write_view  # noqa: PLC0415

    if args.scene.lower().endswith(".scene"):
        # A MoveIt .scene holds obstacles only: the robot, start and goal come from the options.
        scene = scenes.load(args.scene, robot=args.robot, start=None if args.start is None else
                            _parse_numbers(args.start, "start"), goal=None if args.goal is None else
                            _parse_numbers(args.goal, "goal"))
    elif args.robot is not None:
        raise InvalidArgumentError("--robot applies to MoveIt .scene files only (a scene names its own robots)")
    else:
        scene = scenes.load(args.scene)
    n = scene.world.nq
    start = None if args.start is None else _parse_q(args.start, "start", n)
    goal = None if args.goal is None else _parse_q(args.goal, "goal", n)
    ou.setLogLevel(ou.LOG_ERROR if args.quiet else ou.LOG_WARN)
    settings = QuerySettings(planner=args.planner, validator=args.validator, resolution=args.resolution,
                             clearance=args.clearance, time_limit=args.time, seed=args.seed,
                             smooth_steps=args.smooth, start=None if start is None else tuple(start),
                             goal=None if goal is None else tuple(goal))
    say = ProgressLines(args.quiet, t_start)
    result = run_query(scene, settings, progress=None if args.quiet else say)

    lines = result.summary_lines()
    print("\n".join(lines))
    if args.out is not None:
        write_text("--out", args.out, result.to_json() + "\n")
    cert = None
    if args.certificate is not None:
        if result.path is None:
            say("no path returned: no certificate written")
        else:
            cert = certify(scene.world, result.path, args.clearance)
            write_text("--certificate", args.certificate, cert.to_json() + "\n")
            say(f"certificate written to {args.certificate} ({'free' if cert.free else 'colliding'})")
    if args.html is not None:
        configurations = result.path if result.path is not None else [np.array(result.document["settings"]["start"])]
        try:
            write_view(args.html, scene.world, configurations, f"{scene.name}: {args.planner}", "\n".join(lines),
                       certificate=cert)
        except OSError as exc:
            raise InvalidArgumentError(f"--html {args.html!r}: cannot write: {exc.strerror or exc}") from exc
    return result.exit_code
