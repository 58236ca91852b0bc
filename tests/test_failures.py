"""Failures mid-check, threads and η hygiene: a "free" must stay a proof when things go wrong.

* Failure atomicity: a query that raises (injected on the N-th query, N over the whole check),
  and a KeyboardInterrupt landing at any line of the Python checker, leave every cached state
  usable or dropped — re-checking colliding segments and paths still finds the collision (the
  Python spec keeps no state between calls; the compiled core's cache is what is at stake).
* Threads: one checker per thread on a shared world gives the sequential verdicts; a second
  thread entering a busy checker gets ConcurrentUseError.
* η hygiene: values that are no bound are answered with η = 0 after one retry (or, too many in
  one check, raise CertificationError), as in the compiled core; they never certify.
"""

from __future__ import annotations

import math
import sys
import threading

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
import ompl_exact.reference as kernel_module
from conftest import free_configurations, robot_oracle
from ompl_exact.distance import ROUNDING_SLACK, UNBOUNDED, eta_from_bound
from oracle import assert_free

BACKENDS = ["python", "compiled"]


# ------------------------------------------------------------------ fault injection
class _Fault(Exception):
    pass


def _arm(checker, n: int) -> None:
    """Make the checker's ``n``-th η query from now raise (n <= 0 disarms)."""
    if checker.backend == "compiled":
        checker._engine._engine.inject_fault(max(n, 0))
        return
    kernel = checker._engine.kernel
    kernel.__dict__.pop("eta", None)  # the class method again
    if n <= 0:
        return
    real = kernel.eta
    left = [n]

    def eta(*args, **kwargs):
        left[0] -= 1
        if left[0] == 0:
            raise _Fault("injected")
        return real(*args, **kwargs)

    kernel.eta = eta


def _cold(world, path):
    return oe.PathChecker(world, 0.0, cache_size=0, probe_depth=0, backend="python").check(path)


def graze_world() -> oe.CollisionWorld:
    """A 1 cm sphere sliding along x past a 1 mm wire it cuts 50 µm deep at x = 0 (one thin
    collision, inside a single queue entry at every level), and a block at x ≥ 0.85."""
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slide", np.array([1e3]), np.array([1e3]),
                       np.array([-1.0]), np.array([1.0]))
    gm = pin.GeometryModel()
    gm.addGeometryObject(pin.GeometryObject("ball", j, 0, pin.SE3.Identity(), coal.Sphere(0.01)))
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_obstacle("wire", coal.Capsule(0.0005, 0.5), [0.0, 0.01 + 0.0005 - 5e-5, 0.0])
    w.add_obstacle("block", coal.Box(0.3, 0.3, 0.3), [1.0, 0.0, 0.0])
    return w


@pytest.fixture(scope="module")
def resumable():
    """(world, a, b, c): checking [a, b, c] stops at the collision at c while the grazing segment
    (a, b) is left undecided in the cache — the state a failure must not corrupt."""
    w = graze_world()
    a, b, c = np.array([-0.6]), np.array([0.55]), np.array([0.95])
    r = oe.PathChecker(w, 0.0, probe_depth=0, backend="python").check([a, b, c])
    assert not r.free and r.segment == 1 and r.segment_status[0] is None
    assert not _cold(w, [a, b]).free
    return w, a, b, c


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_failing_query_never_loses_an_interval(resumable, backend):
    w, a, b, c = resumable
    probe = oe.PathChecker(w, 0.0, probe_depth=0, backend=backend)
    probe.check([a, b, c])
    queries = probe.check([a, b]).stats.pair_queries  # work left on (a, b) after the first call
    assert queries > 5
    failures = 0
    for n in range(1, queries + 2):
        pc = oe.PathChecker(w, 0.0, probe_depth=0, backend=backend)
        assert not pc.check([a, b, c]).free
        _arm(pc, n)
        try:
            r = pc.check([a, b])
        except (_Fault, RuntimeError):
            failures += 1
        else:
            assert not r.free
        _arm(pc, 0)
        again = pc.check([a, b])
        assert not again.free and again.segment == 0, f"N={n}: the resumed segment was certified"
        assert not pc.check([a, b, c]).free
    assert failures >= queries - 1


