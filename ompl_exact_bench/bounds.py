r"""Experiment ``bounds`` (paper Fig. 5, §3.3): how loose are the curve-length bounds?

Cases (``--scenes``):

* ``planar`` — the paper's planar chains of unit links (:func:`ompl_exact.linkage.linkage`,
  all axes z) with m = 1…12 joints. For each m, ``n`` random segments (``qa``, ``qb`` uniform in
  [−π, π]^m) and the end point of the last link: the simple bound ``ρ_m · d_∞(qa, qb)`` and our
  ``λ_m = Σ_j w_j |Δq_j|`` with ``w`` from :func:`ompl_exact.motion.point_weights` (the real code;
  for this chain ``w_j = m − j + 1``, ``ρ_m = Σ_j w_j``, checked on every run), against the exact
  curve length ``L = ∫₀¹ |ṗ(t)| dt``. The speed is analytic (``ṗ = Σ_k ω_k (−sin θ_k, cos θ_k)``,
  ``θ_k = Σ_{j≤k} q_j(t)``, ``ω_k = Σ_{j≤k} Δq_j``) and integrated with a composite 8-point
  Gauss–Legendre rule on 256 panels (2,048 nodes); the same rule on 128 panels gives the
  quadrature-error estimate reported with the results.
* ``ur5``, ``panda`` — every moving body of the robot (no obstacles), ``n`` random segments within
  the joint limits: ``λ_body`` (:class:`ompl_exact.MotionBounds`, the checker's bound for any
  point of the body) and ``ρ·d_∞`` with ``ρ = Σ_k w_k``, against the longest curve traced by a
  vertex of the body's convex hull (the longest curve of the body is traced by a hull vertex,
  paper §3.3), measured as the chord length of 256 forward-kinematics steps (the 128-step chord
  length gives the discretisation-error estimate; chords underestimate, so the reported errors
  are, if anything, slightly too large).

Relative error = (bound − L) / L, mean ± standard deviation over the segments (the paper's
Fig. 5 plots this per chain length); "factor" = bound / L.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from . import paper, report
from .executors import item_rng
from .experiments import Experiment, records

__all__ = ["EXPERIMENTS", "Bounds", "run_trial", "planar_length", "planar_weights", "CASES"]

CASES = ("planar", "ur5", "panda")
MAX_LINKS = 12
PANELS = 256
STEPS = 256

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def _nodes(panels: int) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss–Legendre nodes and weights on [0, 1]."""
    h = 1.0 / panels
    left = np.arange(panels)[:, None] * h
    t = (left + 0.5 * h * (_GL_X[None, :] + 1.0)).ravel()
    w = np.tile(0.5 * h * _GL_W, panels)
    return t, w


def planar_length(qa: np.ndarray, qb: np.ndarray, panels: int = PANELS) -> float:
    """Length of the curve traced by the end point of a planar unit-link chain on [qa, qb]."""
    dq = qb - qa
    t, w = _nodes(panels)
    theta = np.cumsum(qa[None, :] + t[:, None] * dq[None, :], axis=1)      # (T, m)
    omega = np.cumsum(dq)                                                  # (m,)
    vx = -(np.sin(theta) * omega).sum(axis=1)
    vy = (np.cos(theta) * omega).sum(axis=1)
    return float(np.dot(w, np.hypot(vx, vy)))


_WEIGHTS: dict[int, np.ndarray] = {}


def planar_weights(m: int) -> np.ndarray:
    """λ weights of the end point of the m-link unit chain, from :func:`ompl_exact.motion.point_weights`."""
    w = _WEIGHTS.get(m)
    if w is None:
        from ompl_exact.linkage import linkage  # noqa: PLC0415
        from ompl_exact.motion import point_weights  # noqa: PLC0415

        model, _ = linkage(m, length=1.0, axes="z")
        w = _WEIGHTS[m] = point_weights(model, m, np.array([[1.0, 0.0, 0.0]]))
    return w


class _Robot:
    def __init__(self, name: str):
        from ompl_exact.motion import MotionBounds  # noqa: PLC0415
        from ompl_exact.world import CollisionWorld  # noqa: PLC0415

        self.world = CollisionWorld.from_robot(name)
        self.model = self.world.model
        self.data = self.model.createData()
        W = MotionBounds.from_world(self.world).body
        self.bodies = [b for b in self.world.bodies if b.joint != 0]
        self.weights = np.array([W[b.index] for b in self.bodies])
        self.hulls = [self.world.hull(b.index)[0] for b in self.bodies]


_ROBOTS: dict[str, _Robot] = {}


def _robot(name: str) -> _Robot:
    r = _ROBOTS.get(name)
    if r is None:
        r = _ROBOTS[name] = _Robot(name)
    return r


