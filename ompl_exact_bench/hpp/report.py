"""Markdown report of a comparison and the verdict semantics it rests on."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np

from ompl_exact.distance import MIN_MARGIN

from ..report import fmt, md_table
from .common import HPP_VERSION, JUDGE_SPACING, WARMUP_SEGMENTS
from .measure import Disagreement, SceneComparison


def _ms(x: np.ndarray, f: Callable) -> float:
    return float(f(x)) * 1e3 if len(x) else float("nan")


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 and math.isfinite(a) and math.isfinite(b) else float("nan")


def _wrongness(d: Disagreement, label: str, margin: float) -> str | None:
    """How checker ``label`` erred on ``d`` (``None`` when its verdict is consistent with the truth).

    ``margin`` [m]: the checker's own contact threshold (a rejection at a witness closer than
    that is its semantics, not an error).
    """
    free = d.verdicts[label]
    if free and d.collides:
        return "missed collision"
    if not free and not d.collides:
        w = d.witness_distance.get(label)
        if w is None or w > margin + 1e-9:
            return "false alarm"
    return None


def _margin(label: str) -> float:
    """The contact threshold [m] of a checker's *colliding* verdict (see the module docstring)."""
    if label.startswith("ours δ="):

        return max(float(label.split("=", 1)[1]), MIN_MARGIN)
    return 0.0


def format_scene(c: SceneComparison) -> str:
    """Markdown section of one scene."""

    col = c.colliding
    free = ~col
    ref = c.run(c.reference)
    lines = [f"## {c.scene}: {c.label}", ""]
    tri = ", ".join(f"{k} {v:,}" for k, v in c.obstacle_triangles.items())
    lines += [
        f"- Segments: {len(c.segments)} ({c.segments.kind}), seed {c.seed}. Our verdict at δ = 0: "
        f"**{int(free.sum())} free, {int(col.sum())} colliding**; free/colliding below always means this split.",
        f"- Pairs checked: ours {c.ours_pairs}; HPP {c.hpp_pairs}, in {c.hpp_groups} joint-pair groups "
        f"(HPP's own set has {c.hpp_default_pairs}; "
        + (f"deactivated to match ours: {', '.join(f'{a}–{b}' for a, b in c.hpp_extra_pairs)})"
           if c.hpp_extra_pairs else "identical)") + ".",
        f"- Same world on both sides, checked before timing: joint order, body placements at "
        f"{c.placement_checks} random "
        f"configurations (largest difference {c.placement_error[0]:.1e} m, {c.placement_error[1]:.1e} rad), "
        f"triangle counts (obstacles and tools: {tri or 'none'}).",
        "",
        "Times per segment [ms], wall clock of the deciding call; ratio = checker / ours δ=0 (> 1: slower "
        "than ours).",
        "",
    ]
    rows = []
    for r in c.runs:
        t = r.times
        fm, fa, cm, ca = (_ms(t[free], np.median), _ms(t[free], np.mean), _ms(t[col], np.median), _ms(t[col], np.mean))
        rfm, rfa = _ms(ref.times[free], np.median), _ms(ref.times[free], np.mean)
        rcm, rca = _ms(ref.times[col], np.median), _ms(ref.times[col], np.mean)
        rows.append([r.label + ("" if r.exact else " (not exact)"), fm, fa, cm, ca, _ratio(fm, rfm), _ratio(fa, rfa),
                     _ratio(cm, rcm), _ratio(ca, rca)])
    lines.append(md_table(["checker", "free median", "free mean", "colliding median", "colliding mean",
                           "ratio free median", "ratio free mean", "ratio colliding median",
                           "ratio colliding mean"], rows))
    lines += ["", "Verdicts against ours at δ = 0:", ""]
    rows = []
    for r in c.runs:
        if r.label == c.reference:
            continue
        agree = int(np.sum(r.free == ref.free))
        fa_ = int(np.sum(r.free & col))
        cf = int(np.sum(~r.free & free))
        if r.label.startswith("HPP"):
            wrong = [d for d in c.disagreements if _wrongness(d, r.label, _margin(r.label))]
            missed = sum(1 for d in wrong if _wrongness(d, r.label, 0.0) == "missed collision")
            judged = f"{missed} missed collision(s), {len(wrong) - missed} false alarm(s)"
        else:
            judged = "not judged (a larger clearance rejects more by design)"
        rows.append([r.label, f"{agree}/{len(ref.free)}", fa_, cf, judged])
    lines.append(md_table(["checker", "same verdict", "free here, colliding for ours",
                           "colliding here, free for ours", "errors (judge)"], rows, "lrrrl"))
    lines.append("")
    if c.disagreements:
        n_true = sum(d.collides for d in c.disagreements)
        ours_wrong = [d for d in c.disagreements if _wrongness(d, c.reference, _margin(c.reference))]
        lines.append(f"Disagreements with HPP: {len(c.disagreements)} segment(s), judged by the independent judge "
                     f"(exact distance, spacing {JUDGE_SPACING * 1e3:g} mm) and the exact distance at every "
                     f"witness: {n_true} collide, {len(c.disagreements) - n_true} are free. Ours at δ = 0 wrong on "
                     f"{len(ours_wrong)} of them.")
        lines.append("")
        labels = [r.label for r in c.runs]
        rows = []
        for d in c.disagreements[:30]:
            cells = [str(d.index)]
            for lab in labels:
                v = "free" if d.verdicts[lab] else "coll."
                if lab in d.witness_distance:
                    v += f" ({d.witness_distance[lab] * 1e3:.3g} mm)"
                if _wrongness(d, lab, _margin(lab)) and (lab.startswith("HPP") or lab == c.reference):
                    v = f"**{v}** ✗"
                cells.append(v)
            cells += ["contact" if d.judge_collides else "free", fmt(d.judge_min_distance * 1e3),
                      "collides" if d.collides else "free"]
            rows.append(cells)
        lines.append(md_table(["segment", *labels, "judge", "judge min dist [mm]", "truth"], rows,
                              "l" + "l" * len(labels) + "lrl"))
        if len(c.disagreements) > 30:
            lines.append(f"\n({len(c.disagreements) - 30} more not shown.)")
        lines += ["", "(mm after a colliding verdict: exact distance at that checker's witness configuration; "
                  "✗ = wrong against the truth column, beyond the checker's own margin.)"]
    else:
        lines.append("No HPP verdict differs from ours at δ = 0: the judge had nothing to decide.")
    lines.append("")
    lines += _headline(c)
    return "\n".join(lines)


