"""How the hard-coded start/goal configurations of scenes/builtin.py were found (run once).

    python scripts/find_configs.py [scene ...] [--seed S]

For every arm scene: seeded rejection sampling of configurations whose tool lies in a target
region (e.g. outside the cage on the -x side), kept when collision-free with >= 5 mm clearance
(exact static check with a margin); among the first candidates the one with the largest exact
clearance is taken. A start/goal pair is accepted when the straight segment between them collides
(exact SegmentChecker). The printed literals are pasted into scenes/builtin.py. Deterministic for
a given seed, but it is not run at load time: loading uses the pasted values. A record of how
they were found, not library code: nothing imports it, and it is not installed.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
import pinocchio as pin

import scenes
from ompl_exact import SegmentChecker
from scenes.builtin import _CAR_ROBOTS
from scenes.meshes import welding_gun_tip
from scenes.spec import build_world

#: Clearance [m] every start/goal candidate keeps from everything (exact static check with a margin).
CLEARANCE = 0.005
#: Seed of the search that produced the literals in scenes/builtin.py.
SEED = 20260512


def world_of(name: str, drop_tools: bool = False, **opts):
    spec = scenes.builtin_spec(name, **opts)
    if drop_tools:
        for r in spec.get("robots", []):
            r.pop("tools", None)
    world, lo, hi = build_world(spec, f"search {name}")
    return world, lo, hi


class Frames:
    def __init__(self, world):
        self.model = world.model
        self.data = self.model.createData()

    def position(self, q, frame: str, point=(0.0, 0.0, 0.0)) -> np.ndarray:
        fid = self.model.getFrameId(frame)
        pin.forwardKinematics(self.model, self.data, q)
        M = pin.updateFramePlacement(self.model, self.data, fid)
        return np.asarray(M.rotation) @ np.asarray(point) + np.asarray(M.translation)


def candidates(world, sample, accept, rng, want: int = 20, max_tries: int = 400_000):
    """Up to ``want`` collision-free configurations with clearance, best clearance first."""
    static = world.static_checker()
    found = []
    for _ in range(max_tries):
        q = sample(rng)
        if not accept(q) or not static(q):
            continue
        if not world.is_valid(q, CLEARANCE):
            continue
        found.append(q)
        if len(found) >= want:
            break
    # Rank by the exact clearance to everything but the floor (the shoulder's fixed 2.5-4 cm
    # above the floor would otherwise tie every candidate).
    keep = [k for k, (a, b) in enumerate(world.pairs) if not {"floor", "pedestal"} & {a, b}]
    scored = sorted(((float(np.min(world.pair_distances(q)[keep])), i) for i, q in enumerate(found)),
                    reverse=True)
    return [(found[i], d) for d, i in scored]


def arm_sampler(pan_centre: float, pan_spread: float, lift=(-2.2, 0.4), elbow=(-2.2, 2.2)):
    def sample(rng):
        return np.array([
            pan_centre + rng.uniform(-pan_spread, pan_spread),
            rng.uniform(*lift), rng.uniform(*elbow),
            rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi)])
    return sample


def wrap(q):
    return (np.asarray(q) + np.pi) % (2 * np.pi) - np.pi


def pair(world, starts, goals):
    checker = SegmentChecker(world, 1e-3)
    for (qs, ds) in starts:
        for (qg, dg) in goals:
            r = checker.check(qs, qg)
            if not r.free:
                return qs, qg, ds, dg, r.pair
    raise RuntimeError("no colliding start/goal pair found")


def report(name, qs, qg, extra=""):
    print(f"# {name} {extra}")
    print(f"{name.upper().replace('-', '_')}_START = {[float(x) for x in qs]!r}")
    print(f"{name.upper().replace('-', '_')}_GOAL = {[float(x) for x in qg]!r}")
    sys.stdout.flush()


# ------------------------------------------------------------------------------ scenes
def find_cage(rng, **opts):
    world, lo, hi = world_of("cage", **opts)
    fr = Frames(world)
    half = 0.8

    def region(sign):
        # Only the wrist pokes out: the flange (tool0) outside, wrist 1 inside the wire plane.
        def accept(q):
            p = fr.position(q, "tool0")
            w = fr.position(q, "wrist_1_link")
            return (sign * p[0] > half + 0.06 and sign * w[0] < half - 0.08 and 0.3 < p[2] < 1.3
                    and abs(p[1]) < 0.5)
        return accept

    starts = candidates(world, arm_sampler(np.pi, 0.4), region(-1), rng)
    starts = [(wrap(q), d) for q, d in starts]
    goals = candidates(world, arm_sampler(0.0, 0.4), region(+1), rng)
    qs, qg, ds, dg, p = pair(world, starts, goals)
    report("cage", qs, qg, f"clearance {ds:.4f} / {dg:.4f}, segment hits {p}")


def find_cage_gun(rng):

    world, lo, hi = world_of("cage-gun")
    fr = Frames(world)
    tip, _ = welding_gun_tip(0.3, 45.0, 0.01)

    def region(axis, sign):
        def accept(q):
            p = fr.position(q, "tool0", tip)
            w = fr.position(q, "tool0")
            return sign * p[axis] > 0.6 + 0.12 and sign * w[axis] < 0.6 - 0.05 and 0.25 < p[2] < 1.0
        return accept

    starts = candidates(world, arm_sampler(np.pi, 0.5, lift=(-2.0, 0.2)), region(0, -1), rng)
    starts = [(wrap(q), d) for q, d in starts]
    goals = candidates(world, arm_sampler(np.pi / 2, 0.5, lift=(-2.0, 0.2)), region(1, +1), rng)
    qs, qg, ds, dg, p = pair(world, starts, goals)
    report("cage-gun", qs, qg, f"clearance {ds:.4f} / {dg:.4f}, segment hits {p}")


def find_thin_rod(rng):
    world, lo, hi = world_of("thin-rod")
    bare, _, _ = world_of("thin-rod", drop_tools=True)
    fr = Frames(world)

    def region(sign):
        # Rod end between the table and the crossbar, on one side of the gate's centre line.
        def accept(q):
            e = fr.position(q, "tool0", (0.0, 0.0, 1.0))
            w = fr.position(q, "tool0")
            return (0.95 < e[0] < 1.4 and 0.15 < sign * e[1] < 0.6 and 0.85 < e[2] < 1.45
                    and w[0] < 0.6 and -0.2 < sign * w[1])
        return accept

    starts = candidates(world, arm_sampler(0.3, 0.6, lift=(-2.0, 0.0)), region(+1), rng, want=30)
    goals = candidates(world, arm_sampler(-0.3, 0.6, lift=(-2.0, 0.0)), region(-1), rng, want=30)
    with_rod = SegmentChecker(world, 1e-3)
    without = SegmentChecker(bare, 1e-3)
    for qs, ds in starts:
        for qg, dg in goals:
            r = with_rod.check(qs, qg)
            if r.free or "rod" not in r.pair:
                continue
            if without.check(qs, qg).free:
                report("thin-rod", qs, qg, f"clearance {ds:.4f} / {dg:.4f}, rod hits {r.pair}; arm alone free")
                return
    raise RuntimeError("thin-rod: no pair found")


def find_machine_tool(rng):

    world, lo, hi = world_of("machine-tool")
    fr = Frames(world)
    tip, _ = welding_gun_tip(0.3, 45.0, 0.01)

    def inside(q):
        p = fr.position(q, "tool0", tip)
        return 0.75 < p[0] < 1.15 and abs(p[1]) < 0.35 and 0.95 < p[2] < 1.35

    def outside(q):
        p = fr.position(q, "tool0", tip)
        return p[0] < 0.2 and 0.45 < p[1] < 0.9 and 0.6 < p[2] < 1.2

    starts = candidates(world, arm_sampler(0.0, 0.6, lift=(-2.0, 0.3)), inside, rng)
    goals = candidates(world, arm_sampler(np.pi / 2, 0.7, lift=(-2.0, 0.3)), outside, rng)
    qs, qg, ds, dg, p = pair(world, starts, goals)
    report("machine-tool", qs, qg, f"clearance {ds:.4f} / {dg:.4f}, segment hits {p}")


def find_workshop(rng):
    world, lo, hi = world_of("workshop")
    fr = Frames(world)

    def shelf(q):
        p = fr.position(q, "tool0")
        return p[1] > 1.12 and abs(p[0]) < 0.4 and 0.3 < p[2] < 1.6

    def lathe(q):
        p = fr.position(q, "tool0")
        return p[0] < -1.15 and abs(p[1]) < 0.5 and 0.7 < p[2] < 1.4

    starts = candidates(world, arm_sampler(np.pi / 2, 0.5), shelf, rng)
    goals = candidates(world, arm_sampler(np.pi, 0.5), lathe, rng)
    goals = [(wrap(q), d) for q, d in goals]
    qs, qg, ds, dg, p = pair(world, starts, goals)
    report("workshop", qs, qg, f"clearance {ds:.4f} / {dg:.4f}, segment hits {p}")


def find_car_body(rng):

    spec = scenes.builtin_spec("car-body")
    full, lo, hi = build_world(spec, "search car-body")
    robots = spec["robots"]
    starts, goals = [], []
    for k, rob in enumerate(robots):
        one = dict(spec, robots=[dict(rob, prefix="")], bounds={"lower": [-np.pi] * 6, "upper": [np.pi] * 6})
        world, _, _ = build_world(one, f"search car-body robot {k + 1}")
        fr = Frames(world)
        x0, y0 = _CAR_ROBOTS[k]
        side = np.sign(y0)

        # Start: tool at the lower side panel (the robot is at work on the car); goal: the front
        # pair over the hood, the others at the window line. All outside the shell, so the arms
        # only move in the open space around the car.
        def low(q, x0=x0, side=side, fr=fr):
            p = fr.position(q, "tool0")
            return abs(p[0] - x0) < 0.4 and 0.95 < side * p[1] < 1.1 and 0.5 < p[2] < 0.8

        def high(q, x0=x0, side=side, fr=fr):
            p = fr.position(q, "tool0")
            if x0 > 0.5:
                return 1.3 < p[0] < 1.9 and 0.35 < side * p[1] < 0.85 and 1.12 < p[2] < 1.4
            return abs(p[0] - x0) < 0.4 and 0.95 < side * p[1] < 1.1 and 1.1 < p[2] < 1.35

        s = candidates(world, arm_sampler(0.0, 0.9), low, rng, want=8)
        g = candidates(world, arm_sampler(0.0, 0.9), high, rng, want=8)
        starts.append(s)
        goals.append(g)
        print(f"# robot {k + 1}: {len(s)} starts, {len(g)} goals", flush=True)
    # Combine: first choice per arm, then fix arm-arm collisions by trying the next candidates.
    static = full.static_checker()
    best = None
    for attempt in range(200):
        pick = [rng.integers(len(c)) if attempt else 0 for c in starts]
        qs = np.concatenate([starts[k][pick[k]][0] for k in range(6)])
        pickg = [rng.integers(len(c)) if attempt else 0 for c in goals]
        qg = np.concatenate([goals[k][pickg[k]][0] for k in range(6)])
        if static(qs) and static(qg) and full.is_valid(qs, CLEARANCE) and full.is_valid(qg, CLEARANCE):
            r = SegmentChecker(full, 1e-3).check(qs, qg)
            if not r.free:
                best = (qs, qg, r.pair)
                break
    if best is None:
        raise RuntimeError("car-body: no combination")
    report("car-body", best[0], best[1], f"segment hits {best[2]}")


def find_table_scan(rng):
    """Tool low over the table between the objects: in front of the small cylinder at the start,
    behind the tall box and the large cylinder at the goal."""
    world, lo, hi = world_of("table-scan")
    fr = Frames(world)

    def region(x, y):
        def accept(q):
            p = fr.position(q, "tool0")
            return x[0] < p[0] < x[1] and y[0] < p[1] < y[1] and 0.06 < p[2] < 0.16
        return accept

    sample = arm_sampler(0.0, 1.2, lift=(-2.6, 0.0), elbow=(-2.6, 2.6))
    starts = candidates(world, sample, region((0.33, 0.5), (-0.2, -0.02)), rng, want=10)
    goals = candidates(world, sample, region((0.62, 0.78), (0.14, 0.3)), rng, want=10)
    qs, qg, ds, dg, p = pair(world, starts, goals)
    report("table-scan", qs, qg, f"clearance {ds:.4f} / {dg:.4f}, segment hits {p}")


FINDERS = {"cage": find_cage, "cage-gun": find_cage_gun, "thin-rod": find_thin_rod,
           "machine-tool": find_machine_tool, "workshop": find_workshop, "car-body": find_car_body,
           "table-scan": find_table_scan}



def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenes", nargs="*", metavar="SCENE",
                   help=f"scenes to search (default: all of {', '.join(FINDERS)})")
    p.add_argument("--seed", type=int, default=SEED, help=f"random seed (default {SEED}, the literals' seed)")
    args = p.parse_args(argv)
    unknown = [s for s in args.scenes if s not in FINDERS]
    if unknown:
        p.error(f"unknown scene {unknown[0]!r}; valid choices: {', '.join(FINDERS)}")
    for name in args.scenes or list(FINDERS):
        t = time.perf_counter()
        FINDERS[name](np.random.default_rng(args.seed))
        print(f"# {name}: {time.perf_counter() - t:.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