@pytest.mark.parametrize("backend", BACKENDS)
def test_segment_checker_after_a_failure(ur5_thin, backend):
    rng = np.random.default_rng(8)
    segs = [tuple(free_configurations(ur5_thin, 2, rng)) for _ in range(12)]
    cold = [oe.SegmentChecker(ur5_thin, 1e-3, backend=backend).check(a, b).free for a, b in segs]  # its own backend
    sc = oe.SegmentChecker(ur5_thin, 1e-3, backend=backend)
    for n in (1, 2, 3, 5, 8, 13, 21):
        for (a, b), expected in zip(segs, cold):
            _arm(sc, n)
            try:
                sc.check(a, b)
            except (_Fault, RuntimeError):
                pass
            _arm(sc, 0)
            assert sc.check(a, b).free == expected


@pytest.mark.slow
def test_keyboard_interrupt_at_any_line(resumable):
    """A KeyboardInterrupt can land between any two bytecodes; raise one at the m-th line executed
    inside the Python checker and re-check: the collision is still found."""
    w, a, b, c = resumable
    files = ("checker.py", "path.py", "reference.py", "_exclusive.py", "world.py")
    interrupted = 0
    for m in range(1, 1500):
        pc = oe.PathChecker(w, 0.0, probe_depth=0, backend="python")
        pc.check([a, b, c])
        count = [0]

        def local(frame, event, arg):
            if event == "line":
                count[0] += 1
                if count[0] == m:
                    raise KeyboardInterrupt
            return local

        def tracer(frame, event, arg):
            return local if frame.f_code.co_filename.endswith(files) else None

        sys.settrace(tracer)
        try:
            pc.check([a, b])
        except KeyboardInterrupt:
            interrupted += 1
        finally:
            sys.settrace(None)
        assert not pc.check([a, b]).free, f"m={m}: certified after an interrupt"
    assert interrupted > 600


