"""Benchmarks of the exact checker and planners: the paper's experiments (Tables 1–5, Fig. 5) and ours.

The top floor of the project (tests/test_layout.py): it uses :mod:`ompl_exact`, :mod:`planners`
and :mod:`scenes`; ``ompl-exact bench`` (:mod:`ompl_exact.cli.bench`, through :mod:`run`) and
``scripts/`` are thin wrappers over it. One module per idea:

* the paper's experiments — ``greedy_dist`` (Table 1), ``bounds`` (Fig. 5), ``segments_tables``
  (Tables 2 and 3), ``planners_table`` (Table 4, with ``planners_compare``: time to a certified
  path, and ``eps_rule``: the paper's ε rule for SBL), ``smoothing`` (Table 5), ``paper`` (the
  paper's numbers);
* running them — ``registry`` (which module runs which experiment), ``experiments`` (the driver),
  ``executors`` (this process, local processes or Dask), ``report`` (Markdown, CSV, PNG), ``run``
  (``ompl-exact bench``);
* our own benchmarks — ``segments`` (exact vs OMPL's discrete validator on one segment set),
  ``static``, ``threads``, ``first_check``, ``levers``, ``link_shapes``, ``time_split`` (where an
  A-SBL / SBL query spends its time), ``judge_paths`` and ``judge_smoothing`` (returned paths
  judged independently), ``hpp`` (against HPP's continuous validation).
"""

__all__ = ["greedy_dist", "bounds", "segments_tables", "planners_table", "planners_compare", "eps_rule", "smoothing",
           "paper", "registry", "experiments", "executors", "report", "run", "segments", "static", "threads",
           "first_check", "levers", "link_shapes", "time_split", "judge_paths", "judge_smoothing", "hpp"]