def robot_lengths(robot: _Robot, qa: np.ndarray, qb: np.ndarray, steps: int = STEPS) -> tuple[np.ndarray, np.ndarray]:
    """Longest hull-vertex chord length per body with ``steps`` and ``steps // 2`` steps."""
    R = np.empty((steps + 1, robot.model.njoints, 3, 3))
    T = np.empty((steps + 1, robot.model.njoints, 3))
    for s, t in enumerate(np.linspace(0.0, 1.0, steps + 1)):
        pin.forwardKinematics(robot.model, robot.data, qa + t * (qb - qa))
        for j in range(robot.model.njoints):
            M = robot.data.oMi[j]
            R[s, j] = M.rotation
            T[s, j] = M.translation
    fine, coarse = np.empty(len(robot.bodies)), np.empty(len(robot.bodies))
    for k, (b, P) in enumerate(zip(robot.bodies, robot.hulls)):
        X = np.einsum("sij,pj->spi", R[:, b.joint], P) + T[:, b.joint][:, None, :]   # (S+1, P, 3)
        fine[k] = np.linalg.norm(np.diff(X, axis=0), axis=2).sum(axis=0).max()
        fine_c = X[::2]
        coarse[k] = np.linalg.norm(np.diff(fine_c, axis=0), axis=2).sum(axis=0).max()
    return fine, coarse


