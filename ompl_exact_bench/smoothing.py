"""Experiment ``smoothing`` (paper Table 5, §4.3): random walk out of the linkage scenes, then
randomized shortcut smoothing, both certified by the exact checker.

Per scene (``tori`` = Fig. 1, ``lattice`` = Fig. 8, ``lattice-9`` = the 180-DOF example (*)) and run:

1. :func:`planners.random_walk` from the scene's start (chains threaded through the obstacles),
   one DOF per step by at most ``step`` rad (default: the walk's own default), with a fresh exact
   :class:`~ompl_exact.PathChecker` (δ = ``clearance``), until the goal holds or ``max_segments``
   segments were tested — the paper's "# segs." counts free and colliding ones. ``goal``:

   * ``"obstacles"`` (default) — the paper's goal, "retract the linkage(s) downward out of the
     obstacles" (§4.3): every link below the lowest point of every obstacle other than the base
     plate (tori: z < 0.151 m, lattices: z < 0.245 m; :func:`out_of_obstacles`). In the paper the
     chains are attached *to* the base plate, so there is nothing below it to reach;
   * ``"scene"`` — the scene's goal region (every link below the base plate, through its holes:
     our scenes hang each chain from a joint 0.35 m below the plate). On ``lattice-9`` this
     makes each of the nine chains thread back down a 12 cm plate hole, a passage the paper's
     example does not have (the walk leaves the grids but not the plate; results/smoothing.md).

   ``freeze`` (default true, the walk's own default): the walk moves only the DOFs of chains not
   yet in the goal (:class:`planners.BodiesBelow`, :func:`planners.random_walk`'s ``active``
   taken from the goal): with nine chains a plain walk keeps moving the chains already out and
   they wander back in; false = the plain walk (``active=None``);
2. :func:`planners.smooth` on the walk's path (even when the goal was not reached, flagged) with
   another fresh checker, for exactly the paper's number of steps (10,000 / 2,000 / 20,000; no
   early stop), σ = length after / length before (c-space, Euclidean); ``vertex_shortcuts``
   (default: the smoother's own default) is the share of vertex-to-vertex shortcuts, 0 = the
   paper's smoother (every shortcut between two points drawn anywhere on the path);
3. optionally (``audit``) :func:`planners.audit` of the smoothed path with a third checker.

With ``time_limit`` unset the run is a pure function of the seed (no wall-clock decision).
"""

from __future__ import annotations

import math

import numpy as np

from ompl_exact.errors import InvalidArgumentError

from . import paper, report
from .executors import Task, item_rng
from .experiments import Experiment, load_scene, records

__all__ = ["EXPERIMENTS", "Smoothing", "run_trial", "walk_and_smooth", "SMOOTH_STEPS", "out_of_obstacles", "GOALS"]

#: Values of the ``goal`` parameter (module docstring).
GOALS = ("obstacles", "scene")

#: The paper's number of smoothing steps per scene.
SMOOTH_STEPS = {"tori": 10_000, "lattice": 2_000, "lattice-9": 20_000}


def out_of_obstacles(scene, below_z: float | None = None):
    """The paper's Table 5 goal for a linkage scene (:func:`planners.out_of_obstacles` on the
    scene's moving bodies); ``below_z`` overrides the plane. Needs a scene with a goal region."""
    import planners  # noqa: PLC0415

    if scene.goal_region is None:
        raise InvalidArgumentError(f"scene {scene.name!r} has no goal region (only linkage scenes do)")
    return planners.out_of_obstacles(scene.world, scene.goal_region.bodies, below_z=below_z)


