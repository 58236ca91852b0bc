"""Usage: python judge_table5_runs.py SCENE N (the run: lattice 3, then tori 3).

Table 5 runs (bench.smoothing's trial: the walk's and smoother's defaults, same seeds), with the
walk path and the smoothed path judged by ompl_exact.judge (independent of the certificate)."""
import sys, time, numpy as np
import planners
from ompl_exact import Judge
from ompl_exact.path import PathChecker
from bench.executors import item_rng
from bench.smoothing import SMOOTH_STEPS
from bench.smoothing import out_of_obstacles
from scenes import load
name, n = sys.argv[1], int(sys.argv[2])
spacing = 2.5e-4
scene = load(name); world = scene.world
in_goal = out_of_obstacles(scene)
steps = SMOOTH_STEPS.get(name, 2000)
judge = Judge(world, spacing)
for i in range(n):
    walk = planners.random_walk(world, scene.start, in_goal, PathChecker(world, 1e-3), rng=item_rng(0, "smoothing", name, i, "walk"))
    sm = planners.smooth(walk.path, PathChecker(world, 1e-3), steps, rng=item_rng(0, "smoothing", name, i, "smooth"), patience=max(1, steps))
    print(name, i, "walk", walk.segments, "reached", walk.reached, "smoothed", sm.steps, "steps", sm.shortcuts, "shortcuts", f"sigma {sm.ratio:.3f}", len(sm.path), "vertices", flush=True)
    for label, path in (("walk", walk.path), ("smoothed", sm.path)):
        t = time.perf_counter()
        r = judge.path(path)
        print(f"  {label}: {'CONTACT' if r.collides else 'no contact'}; closest {r.min_distance * 1e3:.3f} mm {r.pair}; {r.samples} samples; {time.perf_counter() - t:.1f} s", flush=True)
