"""``ompl-exact check``: the exact checker and OMPL's discrete validator on the same random segments.

Prints verdict counts, the segments on which they disagree (with the exact checker's verified
witness) and ms per segment for each. The world is a built-in scene (``--scene``) or an
example-robot-data arm with demo obstacles (``--robot``, ``--obstacles``; :mod:`scenes.demo`). The
segments are drawn and timed by :mod:`ompl_exact_bench.segments`, the benchmark's own code.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ompl_exact.checker import SegmentChecker
from ompl_exact.distance import DEFAULT_BREAK_DISTANCE
from ompl_exact.errors import InvalidArgumentError

__all__ = ["add_arguments", "run", "MAX_CLEARANCE"]

#: Largest ``--clearance`` [m] accepted (a robot cell has nothing farther than this from everything).
MAX_CLEARANCE = 1.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``ompl-exact check`` (module docstring)."""
    parser.add_argument("--robot", default="ur5", help="example-robot-data arm (default ur5)")
    parser.add_argument("--obstacles", default="cage",
                        help="comma-separated demo obstacle sets: cage, wires, plate, torus, none (default cage)")
    parser.add_argument("--scene", help="use a built-in scene (or scene file) instead of --robot/--obstacles")
    parser.add_argument("--segments", type=int, default=200, help="number of random segments (default 200)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--clearance", type=float, default=1e-3, help="exact checker δ [m] (default 1e-3)")
    parser.add_argument("--resolution", type=float, default=0.01,
                        help="discrete validator resolution, fraction of the maximum extent (default 0.01)")
    parser.add_argument("--break-distance", type=float, default=DEFAULT_BREAK_DISTANCE,
                        help=f"coal traversal break distance [m] (default {DEFAULT_BREAK_DISTANCE})")


def _world(args):
    if args.scene:
        import scenes  # noqa: PLC0415 (the CLI imports the upper floors on use)
        return scenes.load(args.scene).world, f"scene {args.scene}"
    from scenes.demo import demo_world  # noqa: PLC0415
    return demo_world(args.robot, args.obstacles), f"{args.robot} with {args.obstacles}"


def run(args: argparse.Namespace, out=None) -> int:
    """Run ``ompl-exact check``; returns the exit code (module docstring)."""
    from ompl_exact_bench import segments as seg  # noqa: PLC0415 (the benchmark's segment sets and timers)

    out = out or sys.stdout
    if args.segments <= 0:
        raise InvalidArgumentError(f"--segments must be positive, got {args.segments}")
    if not 0 < args.resolution <= 1:
        raise InvalidArgumentError(f"--resolution must be in (0, 1], got {args.resolution}")
    # Endpoints are drawn at least this far from collision: a clearance of metres leaves no
    # free configuration in any scene, so it is bounded here rather than by a long search.
    if not 0 <= args.clearance <= MAX_CLEARANCE:
        raise InvalidArgumentError(f"--clearance must be in [0, {MAX_CLEARANCE:g}] m, got {args.clearance}")
    if not 0 <= args.seed < 2**63:
        raise InvalidArgumentError(f"--seed must be an integer in [0, 2**63), got {args.seed}")
    world, label = _world(args)
    segments = seg.random_segments(world, args.segments, np.random.default_rng(args.seed),
                                   endpoint_clearance=max(args.clearance, 1e-3))
    exact = seg.time_exact(world, segments, args.clearance, args.break_distance)
    discrete = seg.time_discrete(world, segments, args.resolution, 0.0)
    ex, di = exact["free"], discrete["free"]
    print(f"{label}: {len(segments)} random segments ({segments.kind})", file=out)
    print(f"{'':24}{'free':>8}{'colliding':>11}{'ms/segment (median)':>22}", file=out)
    print(f"{'exact δ=' + format(args.clearance, 'g'):24}{int(ex.sum()):>8}{int((~ex).sum()):>11}"
          f"{1e3 * np.median(exact['times']):>22.3f}", file=out)
    print(f"{'discrete ε=' + format(args.resolution, 'g'):24}{int(di.sum()):>8}{int((~di).sum()):>11}"
          f"{1e3 * np.median(discrete['times']):>22.3f}", file=out)
    missed = np.nonzero(di & ~ex)[0]
    stricter = np.nonzero(~di & ex)[0]
    print(f"disagreements: {len(missed)} segment(s) the discrete validator accepts but the exact checker "
          f"rejects, {len(stricter)} the other way round", file=out)
    if len(missed):
        chk = SegmentChecker(world, args.clearance, break_distance=args.break_distance)
        for i in missed[:10]:
            r = chk.check(segments.starts[i], segments.ends[i])
            d = world.distance(r.q).distance
            print(f"  segment {i}: {r.pair[0]} – {r.pair[1]} at t={r.t:.6f}, exact distance there "
                  f"{d * 1e3:.3f} mm", file=out)
    return 0
