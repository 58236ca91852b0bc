"""Usage: python judge_smoothed.py SCENE N [LO HI].

Table 5 runs as bench.smoothing's trial (the walk's and the smoother's defaults — vertex shortcuts
0.8 since 21 Dec —, seed 0, items 0..N-1); each smoothed path judged by ompl_exact.judge (the
world's pairs, 0.25 mm spacing; independent of the certificate). The walks are those judged on
21 Dec (judge-table5-21dec). With LO HI (lattice-9, N = 1): only segments [LO, HI) of run 0's
smoothed path, which is saved next to this script's working directory on first use."""
import os, sys, time, numpy as np
import planners
from ompl_exact import Judge
from ompl_exact.path import PathChecker
from bench.executors import item_rng
from bench.smoothing import SMOOTH_STEPS, out_of_obstacles
from scenes import load
name, n = sys.argv[1], int(sys.argv[2])
scene = load(name); world = scene.world
steps = SMOOTH_STEPS.get(name, 2000)
judge = Judge(world, 2.5e-4)
def smoothed(i):
    walk = planners.random_walk(world, scene.start, out_of_obstacles(scene), PathChecker(world, 1e-3),
                                rng=item_rng(0, "smoothing", name, i, "walk"))
    sm = planners.smooth(walk.path, PathChecker(world, 1e-3), steps, rng=item_rng(0, "smoothing", name, i, "smooth"),
                         patience=max(1, steps))
    print(name, i, "walk", walk.segments, "reached", walk.reached, "smoothed", sm.steps, "steps", sm.shortcuts,
          "shortcuts", f"sigma {sm.ratio:.4f}", len(sm.path) - 1, "segments", flush=True)
    return np.array(sm.path)
if len(sys.argv) > 4:
    lo, hi = int(sys.argv[3]), int(sys.argv[4])
    out = f"{name}-0-smoothed.npy"
    if not os.path.exists(out):
        np.save(out, smoothed(0))
    S = np.load(out)
    hi = min(hi, len(S) - 1)
    t = time.perf_counter(); samples = contact = 0; closest = (np.inf, None, None)
    for c, k in enumerate(range(lo, hi)):
        r = judge.check(S[k], S[k + 1])
        samples += r.samples; contact += r.collides
        if r.min_distance < closest[0]: closest = (r.min_distance, r.pair, k)
        if (c + 1) % 50 == 0: print(f"  {c + 1} segments, {time.perf_counter() - t:.0f} s, contact {contact}", flush=True)
    print(f"judged segments [{lo}, {hi}) of {len(S) - 1}: contact in {contact}; closest {closest[0] * 1e3:.3f} mm "
          f"{closest[1]} (segment {closest[2]}); {samples} samples; {time.perf_counter() - t:.0f} s", flush=True)
else:
    for i in range(n):
        S = smoothed(i)
        t = time.perf_counter(); r = judge.path(list(S))
        print(f"  smoothed: {'CONTACT' if r.collides else 'no contact'}; closest {r.min_distance * 1e3:.3f} mm {r.pair}; "
              f"{r.samples} samples; {time.perf_counter() - t:.1f} s", flush=True)