# ------------------------------------------------------------------ threads
@pytest.mark.parametrize("backend", BACKENDS)
def test_one_checker_per_thread_gives_the_sequential_verdicts(ur5_thin, backend):
    rng = np.random.default_rng(9)
    segs = [tuple(free_configurations(ur5_thin, 2, rng)) for _ in range(30)]
    seq = oe.SegmentChecker(ur5_thin, 1e-3, backend=backend)
    expected = [(r.free, r.t, r.pair) for r in (seq.check(a, b) for a, b in segs)]
    paths = [[segs[i][0], segs[i][1], segs[i + 1][0]] for i in range(0, 30, 3)]
    seq_path = oe.PathChecker(ur5_thin, 1e-3, backend=backend)
    expected_paths = [(r.free, r.segment, r.pair) for r in (seq_path.check(p) for p in paths)]
    results, errors = {}, []

    def work(i):
        try:
            sc = oe.SegmentChecker(ur5_thin, 1e-3, backend=backend)
            pc = oe.PathChecker(ur5_thin, 1e-3, backend=backend)
            order = list(range(len(segs)))[i % 3::] + list(range(len(segs)))[:i % 3]
            got = {j: (lambda r: (r.free, r.t, r.pair))(sc.check(*segs[j])) for j in order}
            got_paths = [(r.free, r.segment, r.pair) for r in (pc.check(p) for p in paths)]
            results[i] = ([got[j] for j in range(len(segs))], got_paths)
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # switch threads as often as possible (Python backend)
    try:
        threads = [threading.Thread(target=work, args=(i,)) for i in range(6)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(old)
    assert not errors, errors
    for i, (got, got_paths) in results.items():
        assert got == expected, f"thread {i}"
        assert got_paths == expected_paths, f"thread {i}"
    assert len(results) == 6


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_busy_checker_refuses_a_second_thread(ur5_thin, backend):
    rng = np.random.default_rng(10)
    a, b = free_configurations(ur5_thin, 2, rng)
    for make, call in ((oe.SegmentChecker, lambda c: c.check(a, b)), (oe.PathChecker, lambda c: c.check([a, b]))):
        checker = make(ur5_thin, 1e-3, probe_depth=0, backend=backend)  # no probe: η runs first
        inside, release = threading.Event(), threading.Event()
        target = checker._engine if backend == "compiled" else checker._engine.kernel
        name = ("check_path" if make is oe.PathChecker else "check_segment") if backend == "compiled" else "eta"
        real = getattr(target, name)

        def blocking(*args, **kwargs):
            inside.set()
            release.wait(10)
            return real(*args, **kwargs)

        setattr(target, name, blocking)
        out = []
        t = threading.Thread(target=lambda: out.append(call(checker)))
        t.start()
        assert inside.wait(10)
        with pytest.raises(oe.ConcurrentUseError, match="another thread"):
            call(checker)
        release.set()
        t.join()
        setattr(target, name, real)
        assert out and out[0].free == call(checker).free  # the first call finished normally


# ------------------------------------------------------------------ η hygiene
@pytest.mark.parametrize("lb", [math.nan, math.inf, -math.inf, 1e300, -0.5])
def test_values_that_are_no_bound_are_classified(lb):
    assert eta_from_bound(lb, 1e-3, 1e-6) is UNBOUNDED


def test_eta_slack_is_explicit():
    d = 0.25
    assert eta_from_bound(d - 1e-3, 1e-3, 1e-6) == pytest.approx(d - 1e-6 * (1 + d) - ROUNDING_SLACK, abs=1e-15)
    assert eta_from_bound(0.0, 0.0, 1e-6) < 0.0 < eta_from_bound(1e-5, 0.0, 1e-6)


@pytest.mark.slow
def test_unbounded_queries_give_eta_zero_and_never_certify(ur5_thin, monkeypatch):
    """Every 25th query gets no bound, nor does its retry: η = 0 there (sound, covering nothing),
    counted in the stats; the free verdicts stay proofs (the oracle judges them)."""
    real = kernel_module.eta_from_bound
    calls, retry = [0], [False]

    def flaky(lb, margin, tol):
        calls[0] += 1
        if retry[0] or calls[0] % 25 == 0:
            retry[0] = not retry[0]  # this query's retry gets no bound either
            return UNBOUNDED
        return real(lb, margin, tol)

    monkeypatch.setattr(kernel_module, "eta_from_bound", flaky)
    oracle = robot_oracle(ur5_thin, "ur5")
    sc = oe.SegmentChecker(ur5_thin, 1e-3, backend="python")
    rng = np.random.default_rng(11)
    free = unbounded = 0
    for _ in range(25):
        a, b = free_configurations(ur5_thin, 2, rng)
        try:
            r = sc.check(a, b)
        except oe.CertificationError:  # more than MAX_UNBOUNDED_PER_CHECK in this check
            continue
        unbounded += r.stats.unbounded
        if r.free:
            free += 1
            assert_free(oracle, a, b)
    assert unbounded > 20 and free > 3


def test_no_bound_at_all_raises_and_leaves_the_checker_sound(resumable, monkeypatch):
    w, a, b, c = resumable
    pc = oe.PathChecker(w, 0.0, probe_depth=0, backend="python")
    assert not pc.check([a, b, c]).free
    with monkeypatch.context() as m:
        m.setattr(kernel_module, "eta_from_bound", lambda *args: UNBOUNDED)
        with pytest.raises(oe.CertificationError, match="no usable distance bound.*ball"):
            pc.check([a, b])
    assert not pc.check([a, b]).free
