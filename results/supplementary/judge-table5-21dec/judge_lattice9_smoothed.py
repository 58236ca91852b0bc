"""Table 5's lattice-9 run 0 smoothed (20,000 steps, as bench.smoothing), then its segments judged
by ompl_exact.judge (independent of the certificate). Usage: python judge_lattice9_smoothed.py LO HI
(segments [LO, HI) of the smoothed path; the run used 0 413 and 413 825 in two processes)."""
import sys, time, numpy as np, os
import planners
from ompl_exact import Judge
from ompl_exact.path import PathChecker
from bench.executors import item_rng
from scenes import load
scene = load("lattice-9"); world = scene.world
out = "/tmp/sm3/lattice-9-smoothed.npy"
if not os.path.exists(out):
    walk_file = "/tmp/sm/lattice-9.npy"  # the run read this saved copy of the walk computed below
    if os.path.exists(walk_file):
        P = list(np.load(walk_file))
    else:
        from bench.smoothing import out_of_obstacles
        P = planners.random_walk(world, scene.start, out_of_obstacles(scene), PathChecker(world, 1e-3),
                                 rng=item_rng(0, "smoothing", "lattice-9", 0, "walk")).path
    t = time.perf_counter()
    sm = planners.smooth(P, PathChecker(world, 1e-3), 20000, rng=item_rng(0, "smoothing", "lattice-9", 0, "smooth"), patience=20000)
    print("smoothed", sm.steps, sm.shortcuts, f"sigma {sm.ratio:.3f}", len(sm.path), "vertices", f"{time.perf_counter()-t:.0f} s", flush=True)
    np.save(out, np.array(sm.path))
S = np.load(out)
judge = Judge(world, 2.5e-4)
print("pairs", len(judge.pairs), "segments", len(S) - 1, flush=True)
order = np.random.default_rng(0).permutation(len(S) - 1)
lo, hi = (int(sys.argv[1]), int(sys.argv[2])) if len(sys.argv) > 2 else (0, int(sys.argv[1]) if len(sys.argv) > 1 else len(S) - 1)
order = np.arange(len(S) - 1)[lo:hi]; n = len(order)
t = time.perf_counter(); samples = 0; closest = (np.inf, None, None); contact = 0
for c, k in enumerate(order):
    r = judge.check(S[k], S[k + 1])
    samples += r.samples
    contact += r.collides
    if r.min_distance < closest[0]: closest = (r.min_distance, r.pair, int(k))
    if (c + 1) % 50 == 0: print(f"  {c + 1} segments, {time.perf_counter() - t:.0f} s, contact {contact}, closest {closest[0]*1e3:.3f} mm", flush=True)
print(f"judged {n} of {len(S) - 1} segments: contact in {contact}; closest {closest[0]*1e3:.3f} mm {closest[1]} (segment {closest[2]}); {samples} samples; {time.perf_counter() - t:.0f} s", flush=True)
