"""Static checks (world.is_valid) through the compiled core vs pin.computeCollisions(...,
stop_at_first_collision=True) over the same pairs and requests, on configurations of built-in
scenes — half uniform in the limits, half the scene's start or goal moved by N(0, σ²) per joint
(σ = --sigma rad; uniform ones collide almost always in cluttered scenes) — valid and invalid
reported apart: medians, means and ratios (ompl_exact_bench.static)."""

from __future__ import annotations

import argparse
import sys

import numpy as np

import scenes
from ompl_exact_bench import static


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--scenes", nargs="+", default=["car-body", "lattice-9"], help="built-in scene names")
    p.add_argument("--n", type=int, default=300, help="random configurations per scene (default 300)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--sigma", type=float, default=0.1, help="perturbation of start/goal [rad] (default 0.1)")
    p.add_argument("--repeats", type=int, default=3, help="passes; the minimum per configuration counts")
    args = p.parse_args(argv)
    if args.n <= 0 or args.repeats <= 0:
        p.error("--n and --repeats must be positive")
    results = []
    for name in args.scenes:
        print(f"[{name}] loading", file=sys.stderr, flush=True)
        scene = scenes.load(name)
        world = scene.world
        rng = np.random.default_rng(args.seed)
        states = [world.random_configuration(rng) for _ in range(args.n // 2)]
        goal = scene.goal if scene.goal is not None else scene.goal_region.seed
        anchors = (np.asarray(scene.start, float), np.asarray(goal, float))
        while len(states) < args.n:
            q = anchors[len(states) % 2] + rng.normal(0.0, args.sigma, world.nq)
            states.append(np.clip(q, world.lower, world.upper))
        print(f"[{name}] timing {args.n} configurations x {args.repeats}", file=sys.stderr, flush=True)
        results.append(static.compare(world, name, states, repeats=args.repeats))
    print(static.format_report(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
