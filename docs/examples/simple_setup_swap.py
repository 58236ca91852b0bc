"""Swap the exact motion validator into an existing og.SimpleSetup and plan on a built-in scene.

The setup below is what an OMPL program already has: a RealVector space over the robot's joints,
a state validity checker and OMPL's DiscreteMotionValidator. Two lines make its motion validation
exact; the planner is unchanged. Afterwards a fresh, cache-less exact checker re-checks the path.

    python docs/examples/simple_setup_swap.py
"""

from __future__ import annotations

import argparse

from ompl import geometric as og
from ompl import util as ou

import ompl_exact
import planners
import scenes


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scene", default="cage", help="built-in scene (default: cage, UR10 in 3 mm wires)")
    parser.add_argument("--time", type=float, default=20.0, help="planning time limit [s]")
    args = parser.parse_args(argv)
    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(1)

    scene = scenes.load(args.scene)
    # An existing setup: bounds, start, goal, static validity, OMPL's discrete motion validator.
    ss = scene.make_setup("discrete", resolution=0.01)

    # The swap: every motion the planner tests is now proven free, or rejected.
    si = ss.getSpaceInformation()
    si.setMotionValidator(ompl_exact.ExactMotionValidator(si, scene.world, clearance=1e-3))

    ss.setPlanner(og.RRTConnect(si))
    if not ss.solve(args.time) or not ss.haveExactSolutionPath():
        print("no solution within the time limit")
        return 1
    path = ss.getSolutionPath()
    n = scene.world.nq
    q = [list(path.getState(i)[0:n]) for i in range(path.getStateCount())]
    audit = planners.audit(scene.world, q, clearance=1e-3)     # fresh checker, no cache
    print(f"{args.scene}: {len(q) - 1} segments, certified by a fresh exact checker: {audit.valid}")
    return 0 if audit.valid else 1


if __name__ == "__main__":
    raise SystemExit(main())
