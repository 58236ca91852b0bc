"""Which module runs which experiment: the registry both the driver and the executors read.

=====================  ======================================  =========================================
experiment             module                                  paper
=====================  ======================================  =========================================
``greedy-dist``        :mod:`ompl_exact_bench.greedy_dist`     Table 1 (§3.2)
``bounds``             :mod:`ompl_exact_bench.bounds`          Fig. 5 (§3.3)
``colliding-segments`` :mod:`ompl_exact_bench.segments_tables` Table 2 (§4.1)
``free-segments``      :mod:`ompl_exact_bench.segments_tables` Table 3 (§4.1)
``planners``           :mod:`ompl_exact_bench.planners_table`  Table 4 (§4.2)
``smoothing``          :mod:`ompl_exact_bench.smoothing`       Table 5 (§4.3)
=====================  ======================================  =========================================

Module names, not modules: a worker process imports only the module of the trial it runs. The
driver (:mod:`ompl_exact_bench.experiments`) and the executors (:mod:`ompl_exact_bench.executors`)
both import this module, so neither imports the other.
"""

from __future__ import annotations

from ompl_exact.errors import UnknownNameError

__all__ = ["EXPERIMENTS", "ORDER", "trial_module"]

#: experiment name -> module defining it (attribute ``EXPERIMENTS[name]`` of that module's registry).
EXPERIMENTS = {
    "greedy-dist": "ompl_exact_bench.greedy_dist",
    "bounds": "ompl_exact_bench.bounds",
    "colliding-segments": "ompl_exact_bench.segments_tables",
    "free-segments": "ompl_exact_bench.segments_tables",
    "planners": "ompl_exact_bench.planners_table",
    "smoothing": "ompl_exact_bench.smoothing",
}

#: Order of ``ompl-exact bench all`` (free-segments before planners: planners reuse its ε).
ORDER = ("greedy-dist", "bounds", "colliding-segments", "free-segments", "planners", "smoothing")


def trial_module(name: str) -> str:
    """Module whose ``run_trial`` runs tasks of experiment ``name``."""
    if name not in EXPERIMENTS:
        raise UnknownNameError("experiment", name, EXPERIMENTS)
    return EXPERIMENTS[name]
