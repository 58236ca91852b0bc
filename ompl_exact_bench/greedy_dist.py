"""Experiment ``greedy-dist`` (paper Table 1, §3.2): GREEDY-DIST against collision checking and
exact / approximate distance, per robot-link/obstacle pair.

Per scene, ``n`` configurations drawn uniformly in the scene's planning bounds (colliding ones
included, as in the paper); at each, every pair (moving robot body, static obstacle) is queried by

* **coll** — pure collision check: ``coal.collide`` (through a ``coal.ComputeCollision`` functor)
  with the margin floor (:data:`~ompl_exact.distance.MIN_MARGIN`), ``break_distance = 0``, no
  warm start;
* **new (break 0)** — our η (:class:`ompl_exact.reference.ReferenceKernel`, the Python route: mesh
  pairs through ``pin.computeCollision``, primitive pairs through coal directly) with break
  distance 0: the paper's GREEDY-DIST with δ = 0, the same traversal as **coll**;
* **new (break b)** — the same with the checker's default break distance
  (:data:`~ompl_exact.distance.DEFAULT_BREAK_DISTANCE`): tighter bounds, the setting the exact
  checker uses;
* **dist** — exact distance, ``coal.distance`` (``ComputeDistance`` functor);
* **approx** — ``coal.distance`` with ``rel_err`` (and optionally ``abs_err``) set; its result
  ``d̃`` satisfies ``d ≤ d̃`` and, if coal honours the tolerance, ``d̃ ≤ (1 + rel_err) d``, so
  ``d̃ / (1 + rel_err)`` is the lower approximation the paper compares (μ').

Forward kinematics and coal transforms are computed once per configuration, outside the timed
calls; each call is timed alone with ``perf_counter`` (Python call overhead, ≈ 0.3–1 µs, is
included for every method alike). Times are µs per pair query.

μ = mean(η / d) over the *free pairs* (exact distance above the 10 µm margin floor) — the paper
averages over free configurations; with six arms or thin-wire cages almost no uniform
configuration is entirely free, so we average over free pairs and also report the fraction of
configurations with no link/obstacle contact.

coal counts bounding-volume and leaf tests in C++ (``num_bv_tests``, ``num_leaf_tests`` of the
traversal nodes, ``enable_statistics``) but exposes neither to Python (``CollisionResult`` /
``DistanceResult`` have no such attribute, ``CollisionRequest`` no ``enable_statistics``): the
table reports times instead of the paper's BV/triangle pair counts, and compares ratios.
"""

from __future__ import annotations

import math
import time

import coal
import numpy as np
import pinocchio as pin

from ompl_exact.distance import DEFAULT_BREAK_DISTANCE, MIN_MARGIN, make_request

from . import paper, report
from .executors import item_rng
from .experiments import Experiment, load_scene, records

__all__ = ["EXPERIMENTS", "GreedyDist", "run_trial", "link_obstacle_pairs", "METHODS"]

#: Timed methods, in table order.
METHODS = ("coll", "new0", "new", "dist", "approx", "approx_abs")

_LABELS = {"coll": "coll", "new0": "new (break 0)", "new": "new (break {b:g})", "dist": "exact dist",
           "approx": "approx (rel_err {r:g})", "approx_abs": "approx (rel_err {r:g}, abs_err {a:g})"}


def link_obstacle_pairs(world) -> list[int]:
    """Indices (into ``world.pairs``) of the pairs of one moving body and one static obstacle."""
    bodies = world.bodies
    out = []
    for k, (i, j) in enumerate(world.pair_indices):
        a, b = bodies[i], bodies[j]
        if (a.owner is None) != (b.owner is None) and (a.joint != 0 or b.joint != 0):
            out.append(k)
    return out


