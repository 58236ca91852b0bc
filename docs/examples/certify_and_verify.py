"""Certify a path from any planner, then replay the certificate with the independent verifier.

A path is a list of configurations (here: a straight line that hits the cage's wires, and a path
planned by A-SBL). ``ompl_exact.certify`` proves it free with a replayable certificate, or finds
its first collision; ``ompl_exact.verify`` re-derives every λ and η of the certificate with code
of its own. The certificate survives a JSON round trip (what ``ompl-exact certify --certificate``
writes and ``ompl-exact verify`` reads).

    python docs/examples/certify_and_verify.py
"""

from __future__ import annotations

import argparse

import numpy as np
from ompl import util as ou

import ompl_exact
import planners
import scenes


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--time", type=float, default=20.0, help="planning time limit [s]")
    args = parser.parse_args(argv)
    ou.setLogLevel(ou.LOG_WARN)
    scene = scenes.load("cage")
    world = scene.world

    # 1. Someone else's path: the straight line from start to goal. It collides: the certificate
    #    says where (segment, t, the two bodies), and the verifier confirms the witness.
    straight = [scene.start, scene.goal]
    cert = ompl_exact.certify(world, straight, clearance=1e-3)
    w = cert.witness
    print(f"straight line: free={cert.free}; first collision on segment {w.segment} at t={w.t:.3f}, "
          f"{w.pair[0]} - {w.pair[1]}")
    check = ompl_exact.verify(world, cert)
    print(f"  verify: ok={check.ok} (the witness holds)")

    # 2. A planned path: proven free; the certificate replays without search.
    ss = scene.make_setup("exact")
    ss.setPlanner(planners.ASBL(ss.getSpaceInformation(), config=planners.ASBLConfig(seed=1)))
    if not ss.solve(args.time) or not ss.haveExactSolutionPath():
        print("no solution within the time limit")
        return 1
    sol = ss.getSolutionPath()
    path = [np.array(sol.getState(i)[0:world.nq]) for i in range(sol.getStateCount())]
    cert = ompl_exact.certify(world, path, clearance=1e-3)
    again = ompl_exact.PathCertificate.from_json(cert.to_json())
    check = ompl_exact.verify(world, again)
    print(f"A-SBL path: {len(path) - 1} segments, free={cert.free}; verify: ok={check.ok}, "
          f"{check.entries} entries, clearance bound {1e3 * check.clearance_bound:.3f} mm")
    return 0 if (cert.free and check.ok) else 1


if __name__ == "__main__":
    raise SystemExit(main())
