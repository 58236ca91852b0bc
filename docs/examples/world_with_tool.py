"""Build a world of your own: a robot from example-robot-data, a tool attached to its flange, a
thin wire and a plate; check segments exactly, and judge one independently.

    python docs/examples/world_with_tool.py
"""

from __future__ import annotations

import argparse
import math

import coal
import numpy as np

import ompl_exact


def rot_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--segments", type=int, default=50, help="random segments to check")
    args = parser.parse_args(argv)

    world = ompl_exact.CollisionWorld.from_robot("ur5")
    # A 20 cm rod of 1 cm radius carried on the flange, along the tool axis (placement in the
    # link frame: rotation, translation [m]). It is checked against the arm's own links too.
    world.attach("rod", coal.Cylinder(0.01, 0.2), "tool0", (np.eye(3), [0.0, 0.0, 0.1]))
    # A 3 mm wire (a capsule of 1.5 mm radius) and a 2 mm plate [m].
    world.add_obstacle("wire", coal.Capsule(0.0015, 1.2), (rot_x(math.pi / 2), [0.45, 0.0, 0.35]))
    world.add_obstacle("plate", coal.Box(0.6, 0.6, 0.002), [0.3, 0.0, -0.05])
    print(f"{world.nq} joints, {len(world.bodies)} bodies, {len(world.pairs)} collision pairs")

    rng = np.random.default_rng(0)
    segments = []
    while len(segments) < args.segments:
        qa, qb = world.random_configuration(rng), world.random_configuration(rng)
        if world.is_valid(qa, 1e-3) and world.is_valid(qb, 1e-3):
            segments.append((qa, qb))

    checker = ompl_exact.SegmentChecker(world, clearance=1e-3)        # δ = 1 mm
    results = checker.check_many(segments, threads=2)                  # one batch on 2 threads
    free = [r.free for r in results]
    print(f"{sum(free)} of {len(free)} segments proven free")
    hit = next((r for r in results if not r.free), None)
    if hit is not None:       # a witness: the pair is within its margin at configuration hit.q
        print(f"first colliding one: {hit.pair[0]} - {hit.pair[1]} at t={hit.t:.3f}, "
              f"distance < {1e3 * hit.distance_bound:.3f} mm there")
    if not any(free):
        return 1

    # The independent judge (coal's exact distances, dense near contact) on one free segment.
    qa, qb = segments[free.index(True)]
    judgement = ompl_exact.Judge(world, 2.5e-4).check(qa, qb)
    print(f"judge on a free segment: contact={judgement.collides}, "
          f"closest {1e3 * judgement.min_distance:.2f} mm")
    return 0 if not judgement.collides else 1


if __name__ == "__main__":
    raise SystemExit(main())
