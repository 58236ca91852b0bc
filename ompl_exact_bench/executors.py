"""Where benchmark trials run: in this process, in a local process pool, or on a Dask cluster.

A *trial* (:class:`Task`) is a pure function of its identity — experiment, scene, task index, item
range, seed and parameters: every random number it draws comes from a generator seeded with
:func:`item_seed` (a ``numpy.random.SeedSequence`` whose spawn key is (experiment, scene, item,
stream)), and it builds its own checkers, so it does not depend on which process runs it or on
what that process ran before. Hence the three executors give identical results (timings aside):

* :class:`SerialExecutor` — in this process, one task after the other (``--workers 1``);
* :class:`LocalExecutor` — ``concurrent.futures.ProcessPoolExecutor`` with the ``forkserver``
  start method (``spawn`` where unavailable): workers start from a clean interpreter, never a
  fork of a process holding OMPL/Pinocchio objects (``--workers K``);
* :class:`DaskExecutor` — a ``dask.distributed`` scheduler (``--dask tcp://host:port``); the
  workers must be able to import ``ompl_exact`` (same installation). An unreachable scheduler
  raises :class:`ExecutorUnavailableError` after ``timeout`` seconds (5 by default).

Items are grouped into tasks only for scheduling: an item's result does not depend on the
chunk it is in. :func:`run_tasks` returns results in task order whatever the completion order,
and writes a progress line on stderr.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
import re
import socket
import sys
import threading
import time
import traceback
import zlib
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field

import numpy as np

from ompl_exact.errors import InvalidArgumentError, OmplExactError

from .registry import trial_module

__all__ = [
    "Task",
    "TrialError",
    "ExecutorUnavailableError",
    "item_seed",
    "item_rng",
    "SerialExecutor",
    "LocalExecutor",
    "DaskExecutor",
    "make_executor",
    "run_tasks",
    "execute",
    "Progress",
    "DEFAULT_DASK_TIMEOUT",
]

#: Seconds to wait for a Dask scheduler before giving up.
DEFAULT_DASK_TIMEOUT = 5.0


class ExecutorUnavailableError(OmplExactError, ConnectionError):
    """The requested executor cannot be used (scheduler unreachable, dask not installed, ...)."""


class TrialError(OmplExactError, RuntimeError):
    """A trial raised an exception; the message names the trial and the original error."""


@dataclass(frozen=True)
class Task:
    """One unit of work.

    Attributes:
        experiment: experiment name (``greedy-dist``, ...), selects the trial function.
        scene: scene name (or the experiment's own case name, e.g. ``planar``).
        index: task index within (experiment, scene, phase).
        items: ``(start, stop)``: the item indices this task computes (configurations,
            segments, runs...). Items are independent of each other.
        seed: the experiment's base seed.
        params: JSON-compatible parameters (identical for all tasks of a phase).
        phase: phase name for multi-phase experiments.
    """

    experiment: str
    scene: str
    index: int
    items: tuple[int, int]
    seed: int
    params: Mapping = field(default_factory=dict)
    phase: str = "main"

    @property
    def label(self) -> str:
        return f"{self.experiment}/{self.phase}/{self.scene}#{self.index} items {self.items[0]}..{self.items[1] - 1}"


def _key(text: str) -> int:
    return zlib.crc32(text.encode("utf-8"))


def item_seed(seed: int, experiment: str, scene: str, item: int, stream: str = "") -> np.random.SeedSequence:
    """The seed sequence of one item: a pure function of its identity (stable across processes)."""
    return np.random.SeedSequence(int(seed), spawn_key=(_key(experiment), _key(scene), int(item), _key(stream)))


def item_rng(seed: int, experiment: str, scene: str, item: int, stream: str = "") -> np.random.Generator:
    """``numpy.random.Generator`` seeded with :func:`item_seed`."""
    return np.random.default_rng(item_seed(seed, experiment, scene, item, stream))


def _trial_function(experiment: str) -> Callable:
    return importlib.import_module(trial_module(experiment)).run_trial


def execute(task: Task) -> dict:
    """Run one task (in whatever process this is) and return its JSON-compatible result.

    Raises :class:`TrialError` with the task label and the original traceback's last line.
    """
    t0 = time.perf_counter()
    try:
        out = _trial_function(task.experiment)(task)
    except Exception as exc:  # noqa: BLE001 — re-raised typed, with the task identity
        tb = traceback.format_exc()
        raise TrialError(f"trial {task.label} failed: {type(exc).__name__}: {exc}\n{tb}") from None
    # A trial returns its records, or {"records": [...], "attachments": {...}} (e.g. log files' text).
    records, attachments = (out["records"], out.get("attachments")) if isinstance(out, dict) else (out, None)
    return {"experiment": task.experiment, "phase": task.phase, "scene": task.scene, "index": task.index,
            "items": list(task.items), "records": records, "attachments": attachments,
            "worker": {"host": socket.gethostname(), "pid": os.getpid(),
                       "seconds": time.perf_counter() - t0}}


# ---------------------------------------------------------------------------- executors
class SerialExecutor:
    """Runs tasks one after the other in this process."""

    name = "serial"
    workers = 1

    def map_unordered(self, fn: Callable, tasks: Sequence[Task]) -> Iterator[tuple[int, object]]:
        for i, t in enumerate(tasks):
            yield i, fn(t)

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def describe(self) -> str:
        return "this process (serial)"


def _start_method() -> str:
    methods = multiprocessing.get_all_start_methods()
    return "forkserver" if "forkserver" in methods else "spawn"


class LocalExecutor(SerialExecutor):
    """A pool of ``workers`` local processes (forkserver, else spawn)."""

    name = "local"

    def __init__(self, workers: int):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InvalidArgumentError(f"--workers must be an integer >= 1, got {workers!r}")
        self.workers = workers
        self.start_method = _start_method()
        self._pool = ProcessPoolExecutor(max_workers=workers,
                                         mp_context=multiprocessing.get_context(self.start_method))

    def map_unordered(self, fn: Callable, tasks: Sequence[Task]) -> Iterator[tuple[int, object]]:
        futures = {self._pool.submit(fn, t): i for i, t in enumerate(tasks)}
        pending = set(futures)
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in done:
                    yield futures[f], f.result()
        finally:
            for f in pending:
                f.cancel()

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def describe(self) -> str:
        return f"{self.workers} local worker processes ({self.start_method})"


_ADDRESS = re.compile(r"^(?:(tcp|tls|ucx|inproc|ws|wss)://)?[^\s/:]+(?::\d{1,5})?$")


class DaskExecutor(SerialExecutor):
    """Tasks on a ``dask.distributed`` cluster reached at ``address``.

    Raises:
        InvalidArgumentError: malformed address.
        ExecutorUnavailableError: dask.distributed not installed, or no scheduler answers within
            ``timeout`` seconds.
    """

    name = "dask"

    def __init__(self, address: str, timeout: float = DEFAULT_DASK_TIMEOUT):
        if not isinstance(address, str) or not _ADDRESS.match(address.strip()):
            raise InvalidArgumentError(f"--dask expects a scheduler address like tcp://host:8786, got {address!r}")
        try:
            from distributed import Client  # noqa: PLC0415
        except ImportError as exc:
            raise ExecutorUnavailableError(
                "--dask needs dask.distributed: pip install 'dask[distributed]' (the 'dask' extra)") from exc
        self.address = address.strip()
        self.timeout = float(timeout)
        t0 = time.monotonic()
        try:
            self._client = Client(self.address, timeout=f"{self.timeout}s", set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ExecutorUnavailableError(
                f"cannot reach a Dask scheduler at {self.address!r} within {self.timeout:g} s "
                f"({type(exc).__name__}; waited {time.monotonic() - t0:.1f} s)") from None
        try:
            self._client.wait_for_workers(1, timeout=self.timeout)
        except (TimeoutError, OSError) as exc:
            self._client.close()
            raise ExecutorUnavailableError(
                f"the Dask scheduler at {self.address!r} has no workers (waited {self.timeout:g} s)") from exc
        self.workers = max(1, len(self._client.scheduler_info().get("workers", {})))

    def map_unordered(self, fn: Callable, tasks: Sequence[Task]) -> Iterator[tuple[int, object]]:
        from distributed import as_completed  # noqa: PLC0415

        stamp = f"{os.getpid()}-{time.time_ns()}"
        keys = [f"ompl-exact-{t.experiment}-{t.phase}-{t.scene}-{t.index}-{stamp}" for t in tasks]
        futures = self._client.map(fn, list(tasks), key=keys, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for f in as_completed(futures, loop=self._client.loop):
                yield index[f.key], f.result()
        finally:
            self._client.cancel([f for f in futures if not f.done()])

    def close(self) -> None:
        self._client.close()

    def describe(self) -> str:
        return f"Dask scheduler {self.address} ({self.workers} workers)"


def make_executor(workers: int | None = None, dask: str | None = None,
                  timeout: float = DEFAULT_DASK_TIMEOUT) -> SerialExecutor:
    """The executor for ``--workers`` / ``--dask`` (serial for ``workers`` None or 1)."""
    if dask is not None and workers not in (None, 1):
        raise InvalidArgumentError("--workers and --dask are mutually exclusive")
    if dask is not None:
        return DaskExecutor(dask, timeout)
    if workers is None or workers == 1:
        return SerialExecutor()
    return LocalExecutor(workers)


# ---------------------------------------------------------------------------- running
class Progress:
    """A one-line progress indicator on stderr: tasks done, elapsed time, estimate of the time left.

    Redrawn on every completion (at most ~2 per second) and, while tasks run, every
    ``heartbeat`` seconds from a background thread, so long single trials show the clock moving.
    """

    def __init__(self, label: str, total: int, enabled: bool = True, stream=None, heartbeat: float = 5.0):
        self.label, self.total, self.enabled = label, total, enabled
        self.stream = stream or sys.stderr
        self.t0 = time.perf_counter()
        self._last = 0.0
        self.done = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = None
        if enabled and heartbeat > 0:
            self._thread = threading.Thread(target=self._beat, args=(heartbeat,), daemon=True)
            self._thread.start()

    def _beat(self, every: float) -> None:
        while not self._stop.wait(every):
            self._draw(force=True)

    def update(self, done: int) -> None:
        self.done = done
        self._draw(force=done >= self.total)
        if done >= self.total:
            self.close()

    def close(self) -> None:
        self._stop.set()

    def _draw(self, force: bool) -> None:
        if not self.enabled:
            return
        with self._lock:
            now = time.perf_counter()
            done = self.done
            if not force and now - self._last < 0.5:
                return
            if self._stop.is_set() and done < self.total:
                return
            self._last = now
            elapsed = now - self.t0
            eta = "" if done == 0 or done >= self.total else f", ~{elapsed / done * (self.total - done):.0f} s left"
            width = 24
            filled = int(width * done / self.total) if self.total else width
            bar = "#" * filled + "." * (width - filled)
            self.stream.write(f"\r  {self.label} [{bar}] {done}/{self.total} tasks, {elapsed:.0f} s{eta}   ")
            if done >= self.total:
                self.stream.write("\n")
            self.stream.flush()


def run_tasks(executor: SerialExecutor, tasks: Sequence[Task], label: str = "",
              progress: bool = True) -> list[dict]:
    """Run ``tasks`` on ``executor``; results in task order (see module docstring)."""
    tasks = list(tasks)
    results: list[dict | None] = [None] * len(tasks)
    bar = Progress(label or (tasks[0].experiment if tasks else ""), len(tasks), progress)
    bar.update(0)
    done = 0
    try:
        for i, res in executor.map_unordered(execute, tasks):
            results[i] = res
            done += 1
            bar.update(done)
    finally:
        bar.close()
    missing = [tasks[i].label for i, r in enumerate(results) if r is None]
    if missing:
        raise TrialError(f"{len(missing)} trials returned no result (first: {missing[0]})")
    return results  # type: ignore[return-value]


def chunks(n: int, size: int) -> list[tuple[int, int]]:
    """``[0, n)`` cut into ranges of at most ``size`` items."""
    size = max(1, int(size))
    return [(a, min(a + size, n)) for a in range(0, n, size)]

