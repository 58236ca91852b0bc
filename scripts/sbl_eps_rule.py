"""SBL at the paper's ε rule (coarsest resolution with every path proven contact-free) vs A-SBL.

Reads an SBL resolution sweep — ``ompl-exact bench planners --param 'planners=["SBL"]'
--param resolution=EPS --out DIR`` for several EPS — and comparison runs holding A-SBL (ideally
with SBL at the rule ε in the same run), and prints (or writes) the rule table beside the paper's
ratios. Example::

    python scripts/sbl_eps_rule.py DIR/sbl-eps-* --compare DIR/rule-*/planners.json --out eps-rule.md

(results/eps-rule.md has the commands of the sweep and of the comparison runs.)
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ompl_exact.errors import InvalidArgumentError
from ompl_exact_bench import eps_rule, report


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep", nargs="+", type=Path, help="output directories of the SBL sweep (each with planners.json)")
    p.add_argument("--compare", type=Path, nargs="+", required=True,
                   help="planners.json files holding ASBL (and SBL at the rule ε, same run)")
    p.add_argument("--out", type=Path, help="also write the Markdown table here")
    args = p.parse_args(argv)
    docs = {}
    for d in args.sweep:
        path = d / "planners.json"
        if not path.is_file():
            raise InvalidArgumentError(f"{path}: not found (expected an 'ompl-exact bench planners' output directory)")
        doc = report.read_json(path)
        docs[float(doc["params"]["resolution"])] = doc
    for path in args.compare:
        if not path.is_file():
            raise InvalidArgumentError(f"{path}: not found (expected a planners.json)")
    compare = [report.read_json(path) for path in args.compare]
    text = eps_rule.write_markdown(eps_rule.rule(docs, compare),
                                   ", ".join(f"{e:g}" for e in sorted(docs, reverse=True)),
                                   ", ".join(str(p) for p in args.compare))
    report.emit(text, args.out)
    return 0


if __name__ == "__main__":
    report.script_main(main, "sbl_eps_rule")
