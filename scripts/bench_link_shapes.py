"""Smoothing speed with the linkage scenes' links as surface meshes vs convex solids, on the same
walk path, in alternating rounds (ompl_exact_bench.link_shapes). Example::

    python scripts/bench_link_shapes.py --scene tori --steps 3000 --rounds 2
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ompl_exact_bench import link_shapes


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", default="tori", help="linkage scene: tori, lattice, lattice-9 (default tori)")
    p.add_argument("--steps", type=int, default=3000, help="smoothing steps per run (default 3000)")
    p.add_argument("--rounds", type=int, default=2, help="alternating rounds (default 2)")
    p.add_argument("--seed", type=int, default=0, help="walk and smoothing seed (default 0)")
    p.add_argument("--out", type=Path, help="also write the Markdown table here")
    args = p.parse_args(argv)
    text = link_shapes.markdown(args.scene, link_shapes.compare(args.scene, args.steps, args.rounds, args.seed))
    print(text, end="")
    if args.out is not None:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
