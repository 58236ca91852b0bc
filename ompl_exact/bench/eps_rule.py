"""The paper's ε rule for the SBL baseline (§4.2, Table 4), from an SBL resolution sweep.

The paper ran SBL at "the coarsest ε giving 10/10 collision-free paths" and compared A-SBL with
that. Here the sweep is a set of ``ompl-exact bench planners`` result documents, each holding SBL
alone at one resolution (``--param 'planners=["SBL"]' --param resolution=EPS``), and A-SBL comes
from the main Table 4 document. Per scene:

* the *rule ε* is the coarsest resolution of the sweep at which every run was solved and every
  returned path was really collision-free (independent exact audit, contact at the 10 µm margin);
  finer resolutions are not consulted (the paper stops at the first one that works);
* SBL's time is its mean over the runs at the rule ε (unsolved runs would count as the time limit,
  but at the rule ε every run was solved), A-SBL's the main document's mean.

Times from different processes: the sweep and the main run are separate runs on the same machine;
the ratio compares means measured at different moments (stated in the output).
"""

from __future__ import annotations

from collections.abc import Mapping

from . import paper, report

__all__ = ["rule", "write_markdown"]


def _sbl(doc: dict, scene: str) -> dict | None:
    return ((doc.get("summary") or {}).get(scene) or {}).get("configs", {}).get("SBL")


def rule(sweep: Mapping[float, dict], main: dict) -> dict:
    """Per scene of ``main``: the rule ε, SBL's and A-SBL's mean time [s] and their ratio.

    Args:
        sweep: {resolution (fraction of the maximum extent): planners result document with SBL}.
        main: the Table 4 result document (must hold ASBL).

    Returns:
        {scene: {"eps": rule resolution or None, "ladder": [(eps, free paths, runs, mean s)],
        "sbl_s", "asbl_s", "sbl_over_asbl", "paper"}}.
    """
    out = {}
    for scene, r in (main.get("summary") or {}).items():
        asbl = (r.get("configs") or {}).get("ASBL") or {}
        ladder = []
        for eps in sorted(sweep, reverse=True):                         # coarse → fine
            s = _sbl(sweep[eps], scene)
            if s is not None:
                ladder.append((float(eps), int(s["collision_free"]), int(s["runs"]), s["mean_s"],
                               int(s["solved"])))
        chosen = next((x for x in ladder if x[4] == x[2] and x[1] == x[2] and x[2] > 0), None)
        out[scene] = {
            "paper": r.get("paper"), "eps": chosen[0] if chosen else None,
            "ladder": [x[:4] for x in ladder],
            "sbl_s": chosen[3] if chosen else None, "asbl_s": asbl.get("mean_s"),
            "sbl_over_asbl": report.ratio(chosen[3] if chosen else None, asbl.get("mean_s")),
        }
    return out


def write_markdown(result: dict, sweep_label: str, main_label: str) -> str:
    """The rule table beside the paper's Table 4 (Markdown)."""
    rows = []
    for scene, r in result.items():
        pr = paper.row(paper.TABLE4, r["paper"]) if r["paper"] else None
        ladder = ", ".join(f"{e:g}: {f}/{n}" for e, f, n, _ in r["ladder"])
        rows.append([f"{scene} ({r['paper']})", f"{r['eps']:g}" if r["eps"] is not None else "none",
                     r["sbl_s"], r["asbl_s"], r["sbl_over_asbl"],
                     report.ratio(pr["sbl"], pr["asbl"]) if pr else None, ladder])
    lines = ["# SBL at the paper's ε rule vs A-SBL", "",
             "Rule ε: the coarsest resolution (OMPL's fraction of the maximum extent) at which SBL solved "
             "every run and every returned path was really collision-free. SBL times from the sweep "
             f"({sweep_label}), A-SBL from the main run ({main_label}): separate processes on the same "
             "machine.", "",
             report.md_table(["scene (paper)", "rule ε", "SBL s", "A-SBL s", "SBL/A-SBL", "paper SBL/A-SBL",
                              "collision-free SBL paths per ε"], rows)]
    return "\n".join(lines) + "\n"
