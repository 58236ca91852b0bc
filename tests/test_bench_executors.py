"""Executors of the benchmarks: per-item seeds, and identical results in this process, in a local
process pool and on a Dask cluster (LocalCluster on loopback with 2 worker processes)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import HANG_S, call_with_timeout
from ompl_exact.errors import InvalidArgumentError, OmplExactError
from ompl_exact_bench import executors as ee
from ompl_exact_bench import experiments as ex

# A tiny mix: pure numerics + Pinocchio (bounds) and coal queries on meshes (greedy-dist).
CASES = [("bounds", ["planar", "ur5"], 6), ("greedy-dist", ["cage"], 4)]


def run_all(executor) -> list[dict]:
    return [ex.deterministic(ex.run_experiment(name, scenes=sc, n=n, seed=11, executor=executor, write=False,
                                               progress=False))
            for name, sc, n in CASES]


@pytest.fixture(scope="module")
def serial():
    return run_all(ee.SerialExecutor())


def test_item_seeds_are_stable_and_distinct():
    a = ee.item_rng(5, "bounds", "planar", 3).random(4)
    assert np.array_equal(a, ee.item_rng(5, "bounds", "planar", 3).random(4))
    for other in [(6, "bounds", "planar", 3), (5, "greedy-dist", "planar", 3), (5, "bounds", "ur5", 3),
                  (5, "bounds", "planar", 4), (5, "bounds", "planar", 3, "x")]:
        assert not np.array_equal(a, ee.item_rng(*other).random(4))


def test_results_do_not_depend_on_chunking(serial, monkeypatch):
    exp = ex.experiment("bounds")
    monkeypatch.setattr(exp, "chunk", 1)
    again = ex.deterministic(ex.run_experiment("bounds", scenes=["planar", "ur5"], n=6, seed=11, write=False,
                                               progress=False))
    assert [len(r["records"]) for r in again["main"]] == [1] * 12
    flat = lambda d: [rec for r in d["main"] for rec in r["records"]]  # noqa: E731
    assert flat(again) == flat(serial[0])


def test_local_process_pool_gives_identical_results(serial):
    with ee.LocalExecutor(2) as pool:
        assert pool.start_method in ("forkserver", "spawn")
        assert run_all(pool) == serial


@pytest.mark.slow
def test_dask_local_cluster_gives_identical_results(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        with ee.DaskExecutor(cluster.scheduler_address) as dask:
            assert dask.workers == 2
            assert run_all(dask) == serial


def test_unreachable_dask_scheduler_fails_with_a_typed_error():
    pytest.importorskip("distributed")
    with pytest.raises(ee.ExecutorUnavailableError, match="cannot reach a Dask scheduler") as info:
        call_with_timeout(HANG_S, ee.DaskExecutor, "tcp://127.0.0.1:9", timeout=2.0)
    assert isinstance(info.value, OmplExactError) and isinstance(info.value, ConnectionError)


@pytest.mark.parametrize("address", ["", "not an address", "http://x:1/y", "tcp://host:port:9"])
def test_malformed_dask_address(address):
    with pytest.raises(InvalidArgumentError, match="--dask"):
        ee.DaskExecutor(address)


def test_failing_trial_names_the_trial(monkeypatch):
    task = ee.Task("bounds", "nowhere", 0, (0, 1), 0, {})
    with pytest.raises(ee.TrialError, match="bounds/main/nowhere#0"):
        ee.execute(task)


def test_executor_arguments():
    assert isinstance(ee.make_executor(), ee.SerialExecutor)
    with pytest.raises(InvalidArgumentError):
        ee.make_executor(workers=2, dask="tcp://127.0.0.1:8786")
    with pytest.raises(InvalidArgumentError):
        ee.LocalExecutor(0)


def test_dask_scheduler_without_workers_is_refused():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1", dashboard_address=None) as cluster:
        with pytest.raises(ee.ExecutorUnavailableError, match="no workers"):
            call_with_timeout(HANG_S, ee.DaskExecutor, cluster.scheduler_address, timeout=1.0)
