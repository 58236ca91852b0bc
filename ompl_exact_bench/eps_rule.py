"""The paper's ε rule for the SBL baseline (§4.2, Table 4), from an SBL resolution sweep.

The paper ran SBL at "the coarsest ε giving 10/10 collision-free paths" and compared A-SBL with
that. Here the sweep is a set of ``ompl-exact bench planners`` result documents, each holding SBL
alone at one resolution (``--param 'planners=["SBL"]' --param resolution=EPS``). Per scene:

* the *rule ε* is the coarsest resolution of the sweep at which every run was solved and every
  returned path was proven contact-free by a fresh exact checker (the audit, at the 10 µm
  margin — the exact checker's own proof, not an independent judge);
  finer resolutions are not consulted (the paper stops at the first one that works);
* the ratio SBL/A-SBL is taken from a *comparison* document that ran both planners in one run with
  SBL at the rule ε (``--param 'planners=["ASBL", "SBL"]' --param resolution=RULE_EPS --scenes
  ...``): on a shared machine only times from one run are comparable (the same seeded A-SBL
  runs can differ by more than the SBL/A-SBL ratio between two runs). Without
  such a document the sweep's SBL mean is set against the comparison documents' A-SBL mean and
  flagged as "separate runs".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from . import paper, report

__all__ = ["rule", "write_markdown"]


def _sbl(doc: dict, scene: str) -> dict | None:
    return ((doc.get("summary") or {}).get(scene) or {}).get("configs", {}).get("SBL")


def _resolution(doc: dict, scene: str) -> float | None:
    res = ((doc.get("params") or {}).get("resolutions") or {}).get(scene) or {}
    return float(res["resolution"]) if "resolution" in res else None


def rule(sweep: Mapping[float, dict], compare: Sequence[dict]) -> dict:
    """Per scene: the rule ε, SBL's and A-SBL's mean time [s] and their ratio.

    Args:
        sweep: {resolution (fraction of the maximum extent): planners result document with SBL}.
        compare: planners result documents holding ASBL (and, ideally, SBL at the rule ε in the
            same run); for each scene the first document with both is used, else the first with ASBL.

    Returns:
        {scene: {"eps": rule resolution or None, "ladder": [(eps, free paths, runs, mean s)],
        "sbl_s", "asbl_s", "sbl_over_asbl", "same_run": bool, "sbl_free": "k/n" behind sbl_s, "paper"}}.
    """
    scenes = []
    for doc in [*compare, *sweep.values()]:
        scenes += [sc for sc in (doc.get("summary") or {}) if sc not in scenes]
    out = {}
    for scene in scenes:
        ladder = []
        for eps in sorted(sweep, reverse=True):                         # coarse → fine
            s = _sbl(sweep[eps], scene)
            if s is not None:
                ladder.append((float(eps), int(s["collision_free"]), int(s["runs"]), s["mean_s"],
                               int(s["solved"])))
        chosen = next((x for x in ladder if x[4] == x[2] and x[1] == x[2] and x[2] > 0), None)
        with_asbl = [d for d in compare if ((d.get("summary") or {}).get(scene) or {}).get("configs", {}).get("ASBL")]
        pair = next((d for d in with_asbl if chosen and _sbl(d, scene) is not None
                     and _resolution(d, scene) == chosen[0]), None)
        ref = pair or (with_asbl[0] if with_asbl else None)
        asbl_s = ref["summary"][scene]["configs"]["ASBL"]["mean_s"] if ref else None
        sbl_s = (_sbl(pair, scene)["mean_s"] if pair else chosen[3]) if chosen else None
        # Free SBL paths behind sbl_s: another run draws other seeds, so the rule ε may not give
        # 10/10 there (the rule is a statistic over 10 seeded runs, not a property of ε).
        src = _sbl(pair, scene) if pair else None
        sbl_free = (f"{src['collision_free']}/{src['runs']}" if src else
                    f"{chosen[1]}/{chosen[2]}" if chosen else None)
        paper_of = next((((d.get("summary") or {}).get(scene) or {}).get("paper")
                         for d in [*compare, *sweep.values()] if scene in (d.get("summary") or {})), None)
        out[scene] = {
            "paper": paper_of, "eps": chosen[0] if chosen else None, "ladder": [x[:4] for x in ladder],
            "sbl_s": sbl_s, "asbl_s": asbl_s, "sbl_over_asbl": report.ratio(sbl_s, asbl_s),
            "same_run": pair is not None, "sbl_free": sbl_free,
        }
    return out


def write_markdown(result: dict, sweep_label: str, compare_label: str) -> str:
    """The rule table beside the paper's Table 4 (Markdown)."""
    rows = []
    for scene, r in result.items():
        pr = paper.row(paper.TABLE4, r["paper"]) if r["paper"] else None
        ladder = ", ".join(f"{e:g}: {f}/{n}" for e, f, n, _ in r["ladder"])
        rows.append([f"{scene} ({r['paper']})", f"{r['eps']:g}" if r["eps"] is not None else "none",
                     r["sbl_s"], r["sbl_free"] or "–", r["asbl_s"], r["sbl_over_asbl"],
                     "same run" if r["same_run"] else "separate runs",
                     report.ratio(pr["sbl"], pr["asbl"]) if pr else None, ladder])
    lines = ["# SBL at the paper's ε rule vs A-SBL", "",
             "Rule ε: the coarsest resolution (OMPL's fraction of the maximum extent) at which SBL solved "
             "every run and every returned path was proven contact-free by a fresh exact checker "
             f"(sweep: {sweep_label}). "
             f"SBL and A-SBL times [s, mean over the runs] from {compare_label}; \"same run\" = both planners "
             "in one benchmark run with SBL at the rule ε (the only comparable times on a shared machine).", "",
             report.md_table(["scene (paper)", "rule ε", "SBL s", "SBL free paths", "A-SBL s", "SBL/A-SBL",
                              "times from", "paper SBL/A-SBL", "contact-free SBL paths per ε (sweep)"], rows)]
    return "\n".join(lines) + "\n"
