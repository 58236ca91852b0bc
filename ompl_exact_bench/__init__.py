"""Benchmarks of the exact checker and planners: the paper's experiments (Tables 1–5, Fig. 5).

Logic lives here; ``ompl-exact bench`` and ``scripts/`` are thin wrappers. One module per idea:
``segments`` (exact vs OMPL's discrete validator on one segment set), ``greedy_dist``
(Table 1), ``bounds`` (Fig. 5), ``segments_tables`` (Tables 2 and 3), ``planners_table``
(Table 4), ``eps_rule`` (the paper's ε rule for SBL over a resolution sweep), ``time_split``
(where an A-SBL / SBL query spends its time), ``smoothing`` (Table 5), ``experiments``
(registry and runner), ``executors`` (local processes or Dask), ``report`` (Markdown, CSV,
PNG), ``paper`` (the paper's numbers).
"""

__all__ = ["segments", "greedy_dist", "bounds", "segments_tables", "planners_table", "eps_rule", "time_split",
           "smoothing", "experiments", "executors", "report", "paper", "cli"]
