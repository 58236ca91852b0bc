"""The paper's published numbers (Schwarzer, Saha & Latombe, "Exact Collision Checking of Robot
Paths", WAFR 2002, section 3.2, 3.3 and 4) as data, keyed by the figure of the example.

Measured on a 1 GHz Pentium III with the authors' C++ implementation: compare *ratios* with ours,
not absolute times. Keys are the ``Scene.paper`` strings of the built-in scenes (``"Fig. 6(a)"``).
"""

from __future__ import annotations

__all__ = ["TABLE1", "TABLE2", "TABLE3", "TABLE4", "TABLE5", "FIG5", "row", "SCENE_OF"]

#: Which built-in scene stands for which example of the paper.
SCENE_OF = {
    "Fig. 1": "tori",
    "Fig. 6(a)": "cage",
    "Fig. 6(b)": "cage-gun",
    "Fig. 7(a)": "machine-tool",
    "Fig. 7(b)": "workshop",
    "Fig. 7(c)": "car-body",
    "Fig. 8": "lattice",
    "Table 5 (*)": "lattice-9",
}

#: Table 1: average numbers of BV pairs / triangle pairs tested per query (units as printed in the
#: paper) by a pure collision checker ("coll"), GREEDY-DIST with δ = 0 ("new"), exact distance
#: ("dist") and 0.5-approximate distance ("approx"); μ and μ' [%] = mean lower bound of GREEDY-DIST
#: / of the approximate algorithm, as a fraction of the exact distance, on free configurations.
TABLE1 = {
    "Fig. 1": {"coll": (2.1, 0.03), "new": (2.1, 0.03), "dist": (822, 226), "approx": (8.0, 0.17),
               "mu": 78, "mu_approx": 59},
    "Fig. 6(a)": {"coll": (11, 0.12), "new": (13, 0.15), "dist": (502, 51), "approx": (29, 0.66),
                  "mu": 91, "mu_approx": 64},
    "Fig. 6(b)": {"coll": (4.8, 0.17), "new": (4.7, 0.14), "dist": (466, 47), "approx": (23, 0.78),
                  "mu": 88, "mu_approx": 63},
    "Fig. 7(a)": {"coll": (14, 0.52), "new": (14, 0.45), "dist": (2342, 458), "approx": (69, 2.4),
                  "mu": 65, "mu_approx": 60},
    "Fig. 7(b)": {"coll": (73, 2.1), "new": (85, 2.2), "dist": (1363, 216), "approx": (174, 6.6),
                  "mu": 52, "mu_approx": 57},
    "Fig. 7(c)": {"coll": (44, 0.52), "new": (52, 0.66), "dist": (1845, 215), "approx": (172, 4.2),
                  "mu": 58, "mu_approx": 59},
}

#: Table 2: ms per segment, 1,000 random colliding segments with free endpoints.
TABLE2 = {
    "Fig. 6(a)": {"simple": 2.04, "new": 2.97},
    "Fig. 6(b)": {"simple": 2.18, "new": 3.38},
    "Fig. 7(a)": {"simple": 0.96, "new": 0.99},
    "Fig. 7(b)": {"simple": 2.2, "new": 1.3},
    "Fig. 7(c)": {"simple": 3.2, "new": 15},
}

#: Table 3: ms per segment, 1,000 random free segments; the simple checker at a resolution ε chosen
#: per example (the paper's c-space units, not OMPL's fraction of the extent), the new checker with
#: δ = 0.001 and δ = 0.01 (each on its own set of segments free at that δ).
TABLE3 = {
    "Fig. 6(a)": {"eps": 0.0120, "simple": 90, "new_1e-3": 44, "new_1e-2": 14},
    "Fig. 6(b)": {"eps": 0.0060, "simple": 104, "new_1e-3": 31, "new_1e-2": 14},
    "Fig. 7(a)": {"eps": 0.0012, "simple": 52, "new_1e-3": 26, "new_1e-2": 6.5},
    "Fig. 7(b)": {"eps": 0.0120, "simple": 56, "new_1e-3": 24, "new_1e-2": 6.6},
    "Fig. 7(c)": {"eps": 0.0120, "simple": 295, "new_1e-3": 81, "new_1e-2": 16},
}

#: Table 4: seconds per planning query (mean of 10 runs), SBL at resolution ε vs A-SBL (δ = 0.01).
TABLE4 = {
    "Fig. 6(a)": {"eps": 0.0120, "sbl": 83, "asbl": 44},
    "Fig. 6(b)": {"eps": 0.0060, "sbl": 17, "asbl": 4.80},
    "Fig. 7(a)": {"eps": 0.0012, "sbl": 3.20, "asbl": 2.10},
    "Fig. 7(b)": {"eps": 0.0120, "sbl": 1.20, "asbl": 0.81},
    "Fig. 7(c)": {"eps": 0.0120, "sbl": 85, "asbl": 52},
}

#: Table 5: random walk (segments tested, seconds) and smoothing (steps, seconds, σ = length after
#: smoothing as % of the length before).
TABLE5 = {
    "Fig. 1": {"walk_segments": 85_784, "walk_s": 898, "smooth_steps": 10_000, "smooth_s": 735, "sigma": 7},
    "Fig. 8": {"walk_segments": 6_795, "walk_s": 95, "smooth_steps": 2_000, "smooth_s": 83, "sigma": 17},
    "Table 5 (*)": {"walk_segments": 27_596, "walk_s": 8_079, "smooth_steps": 20_000, "smooth_s": 8_891, "sigma": 22},
}

#: Fig. 5 is a plot; the text quotes one value: λ_i overestimates the curve length of the end point
#: after 6 links "by a factor of about 6 on average" (bound / length ≈ 6), errors grow with i.
FIG5 = {"lambda_factor_at": {6: 6.0}, "links": tuple(range(1, 13)), "segments": 1000}


def row(table: dict, paper_key: str) -> dict | None:
    """The paper's row for an example (``Scene.paper``), or None when the paper has none."""
    return table.get(paper_key)