def walk_and_smooth(name: str, params, seed: int, item: int, experiment: str = "smoothing"):
    """One run of the table: the walk of ``item`` and its smoothed path, from the trial's seeds.

    Args:
        name: a linkage scene's name (loaded with :func:`ompl_exact_bench.experiments.load_scene`).
        params: the experiment's resolved parameters (``Experiment.resolve_params``).
        seed: the experiment's base seed; ``item``: the run's index.

    Returns:
        ``(walk, smoothed, in_goal)``: :class:`planners.RandomWalkResult`,
        :class:`planners.SmoothResult` and the goal the walk was run to.
    """
    import planners  # noqa: PLC0415
    from ompl_exact.path import PathChecker  # noqa: PLC0415

    p = params
    scene = load_scene(name)
    world = scene.world
    clearance = float(p["clearance"])
    steps = int(p["smooth_steps"] if p["smooth_steps"] is not None else SMOOTH_STEPS.get(name, 2000))
    if p["goal"] == "obstacles":
        in_goal = out_of_obstacles(scene)
    else:   # the scene's region (below the plate), per chain so that "freeze" can apply
        in_goal = out_of_obstacles(scene, below_z=scene.goal_region.below_z)
    walk_args = {k: v for k, v in (("max_steps", p["max_segments"]), ("step", p["step"])) if v is not None}
    if not p["freeze"]:                 # the walk's default takes ``active`` from the goal
        walk_args["active"] = None
    walk = planners.random_walk(world, scene.start, in_goal, PathChecker(world, clearance),
                                rng=item_rng(seed, experiment, name, item, "walk"),
                                time_limit=p["time_limit"], **walk_args)
    smooth_args = {} if p.get("vertex_shortcuts") is None else {"vertex_shortcuts": p["vertex_shortcuts"]}
    sm = planners.smooth(walk.path, PathChecker(world, clearance), steps,
                         rng=item_rng(seed, experiment, name, item, "smooth"),
                         patience=max(1, steps), time_limit=p["time_limit"], **smooth_args)
    return walk, sm, in_goal


def run_trial(task: Task) -> list[dict]:
    import planners  # noqa: PLC0415

    p = task.params
    scene = load_scene(task.scene)
    world = scene.world
    clearance = float(p["clearance"])
    out = []
    for i in range(*task.items):
        walk, sm, in_goal = walk_and_smooth(task.scene, p, task.seed, i, task.experiment)
        audit = None
        if p["audit"] and len(sm.path) > 1:
            a = planners.audit(world, sm.path, clearance=clearance)
            audit = (bool(a.valid), a.seconds)
        out.append({"item": i, "data": {
            "walk_segments": walk.segments, "walk_free": walk.free_segments, "reached": bool(walk.reached),
            "walk_vertices": len(walk.path), "walk_pair_queries": walk.pair_queries,
            "smooth_steps": sm.steps, "shortcuts": sm.shortcuts, "rejected": sm.rejected, "stopped": sm.stopped,
            "length_before": sm.length_before, "length_after": sm.length_after, "sigma": sm.ratio,
            "smoothed_vertices": len(sm.path), "audit_valid": None if audit is None else audit[0],
            "goal_after_smoothing": bool(in_goal(sm.path[-1])), "below_plate": bool(scene.in_goal(sm.path[-1]))},
            "timing": {"walk_s": walk.seconds, "smooth_s": sm.seconds,
                       "audit_s": None if audit is None else audit[1]}})
    return out