class _Setup:
    """Per-process query objects of one scene (stateless between configurations)."""

    def __init__(self, scene, params: dict):
        from ompl_exact.reference import ReferenceKernel as PythonKernel  # noqa: PLC0415

        world = scene.world
        self.world = world
        self.model = world.model
        self.gmodel = world.collision_model
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(self.gmodel)
        self.pairs = link_obstacle_pairs(world)
        pair_idx = world.pair_indices
        geoms = [go.geometry for go in self.gmodel.geometryObjects]
        self.bodies = [(pair_idx[k][0], pair_idx[k][1]) for k in self.pairs]
        self.coll = [coal.ComputeCollision(geoms[i], geoms[j]) for i, j in self.bodies]
        self.dist = [coal.ComputeDistance(geoms[i], geoms[j]) for i, j in self.bodies]
        self.coll_req = make_request(MIN_MARGIN, 0.0)
        self.coll_res = coal.CollisionResult()
        self.dist_req = coal.DistanceRequest()
        self.dist_req.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
        self.approx_req = coal.DistanceRequest()
        self.approx_req.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
        self.approx_req.rel_err = float(params["rel_err"])
        self.approx_abs_req = coal.DistanceRequest()
        self.approx_abs_req.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
        self.approx_abs_req.rel_err = float(params["rel_err"])
        self.approx_abs_req.abs_err = float(params["abs_err"])
        self.dist_res = coal.DistanceResult()
        margins = np.full(len(pair_idx), MIN_MARGIN)
        self.kernel0 = PythonKernel(world, margins, 0.0)
        self.kernel = PythonKernel(world, margins, float(params["break_distance"]))
        self.moving = sorted({b for ij in self.bodies for b in ij})

    def transforms(self, q: np.ndarray) -> dict:
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.gmodel, self.gdata)
        return {b: coal.Transform3s(self.gdata.oMg[b]) for b in self.moving}


_SETUPS: dict = {}


def _setup(scene_name: str, params: dict) -> _Setup:
    key = (scene_name, params["break_distance"], params["rel_err"], params["abs_err"])
    s = _SETUPS.get(key)
    if s is None:
        s = _SETUPS[key] = _Setup(load_scene(scene_name), params)
    return s


def _query(setup: _Setup, q: np.ndarray, with_abs: bool) -> tuple[dict, dict]:
    tfs = setup.transforms(q)
    perf = time.perf_counter
    t = dict.fromkeys(METHODS, 0.0)
    n = len(setup.pairs)
    colliding = 0
    d_exact = np.empty(n)
    eta0 = np.full(n, np.nan)
    eta = np.full(n, np.nan)
    approx = np.empty(n)
    approx_abs = np.full(n, np.nan)
    p0 = setup.kernel0.point(q)
    p1 = setup.kernel.point(q)
    # Untimed pass: places the kernels' Pinocchio data at q and creates their transforms.
    for k in setup.pairs:
        setup.kernel0.eta(k, p0)
        setup.kernel.eta(k, p1)
    res, dres = setup.coll_res, setup.dist_res
    for m, (k, (i, j)) in enumerate(zip(setup.pairs, setup.bodies)):
        ta, tb = tfs[i], tfs[j]
        f = setup.coll[m]
        res.clear()
        s = perf()
        f(ta, tb, setup.coll_req, res)
        t["coll"] += perf() - s
        colliding += bool(res.isCollision())

        s = perf()
        e0 = setup.kernel0.eta(k, p0)
        t["new0"] += perf() - s
        s = perf()
        e1 = setup.kernel.eta(k, p1)
        t["new"] += perf() - s
        if e0 is not None:
            eta0[m] = e0
        if e1 is not None:
            eta[m] = e1

        g = setup.dist[m]
        dres.clear()
        s = perf()
        g(ta, tb, setup.dist_req, dres)
        t["dist"] += perf() - s
        d_exact[m] = dres.min_distance

        dres.clear()
        s = perf()
        g(ta, tb, setup.approx_req, dres)
        t["approx"] += perf() - s
        approx[m] = dres.min_distance

        if with_abs:
            dres.clear()
            s = perf()
            g(ta, tb, setup.approx_abs_req, dres)
            t["approx_abs"] += perf() - s
            approx_abs[m] = dres.min_distance
    return {"d": d_exact, "eta0": eta0, "eta": eta, "approx": approx, "approx_abs": approx_abs,
            "colliding": colliding}, t