def run_trial(task) -> list[dict]:
    out = []
    for i in range(*task.items):
        rng = item_rng(task.seed, task.experiment, task.scene, i)
        if task.scene == "planar":
            L, lam, rho, qerr, werr = [], [], [], 0.0, 0.0
            for m in range(1, MAX_LINKS + 1):
                qa, qb = rng.uniform(-math.pi, math.pi, m), rng.uniform(-math.pi, math.pi, m)
                w = planar_weights(m)
                werr = max(werr, float(np.max(np.abs(w - np.arange(m, 0, -1)))))
                length = planar_length(qa, qb)
                coarse = planar_length(qa, qb, PANELS // 2)
                qerr = max(qerr, abs(length - coarse) / max(length, 1e-300))
                d = np.abs(qb - qa)
                L.append(length)
                lam.append(float(w @ d))
                rho.append(float(w.sum() * d.max()))
            data = {"L": L, "lambda": lam, "rho_d": rho, "quadrature_error": qerr, "weight_error": werr}
        else:
            robot = _robot(task.scene)
            qa, qb = robot.world.random_configuration(rng), robot.world.random_configuration(rng)
            d = np.abs(qb - qa)
            fine, coarse = robot_lengths(robot, qa, qb)
            data = {"L": fine.tolist(), "lambda": (robot.weights @ d).tolist(),
                    "rho_d": (robot.weights.sum(axis=1) * d.max()).tolist(),
                    "quadrature_error": float(np.max(np.abs(fine - coarse) / np.maximum(fine, 1e-300)))}
        out.append({"item": i, "data": data, "timing": {}})
    return out


def _stats(bound: np.ndarray, L: np.ndarray) -> dict:
    ok = L > 1e-12
    rel = (bound[ok] - L[ok]) / L[ok]
    return {"rel_mean": float(rel.mean()) if len(rel) else None,
            "rel_std": float(rel.std(ddof=1)) if len(rel) > 1 else 0.0,
            "factor_mean": float((bound[ok] / L[ok]).mean()) if len(rel) else None,
            "min_factor": float((bound[ok] / L[ok]).min()) if len(rel) else None}


class Bounds(Experiment):
    def scene_names(self) -> list[str]:
        return list(CASES)

    def tiny_scenes(self) -> list[str]:
        return ["planar", "ur5"]

    def summarize(self, doc: dict) -> dict:
        out = {}
        for case in doc["scenes"]:
            recs = records(doc, "main", case)
            if not recs:
                continue
            L = np.array([r["data"]["L"] for r in recs])
            lam = np.array([r["data"]["lambda"] for r in recs])
            rho = np.array([r["data"]["rho_d"] for r in recs])
            if case == "planar":
                labels = [str(m) for m in range(1, MAX_LINKS + 1)]
            else:
                labels = [b.name for b in _robot(case).bodies]
            rows = []
            for k, label in enumerate(labels):
                rows.append({"body": label, "lambda": _stats(lam[:, k], L[:, k]), "rho_d": _stats(rho[:, k], L[:, k])})
            entry = {"rows": rows, "segments": len(recs),
                     "quadrature_error": max(r["data"]["quadrature_error"] for r in recs),
                     # λ ≥ L must hold for every segment (it is a bound)
                     "violations": int(np.sum(lam < L * (1 - 1e-9))) + int(np.sum(rho < L * (1 - 1e-9)))}
            if case == "planar":
                entry["weight_error"] = max(r["data"]["weight_error"] for r in recs)
            out[case] = entry
        return out

    def write(self, doc: dict, out):
        s = doc["summary"]
        lines = [f"# {self.title}", "",
                 f"{doc['n']} random segments per chain length / robot (seed {doc['seed']}). Relative error "
                 "(bound − L)/L, mean ± std; L = exact curve length of the end point (planar chains: "
                 f"{PANELS}-panel × 8-point Gauss–Legendre of the analytic speed) or longest hull-vertex curve "
                 f"of the body (robots: chord length of {STEPS} forward-kinematics steps).", ""]
        if "planar" in s:
            e = s["planar"]
            lines += ["## Planar unit-link chains (paper Fig. 5)", "",
                      report.md_table(["links", "ρ·d∞ rel. error", "λ rel. error", "λ factor (bound/L)", "paper"],
                                      [[r["body"], _pm(r["rho_d"]), _pm(r["lambda"]), r["lambda"]["factor_mean"],
                                        "λ ≈ 6× (text)" if int(r["body"]) in paper.FIG5["lambda_factor_at"] else "–"]
                                       for r in e["rows"]]), "",
                      f"- our λ weights equal the paper's (i − j + 1) to {e.get('weight_error', 0):.1e}; "
                      f"quadrature error estimate ≤ {e['quadrature_error']:.1e} (relative, 128 vs 256 panels); "
                      f"bound violations: {e['violations']}.", ""]
        for case in ("ur5", "panda"):
            if case not in s:
                continue
            e = s[case]
            lines += [f"## {case.upper()} bodies (our bounds, §3.3 for real robots)", "",
                      report.md_table(["body", "ρ·d∞ rel. error", "λ rel. error", "λ factor"],
                                      [[r["body"], _pm(r["rho_d"]), _pm(r["lambda"]), r["lambda"]["factor_mean"]]
                                       for r in e["rows"]]), "",
                      f"- discretisation error estimate ≤ {e['quadrature_error']:.1e} (relative, {STEPS // 2} vs "
                      f"{STEPS} steps); bound violations: {e['violations']}.", ""]
        md = out / f"{self.name}.md"
        md.write_text("\n".join(lines) + "\n")
        rows = [{"case": case, "body": r["body"], "rho_d_rel_mean": r["rho_d"]["rel_mean"],
                 "rho_d_rel_std": r["rho_d"]["rel_std"], "lambda_rel_mean": r["lambda"]["rel_mean"],
                 "lambda_rel_std": r["lambda"]["rel_std"], "lambda_factor_mean": r["lambda"]["factor_mean"]}
                for case, e in s.items() for r in e["rows"]]
        return [md, report.write_csv(out / f"{self.name}.csv", rows), self._plot(doc, out / f"{self.name}.png")]

    def _plot(self, doc: dict, path):
        s = doc["summary"]
        robots = [c for c in ("ur5", "panda") if c in s]
        ncol = 2 + len(robots)
        fig, axes = report.figure(1, ncol, figsize=(4.2 * ncol, 3.8), squeeze=False)
        axes = axes[0]
        if "planar" in s:
            rows = s["planar"]["rows"]
            x = [int(r["body"]) for r in rows]
            for ax, key, title in ((axes[0], "rho_d", "(a) ρ_i d(qa, qb)"), (axes[1], "lambda", "(b) λ_i(qa, qb)")):
                ax.errorbar(x, [r[key]["rel_mean"] for r in rows], yerr=[r[key]["rel_std"] for r in rows],
                            fmt="o-", capsize=3)
                ax.set_xlabel("links (end point of link i)")
                ax.set_ylabel("relative error")
                ax.set_title(f"planar chain: {title}")
                ax.set_xticks(x)
            for m, f in paper.FIG5["lambda_factor_at"].items():
                axes[1].plot([m], [f - 1], "s", color="0.5", label="paper text: ≈6× at 6 links")
            axes[1].legend(fontsize=7)
        for ax, case in zip(axes[2:], robots):
            rows = s[case]["rows"]
            x = np.arange(len(rows))
            ax.errorbar(x - 0.1, [r["rho_d"]["rel_mean"] for r in rows], yerr=[r["rho_d"]["rel_std"] for r in rows],
                        fmt="o", capsize=3, label="ρ·d∞")
            ax.errorbar(x + 0.1, [r["lambda"]["rel_mean"] for r in rows], yerr=[r["lambda"]["rel_std"] for r in rows],
                        fmt="s", capsize=3, label="λ (ours)")
            ax.set_xticks(x, [r["body"].replace("_link", "").replace("_0", "") for r in rows], rotation=60, fontsize=7)
            ax.set_ylabel("relative error")
            ax.set_title(f"{case.upper()} bodies")
            ax.legend(fontsize=7)
        return report.save_png(fig, path)

    def headline(self, doc: dict) -> list[str]:
        s = doc["summary"]
        if "planar" not in s:
            return []
        rows = {int(r["body"]): r for r in s["planar"]["rows"]}
        r6 = rows.get(6)
        return [f"Fig. 5 (bounds): planar chain, 6 links: λ/L = {report.fmt(r6['lambda']['factor_mean'], 3)} "
                f"(paper ≈ 6), ρd/L = {report.fmt(r6['rho_d']['factor_mean'], 3)}"] if r6 else []


def _pm(st: dict) -> str:
    return f"{report.fmt(st['rel_mean'])} ± {report.fmt(st['rel_std'])}"


EXPERIMENTS = {
    "bounds": Bounds(
        name="bounds",
        title="Fig. 5 — relative error of the curve-length bounds ρ·d∞ and λ",
        n_meaning="random segments per chain length (planar) or robot",
        default_n=1000,
        tiny_n=5,
        chunk=100,
    ),
}