def _who(med: float, mean: float) -> str:
    if med > 1 and mean > 1:
        return "ours faster by both"
    if med < 1 and mean < 1:
        return "HPP faster by both"
    return ("ours faster by medians, HPP by means" if med > 1 else "HPP faster by medians, ours by means")


def _headline(c: SceneComparison) -> list[str]:
    """One line per (HPP validator, our clearance): the four ratios and who is faster."""
    col = c.colliding
    free = ~col
    out = []
    ours = [r for r in c.runs if not r.label.startswith("HPP")]
    for r in c.runs:
        if not r.label.startswith("HPP"):
            continue
        for ref in ours:
            parts = []
            for name, mask in (("free", free), ("colliding", col)):
                if not mask.any():
                    continue
                med = _ratio(np.median(r.times[mask]), np.median(ref.times[mask]))
                mean = _ratio(np.mean(r.times[mask]), np.mean(ref.times[mask]))
                parts.append(f"{name} HPP/ours = {med:.2f} (medians), {mean:.2f} (means): {_who(med, mean)}")
            out.append(f"- {r.label} vs {ref.label}: " + "; ".join(parts) + ".")
    return out


def semantics(progressive_tolerances: Iterable[float] = (0.01,)) -> str:
    """The "what the verdicts mean" paragraph of the report (tolerances [m] of the Progressive runs)."""
    tols = ", ".join(f"{t:g}" for t in sorted(set(progressive_tolerances))) or "tol"
    return f"""\
What the verdicts mean (details and sources in `ompl_exact_bench/hpp/`'s docstring):

- **ours δ=0**: free = proof (every evaluated configuration > 10 µm from contact, no contact in between);
  colliding = a configuration with a pair within 10 µm (exact distance ≤ 1e-5 m).
- **ours δ=0.001** (our default): same proof; colliding = within 1 mm at an evaluated configuration.
- **HPP Dichotomy(0)**: coal `collide` with distance lower bound, security margin 0, break distance 0.01 m;
  colliding = an overlap (distance ≤ 0) at a sample; free = the intervals t ± d_lb/V cover the path, a proof
  of no overlap *without margin* (0 < d ≤ 10 µm is free for HPP, colliding for ours).
- **HPP Progressive(tol = {tols} m)**: intervals widened by 2·tol/V (HPP: tol = "maximal penetration
  allowed"): free is **not a proof** (penetrations up to about tol can pass); colliding = an overlap at a sample.

Both sides check the same pairs on the same bodies (HPP's extra pairs deactivated); ground truth on
disagreements: `ompl_exact.Judge` (coal's exact distance, independent of both checkers) plus the exact
distance at each witness. Times: the deciding call only (our `check`, HPP's `validate`), after a warm-up
on {WARMUP_SEGMENTS} segments, one process each, sequentially on the same machine."""


def format_report(comparisons: Sequence[SceneComparison], environment: Mapping[str, object] | None = None,
                  hpp_version: str = HPP_VERSION) -> str:
    """Markdown report of one or more scenes; ``environment`` as :func:`ompl_exact_bench.report.environment`."""
    env = dict(environment or {})
    lines = [f"# Exact segment checker vs HPP continuous validation (hpp-core {hpp_version})", ""]
    if env:
        v = env.get("versions", {})
        lines += [f"Command: `{env.get('command', '')}`  ", f"Date: {env.get('date', '')}; host {env.get('host', '')}, "
                  f"{env.get('cpu_count', '?')} CPUs; ompl-exact {v.get('ompl-exact')}, pin {v.get('pin')}, "
                  f"coal {v.get('coal')} (HPP: its own cmeel build of pinocchio/coal).", ""]
    tols = [float(r.label.split("(")[1].rstrip(")")) for c in comparisons for r in c.runs
            if r.label.startswith("HPP Progressive(")]
    lines += [semantics(tols), ""]
    for c in comparisons:
        lines += [format_scene(c), ""]
    return "\n".join(lines).rstrip() + "\n"
