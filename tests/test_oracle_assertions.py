"""The suite's soundness assertions (tests/oracle.py) can fail: a "free" on a segment through a
wire, and witnesses whose pair, configuration or distance bound is wrong, are each refused with a
message naming the segment, the pair and the distances. Real checker results on a real world,
edited where a wrong one is needed."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ompl_exact as oe
from oracle import (
    Oracle,
    assert_free,
    assert_path_free,
    assert_path_verdict_sound,
    assert_verdict_sound,
    assert_verdicts_sound,
    assert_witness,
)
from test_adversarial import slider_graze

A, B = np.array([-0.5]), np.array([0.5])


@pytest.fixture(scope="module")
def deep():
    """A sphere sliding 0.05 mm deep through a 1 mm wire: the segment [A, B] collides."""
    return slider_graze(-5e-5)


@pytest.fixture(scope="module")
def witness(deep):
    r = oe.SegmentChecker(deep, 0.0).check(A, B)
    assert not r.free
    return r


def test_a_free_verdict_through_the_wire_fails(deep, witness):
    oracle = Oracle(deep)
    with pytest.raises(AssertionError, match=r"segment 3 said free; the oracle found \('body', 'wire'\) at t="):
        assert_free(oracle, A, B, 1e-5, what="segment 3")
    with pytest.raises(AssertionError, match="the walk, segment 1, said free"):
        assert_path_free(oracle, [B, np.array([0.6]), A], 1e-5, what="the walk")
    free = dataclasses.replace(witness, free=True)
    with pytest.raises(AssertionError, match="exact distance"):
        assert_verdict_sound(oracle, A, B, free, 1e-5)
    with pytest.raises(AssertionError, match="segment 1 said free"):
        assert_verdicts_sound(oracle, [(A, A), (A, B)], [free, free], 1e-5)


def test_a_real_witness_passes_and_every_wrong_one_fails(deep, witness):
    oracle = Oracle(deep)
    d = assert_witness(oracle, A, B, witness)
    assert d <= witness.distance_bound + 1e-9
    assert assert_verdict_sound(oracle, A, B, witness) is False
    wrong = {
        "is not a pair the oracle checks": dataclasses.replace(witness, pair=("body", "nothing")),
        "is not the segment's configuration": dataclasses.replace(witness, q=witness.q + 1e-3),
        "> distance bound": dataclasses.replace(witness, distance_bound=d - 1e-6),
    }
    for message, bad in wrong.items():
        with pytest.raises(AssertionError, match=message):
            assert_witness(oracle, A, B, bad)
    # On a path, the witness is judged on the segment it names.
    path = [np.array([-0.9]), A, B]
    on_path = oe.PathChecker(deep, 0.0).check(path)
    assert not on_path.free and on_path.segment == 1
    assert assert_path_verdict_sound(oracle, path, on_path) is False
    with pytest.raises(AssertionError, match="segment 0: witness"):
        assert_path_verdict_sound(oracle, path, dataclasses.replace(on_path, segment=0))


def test_an_inconclusive_result_is_no_verdict(deep):
    r = oe.SegmentChecker(deep, 0.0, probe_depth=0, max_pair_queries=1).check(A, B)
    assert r.inconclusive
    with pytest.raises(AssertionError, match="inconclusive"):
        assert_verdict_sound(Oracle(deep), A, B, r)