def run_trial(task) -> list[dict]:
    """Configurations ``task.items`` of one scene (see module docstring)."""
    params = dict(task.params)
    scene = load_scene(task.scene)
    setup = _setup(task.scene, params)
    rel = float(params["rel_err"])
    with_abs = bool(params["abs_err"] > 0)
    lo, hi = np.asarray(scene.lower), np.asarray(scene.upper)
    out = []
    for i in range(*task.items):
        rng = item_rng(task.seed, task.experiment, task.scene, i)
        q = rng.uniform(lo, hi)
        v, t = _query(setup, q, with_abs)
        d = v["d"]
        free = (d > MIN_MARGIN) & np.isfinite(v["eta"]) & np.isfinite(v["eta0"])
        data = {
            "n_pairs": len(setup.pairs),
            "colliding_pairs": int(v["colliding"]),
            "free_config": bool(v["colliding"] == 0),
            "free_pairs": int(free.sum()),
            "mu0_sum": float(np.sum(v["eta0"][free] / d[free])),
            "mu_sum": float(np.sum(v["eta"][free] / d[free])),
            "mu_approx_sum": float(np.sum(v["approx"][free] / (1.0 + rel) / d[free])),
            "approx_exact_count": int(np.sum(np.abs(v["approx"] - d) <= 1e-12 * np.maximum(1.0, np.abs(d)))),
            # soundness: a lower bound above the exact distance (never expected)
            "eta_above_d": int(np.sum(v["eta"][free] > d[free] + 1e-9) + np.sum(v["eta0"][free] > d[free] + 1e-9)),
        }
        if with_abs:
            data["mu_approx_abs_sum"] = float(np.sum(v["approx_abs"][free] / (1.0 + rel) / d[free]))
            data["approx_abs_exact_count"] = int(np.sum(np.abs(v["approx_abs"] - d)
                                                        <= 1e-12 * np.maximum(1.0, np.abs(d))))
        out.append({"item": i, "data": data, "timing": t})
    return out