class Smoothing(Experiment):
    def scene_names(self) -> list[str]:
        import scenes  # noqa: PLC0415

        return [s for s in scenes.names() if "goal_region" in scenes.builtin_spec(s)]

    def default_scenes(self) -> list[str]:
        return [s for s in ("tori", "lattice", "lattice-9") if s in self.scene_names()]

    def tiny_scenes(self) -> list[str]:
        return ["lattice"]

    def check_params(self, p: dict) -> None:
        m = p["max_segments"]
        if m is not None and not (isinstance(m, int) and m > 0):
            raise InvalidArgumentError(f"max_segments must be a positive integer or null, got {m!r}")
        st = p["step"]
        if st is not None and not (isinstance(st, (int, float)) and math.isfinite(st) and st > 0):
            raise InvalidArgumentError(f"step must be > 0 rad or null, got {st!r}")
        if not isinstance(p["freeze"], bool):
            raise InvalidArgumentError(f"freeze must be true or false, got {p['freeze']!r}")
        if p["goal"] not in GOALS:
            raise InvalidArgumentError(f"goal must be one of {', '.join(GOALS)}, got {p['goal']!r}")
        s = p["smooth_steps"]
        if s is not None and not (isinstance(s, int) and s >= 0):
            raise InvalidArgumentError(f"smooth_steps must be an integer >= 0 or null, got {s!r}")
        v = p.get("vertex_shortcuts")
        if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool) and 0 <= v <= 1):
            raise InvalidArgumentError(f"vertex_shortcuts must be a probability in [0, 1] or null, got {v!r}")
        t = p["time_limit"]
        if t is not None and not (isinstance(t, (int, float)) and t > 0):
            raise InvalidArgumentError(f"time_limit must be > 0 s or null, got {t!r}")

    def summarize(self, doc: dict) -> dict:
        out = {}
        for scene in doc["scenes"]:
            recs = records(doc, "main", scene)
            d = [r["data"] for r in recs]
            t = [r["timing"] for r in recs]
            mean = lambda xs: float(np.mean(xs)) if xs else None  # noqa: E731
            out[scene] = {
                "paper": load_scene(scene).paper, "runs": len(recs), "reached": sum(x["reached"] for x in d),
                "walk_segments": mean([x["walk_segments"] for x in d]), "walk_s": mean([x["walk_s"] for x in t]),
                "smooth_steps": mean([x["smooth_steps"] for x in d]), "smooth_s": mean([x["smooth_s"] for x in t]),
                "sigma": mean([x["sigma"] for x in d]), "shortcuts": mean([x["shortcuts"] for x in d]),
                "audit_valid": [x["audit_valid"] for x in d],
                "ms_per_walk_segment": report.ratio(1e3 * sum(x["walk_s"] for x in t),
                                                    sum(x["walk_segments"] for x in d)),
                "ms_per_smooth_step": report.ratio(1e3 * sum(x["smooth_s"] for x in t),
                                                   sum(x["smooth_steps"] for x in d)),
            }
        return out

    def write(self, doc: dict, out):
        s = doc["summary"]
        rows = []
        for scene, r in s.items():
            pr = paper.row(paper.TABLE5, r["paper"])
            rows.append([f"{scene} ({r['paper']})", f"{r['reached']}/{r['runs']}", r["walk_segments"], r["walk_s"],
                         r["smooth_steps"], r["smooth_s"], report.fmt(r["sigma"], pct=True),
                         pr["walk_segments"] if pr else None, pr["walk_s"] if pr else None,
                         pr["smooth_steps"] if pr else None, pr["smooth_s"] if pr else None,
                         f"{pr['sigma']}%" if pr else "–",
                         report.ratio(r["ms_per_walk_segment"], 1e3 * pr["walk_s"] / pr["walk_segments"])
                         if pr else None])
        p = doc["params"]
        from planners.random_walk import DEFAULT_MAX_STEPS, DEFAULT_STEP  # noqa: PLC0415
        from planners.smoothing import VERTEX_SHORTCUTS  # noqa: PLC0415

        step = p["step"] if p.get("step") is not None else DEFAULT_STEP
        most = p["max_segments"] if p.get("max_segments") is not None else DEFAULT_MAX_STEPS
        goal = {"obstacles": "every link below the lowest obstacle other than the base plate (the paper's "
                             "\"out of the obstacles\")",
                "scene": "every link below the base plate (the scene's goal region)"}[p.get("goal", "scene")]
        lines = [f"# {self.title}", "",
                 f"{doc['n']} run(s) per scene, seed {doc['seed']}; random walk: one DOF per step by ≤ {step:g} rad, "
                 f"at most {most:,} segments, goal: {goal}"
                 + ("; the walk moves only the chains not yet in the goal (`freeze`)" if p.get("freeze") else "")
                 + "; smoothing: the paper's number of steps unless set "
                 f"(`smooth_steps`={p['smooth_steps']}), vertex shortcuts "
                 + (f"{p['vertex_shortcuts']:g}" if p.get("vertex_shortcuts") is not None
                    else f"{VERTEX_SHORTCUTS:g} (the smoother's default)")
                 + f"; exact checker δ = {p['clearance']:g} m throughout. "
                 "σ = path length after smoothing / before.", "",
                 report.md_table(["scene (paper)", "goal reached", "walk # segs", "walk s", "smooth # steps",
                                  "smooth s", "σ", "paper # segs", "paper walk s", "paper # steps", "paper smooth s",
                                  "paper σ", "our/paper ms per segment"], rows), "",
                 "- ms per walk segment / per smoothing step: " + ", ".join(
                     f"{sc} {report.fmt(r['ms_per_walk_segment'])} / {report.fmt(r['ms_per_smooth_step'])}"
                     for sc, r in s.items()) + ".",
                 "- smoothed paths re-certified by a fresh exact checker: " + ", ".join(
                     f"{sc} {sum(1 for v in r['audit_valid'] if v)}/"
                     f"{len([v for v in r['audit_valid'] if v is not None])}"
                     for sc, r in s.items()) + "."]
        md = out / f"{self.name}.md"
        md.write_text("\n".join(lines) + "\n")
        csv_rows = [{"scene": sc, **{k: v for k, v in r.items() if k != "audit_valid"}} for sc, r in s.items()]
        return [md, report.write_csv(out / f"{self.name}.csv", csv_rows), self._plot(doc, out / f"{self.name}.png")]

    def _plot(self, doc, path):
        s = doc["summary"]
        names = list(s)
        fig, (ax1, ax2) = report.figure(1, 2, figsize=(10, 4))
        x = np.arange(len(names))
        pv = [paper.row(paper.TABLE5, s[n]["paper"]) for n in names]
        ax1.bar(x - 0.2, [s[n]["ms_per_walk_segment"] or np.nan for n in names], 0.4, label="ours")
        ax1.bar(x + 0.2, [1e3 * p["walk_s"] / p["walk_segments"] if p else np.nan for p in pv], 0.4,
                color="0.6", label="paper (1 GHz PIII)")
        ax1.set_yscale("log")
        ax1.set_xticks(x, names)
        ax1.set_ylabel("ms per random-walk segment")
        ax1.set_title("(a) random walk")
        ax1.legend(fontsize=7)
        ax2.bar(x - 0.2, [100 * (s[n]["sigma"] or np.nan) for n in names], 0.4, label="ours")
        ax2.bar(x + 0.2, [p["sigma"] if p else np.nan for p in pv], 0.4, color="0.6", label="paper")
        ax2.set_xticks(x, names)
        ax2.set_ylabel("σ = length after / before [%]")
        ax2.set_title("(b) smoothing")
        ax2.legend(fontsize=7)
        return report.save_png(fig, path)

    def headline(self, doc: dict) -> list[str]:
        s = doc["summary"]
        return ["Table 5 (walk + smoothing): " + ", ".join(
            f"{sc}: {report.fmt(r['walk_segments'])} segs, σ {report.fmt(r['sigma'], pct=True)}"
            for sc, r in s.items())]


EXPERIMENTS = {
    "smoothing": Smoothing(
        name="smoothing",
        title="Table 5 — random walk and smoothing on the linkage scenes",
        n_meaning="random walks (each followed by smoothing) per scene",
        default_n=1, tiny_n=1, chunk=1,
        defaults={"goal": "obstacles", "freeze": True, "step": None, "max_segments": None, "smooth_steps": None,
                  "vertex_shortcuts": None, "clearance": 1e-3, "time_limit": None, "audit": True},
        tiny_params={"max_segments": 200, "smooth_steps": 20},
    ),
}