class GreedyDist(Experiment):
    def scene_names(self) -> list[str]:
        import scenes  # noqa: PLC0415

        return scenes.names()

    def default_scenes(self) -> list[str]:
        names = self.scene_names()
        return [paper.SCENE_OF[k] for k in paper.TABLE1 if paper.SCENE_OF[k] in names]

    def tiny_scenes(self) -> list[str]:
        return ["cage"]

    def check_params(self, p: dict) -> None:
        from ompl_exact.errors import InvalidArgumentError  # noqa: PLC0415

        for k in ("break_distance", "rel_err", "abs_err"):
            if not (isinstance(p[k], (int, float)) and math.isfinite(p[k]) and p[k] >= 0):
                raise InvalidArgumentError(f"{k} must be a finite number >= 0, got {p[k]!r}")

    def summarize(self, doc: dict) -> dict:
        out = {}
        for scene in doc["scenes"]:
            recs = [r for r in records(doc, "main", scene)]
            n_q = sum(r["data"]["n_pairs"] for r in recs)
            row = {"paper": load_scene(scene).paper, "configurations": len(recs),
                   "pairs_per_configuration": recs[0]["data"]["n_pairs"] if recs else 0, "queries": n_q}
            for m in METHODS:
                tot = sum(r["timing"].get(m, 0.0) for r in recs)
                row[f"us_{m}"] = 1e6 * tot / n_q if n_q and tot > 0 else None
            free = sum(r["data"]["free_pairs"] for r in recs)
            row["free_pairs"] = free
            row["free_configurations"] = sum(r["data"]["free_config"] for r in recs)
            row["mu0"] = sum(r["data"]["mu0_sum"] for r in recs) / free if free else None
            row["mu"] = sum(r["data"]["mu_sum"] for r in recs) / free if free else None
            row["mu_approx"] = sum(r["data"]["mu_approx_sum"] for r in recs) / free if free else None
            row["approx_exact_fraction"] = (sum(r["data"]["approx_exact_count"] for r in recs) / n_q) if n_q else None
            if recs and "mu_approx_abs_sum" in recs[0]["data"]:
                row["mu_approx_abs"] = sum(r["data"]["mu_approx_abs_sum"] for r in recs) / free if free else None
                row["approx_abs_exact_fraction"] = (sum(r["data"]["approx_abs_exact_count"] for r in recs) / n_q
                                                    if n_q else None)
            row["eta_above_d"] = sum(r["data"]["eta_above_d"] for r in recs)
            out[scene] = row
        return out


    def write(self, doc: dict, out):
        s, p = doc["summary"], doc["params"]
        b, r, a = p["break_distance"], p["rel_err"], p["abs_err"]
        with_abs = a > 0
        lines = [f"# {self.title}", "",
                 f"{doc['n']} uniform configurations per scene (seed {doc['seed']}); every moving-body/obstacle "
                 "pair queried by each method. Times: µs per pair query, wall clock, Python call included. "
                 "The paper reports average BV/triangle pairs tested (BV/tri) — coal does not expose these "
                 "counts to Python, so we compare *ratios to the collision check*: ours in time, the paper's in "
                 "BV pairs tested.", ""]
        heads = ["scene (paper)", "pairs", "coll µs", "new(0) µs", f"new({b:g}) µs", "dist µs",
                 "approx µs", "new(0)/coll", "paper new/coll", f"new({b:g})/coll", "dist/coll", "paper dist/coll",
                 "approx/coll", "paper approx/coll"]
        rows = []
        for scene, row in s.items():
            key = row["paper"]
            pr = paper.row(paper.TABLE1, key)
            pc = lambda m, pr=pr: report.ratio(pr[m][0], pr["coll"][0]) if pr else None  # noqa: E731
            c = row["us_coll"]
            rows.append([f"{scene} ({key or '–'})", str(row["pairs_per_configuration"]), row["us_coll"], row["us_new0"],
                         row["us_new"], row["us_dist"], row["us_approx"],
                         report.ratio(row["us_new0"], c), pc("new"), report.ratio(row["us_new"], c),
                         report.ratio(row["us_dist"], c), pc("dist"), report.ratio(row["us_approx"], c), pc("approx")])
        lines += [report.md_table(heads, rows), ""]
        heads = ["scene (paper)", "free pairs", "free configs", "μ new(0)", f"μ new({b:g})", "paper μ",
                 "μ' approx", "paper μ'", "approx = exact"]
        if with_abs:
            heads += [f"μ' (abs_err {a:g})", "approx(abs) = exact"]
        rows = []
        for scene, row in s.items():
            key = row["paper"]
            pr = paper.row(paper.TABLE1, key)
            cells = [f"{scene} ({key or '–'})", str(row["free_pairs"]),
                     f"{row['free_configurations']}/{row['configurations']}",
                     report.fmt(row["mu0"], pct=True), report.fmt(row["mu"], pct=True),
                     f"{pr['mu']}%" if pr else "–", report.fmt(row["mu_approx"], pct=True),
                     f"{pr['mu_approx']}%" if pr else "–", report.fmt(row["approx_exact_fraction"], pct=True)]
            if with_abs:
                cells += [report.fmt(row.get("mu_approx_abs"), pct=True),
                          report.fmt(row.get("approx_abs_exact_fraction"), pct=True)]
            rows.append(cells)
        lines += [report.md_table(heads, rows), ""]
        exact_all = [row["approx_exact_fraction"] for row in s.values() if row["approx_exact_fraction"] is not None]
        lines += [
            f"- μ = mean η / exact distance over free pairs (exact distance > {MIN_MARGIN:g} m); paper: over free "
            "configurations. μ' uses the lower approximation d̃ / (1 + rel_err) of coal's approximate distance d̃.",
            f"- approx = `coal.distance` with `rel_err = {r:g}`"
            + (f" (and a second run with `abs_err = {a:g}`)" if with_abs else "")
            + ". \"approx = exact\" is the fraction of queries where it returned the exact distance: "
            + (f"{100 * min(exact_all):.0f}–{100 * max(exact_all):.0f}%" if exact_all else "–")
            + ". coal's mesh–mesh traversal stops early only when `c ≥ d − abs_err` **and** `c (1 + rel_err) ≥ d` "
              "(so `rel_err` alone never prunes), its mesh–primitive distance hard-codes both errors to 0; where "
              "the fraction is 100% coal does not honour the tolerance and μ' is just 1/(1 + rel_err).",
            "- BV/triangle test counts: not exposed by coal's Python bindings (C++ `num_bv_tests`/`num_leaf_tests`, "
            "`enable_statistics`); times reported instead.",
            f"- soundness check: η above the exact distance in {sum(row['eta_above_d'] for row in s.values())} "
            "pair queries (expected 0).",
        ]
        md = out / f"{self.name}.md"
        md.write_text("\n".join(lines) + "\n")
        csv_rows = [{"scene": scene, **row} for scene, row in s.items()]
        files = [md, report.write_csv(out / f"{self.name}.csv", csv_rows)]
        files.append(self._plot(doc, out / f"{self.name}.png"))
        return files

    def _plot(self, doc: dict, path):
        s = doc["summary"]
        names = list(s)
        fig, (ax1, ax2) = report.figure(1, 2, figsize=(11, 4.2))
        ms = [m for m in METHODS if any(s[n].get(f"us_{m}") for n in names)]
        w = 0.8 / max(1, len(ms))
        x = np.arange(len(names))
        b, r, a = doc["params"]["break_distance"], doc["params"]["rel_err"], doc["params"]["abs_err"]
        for k, m in enumerate(ms):
            vals = [s[n].get(f"us_{m}") or np.nan for n in names]
            ax1.bar(x + (k - (len(ms) - 1) / 2) * w, vals, w, label=_LABELS[m].format(b=b, r=r, a=a))
        ax1.set_yscale("log")
        ax1.set_xticks(x, names, rotation=20)
        ax1.set_ylabel("µs per pair query")
        ax1.set_title("(a) time per query")
        ax1.legend(fontsize=7)
        series = [("μ new (break 0)", "mu0"), (f"μ new (break {b:g})", "mu"), ("μ' approx", "mu_approx")]
        w = 0.8 / 4
        for k, (label, key) in enumerate(series):
            ax2.bar(x + (k - 1.5) * w, [100 * (s[n][key] or np.nan) for n in names], w, label=label)
        pv = [paper.row(paper.TABLE1, s[n]["paper"]) for n in names]
        ax2.bar(x + 1.5 * w, [p["mu"] if p else np.nan for p in pv], w, label="paper μ", color="0.6")
        ax2.set_xticks(x, names, rotation=20)
        ax2.set_ylabel("% of exact distance")
        ax2.set_ylim(0, 105)
        ax2.set_title("(b) tightness of the lower bound (free pairs)")
        ax2.legend(fontsize=7)
        return report.save_png(fig, path)

    def headline(self, doc: dict) -> list[str]:
        s = doc["summary"]
        parts = []
        for scene, row in s.items():
            parts.append(f"{scene}: new(0)/coll {report.fmt(report.ratio(row['us_new0'], row['us_coll']), 2)}×, "
                         f"dist/new {report.fmt(report.ratio(row['us_dist'], row['us_new']), 2)}×, "
                         f"μ {report.fmt(row['mu'], pct=True)}")
        return ["Table 1 (GREEDY-DIST): " + "; ".join(parts)] if parts else []


EXPERIMENTS = {
    "greedy-dist": GreedyDist(
        name="greedy-dist",
        title="Table 1 — GREEDY-DIST vs collision check, exact and approximate distance",
        n_meaning="random configurations per scene",
        default_n=1000,
        tiny_n=3,
        chunk=25,
        defaults={"break_distance": DEFAULT_BREAK_DISTANCE, "rel_err": 0.5, "abs_err": 1e6},
    ),
}
