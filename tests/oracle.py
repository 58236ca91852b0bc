"""The test-suite's independent oracle: the library's judge (:mod:`ompl_exact.judge`:
conservative advancement with coal's exact distances and a crude motion bound of its own, no
code shared with the checker) with a pair set the tests state explicitly.

The pair set matters as much as the distances: every pair of bodies on different Pinocchio
joints, minus an *explicit* list of excluded body pairs — for robots from files, the links the
URDF makes adjacent and the SRDF disables, parsed here from the XML by :func:`urdf_exclusions`.
A pair the world silently drops is therefore still checked here, and a test fails.

The soundness assertions on a checker's verdicts are written once, here: a "free" verdict must be
judged free by the oracle (:func:`assert_free`, :func:`assert_path_free`), a collision's witness
must be a real (pseudo-)collision of a pair the oracle checks (:func:`assert_witness`);
:func:`assert_verdict_sound` / :func:`assert_verdicts_sound` / :func:`assert_path_verdict_sound`
apply the one that fits each verdict.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from ompl_exact.judge import Judge, Judgement

#: The oracle's default sample spacing near contact [m]: a quarter of the thinnest obstacle of the
#: suite's worlds (1 mm wires), so a missed contact would have to cut through less than that.
FLOOR = 2.5e-4


def urdf_exclusions(urdf: str | Path, srdf: str | Path | None = None, prefix: str = "") -> set[frozenset[str]]:
    """Body pairs (Pinocchio geometry names ``<prefix><link>_<k>``) a robot is modelled without.

    Read from the files, not from the world: two links are excluded when the SRDF disables them
    or when they are adjacent — the first moving joint above one of them is the parent moving
    joint of the other's (fixed joints merge links, as Pinocchio does; joints the world locks
    are still moving joints in the URDF, so locking excludes nothing more).
    """
    root = ET.parse(urdf).getroot()
    n_collisions = {link.get("name"): len(link.findall("collision")) for link in root.findall("link")}
    parent_joint = {}  # child link -> (joint name, type, parent link)
    for j in root.findall("joint"):
        parent_joint[j.find("child").get("link")] = (j.get("name"), j.get("type"), j.find("parent").get("link"))

    def moving_joint(link):  # first non-fixed joint above the link (None: the robot's root)
        while link in parent_joint:
            name, kind, parent = parent_joint[link]
            if kind != "fixed":
                return name
            link = parent
        return None

    def parent_moving(joint):
        for _child, (name, _kind, parent) in parent_joint.items():
            if name == joint:
                return moving_joint(parent)
        raise KeyError(joint)

    links = [ln for ln, n in n_collisions.items() if n]
    disabled = set()
    if srdf is not None:
        for el in ET.parse(srdf).getroot().iter("disable_collisions"):
            disabled.add(frozenset((el.get("link1"), el.get("link2"))))
    out = set()
    for a in links:
        for b in links:
            if a >= b:
                continue
            ja, jb = moving_joint(a), moving_joint(b)
            adjacent = (ja is not None and parent_moving(ja) == jb) or (jb is not None and parent_moving(jb) == ja)
            if adjacent or frozenset((a, b)) in disabled:
                for ka in range(n_collisions[a]):
                    for kb in range(n_collisions[b]):
                        out.add(frozenset((f"{prefix}{a}_{ka}", f"{prefix}{b}_{kb}")))
    return out


def chain_exclusions(names: list[str]) -> set[frozenset[str]]:
    """Consecutive bodies of a serial chain built in code (adjacent links)."""
    return {frozenset((a, b)) for a, b in zip(names, names[1:])}


class Oracle(Judge):
    """The library's independent judge (:class:`ompl_exact.judge.Judge`) with the test-suite's
    pair set: ``excluded`` is explicit (default: none), never the world's own pair list."""

    def __init__(self, world, excluded: Iterable[frozenset[str]] = (), clouds: str = "points"):
        super().__init__(world, excluded=list(excluded), clouds=clouds)

    def check(self, qa, qb, floor: float = FLOOR, contact: float = 0.0):
        return super().check(qa, qb, spacing=floor, contact=contact)

    def path_collides(self, path, floor: float = FLOOR) -> bool:
        return self.path(path, spacing=floor).collides


# ----------------------------------------------------------------------------- soundness assertions
def _q(q) -> str:
    return np.array2string(np.asarray(q, dtype=float), precision=6, separator=", ", max_line_width=10**6)


def assert_free(oracle: Judge, qa, qb, floor: float = FLOOR, contact: float = 0.0,
                what: str = "segment") -> Judgement:
    """A "free" verdict on the straight segment ``[qa, qb]`` holds: the oracle, sampling with
    ``floor`` [m] near contact, finds no pair within ``contact`` [m] (0: in contact). Returns the
    oracle's judgement (its ``min_distance`` [m] bounds a claimed clearance from above).

    ``oracle`` may be any :class:`~ompl_exact.judge.Judge` (``floor`` is then its ``spacing``)."""
    v = oracle.check(qa, qb, floor, contact)  # positional: an Oracle's floor, a Judge's spacing
    assert not v.collides, (
        f"{what} said free; the oracle found {v.pair} at t={v.t:.6f} with exact distance "
        f"{v.min_distance:.3g} m <= {contact:.3g} m (qa={_q(qa)}, qb={_q(qb)})")
    return v


def assert_path_free(oracle: Judge, path: Sequence[object], floor: float = FLOOR, what: str = "path") -> None:
    """A "free" verdict on a piecewise-linear path holds: :func:`assert_free` on every segment
    (a one-vertex path: its configuration)."""
    qs = [np.asarray(q, dtype=float) for q in path]
    assert qs, f"{what}: an empty path"
    for i, (a, b) in enumerate(zip(qs[:-1], qs[1:]) if len(qs) > 1 else [(qs[0], qs[0])]):
        assert_free(oracle, a, b, floor, what=f"{what}, segment {i},")


def assert_witness(oracle: Oracle, qa, qb, witness, what: str = "witness") -> float:
    """A collision witness on ``[qa, qb]`` is real: its ``pair`` is one the oracle checks, its ``q``
    is the segment's configuration at its ``t``, and that pair's exact distance there is at most
    its ``distance_bound`` [m] (a contact, or a pseudo-collision within the margin). ``witness`` is
    anything with those attributes (a segment or path result, a certificate's witness). Returns
    the exact distance [m]."""
    pair = None if witness.pair is None else tuple(witness.pair)
    assert pair in oracle.names, f"{what}: pair {pair} is not a pair the oracle checks"
    qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
    assert witness.t is not None and np.allclose(witness.q, qa + witness.t * (qb - qa), atol=1e-12), (
        f"{what} {pair}: q={_q(witness.q)} is not the segment's configuration at t={witness.t}")
    d = oracle.pair_distance(oracle.names.index(pair), witness.q)
    assert d <= witness.distance_bound + 1e-9, (
        f"{what} {pair} at t={witness.t:.6f}: exact distance {d:.6g} m > distance bound "
        f"{witness.distance_bound:.6g} m (q={_q(witness.q)})")
    return d


def assert_verdict_sound(oracle: Oracle, qa, qb, result, floor: float = FLOOR, what: str = "segment") -> bool:
    """A decided segment verdict (``free`` and, on collision, ``pair``, ``t``, ``q``,
    ``distance_bound``) is sound by the oracle: :func:`assert_free` or :func:`assert_witness`.
    Returns ``result.free``."""
    assert not getattr(result, "inconclusive", False), f"{what}: inconclusive where a verdict was expected"
    if result.free:
        assert_free(oracle, qa, qb, floor, what=what)
    else:
        assert_witness(oracle, qa, qb, result, what=f"{what}: witness")
    return bool(result.free)


def assert_verdicts_sound(oracle: Oracle, segments: Sequence[tuple[object, object]], results: Sequence[object],
                          floor: float = FLOOR) -> dict[str, int]:
    """:func:`assert_verdict_sound` on each ``(qa, qb)`` and its result; the count of each verdict
    (``{"free": n, "collision": m}``)."""
    segments, results = list(segments), list(results)
    assert len(segments) == len(results), (len(segments), len(results))
    counts = {"free": 0, "collision": 0}
    for i, ((qa, qb), r) in enumerate(zip(segments, results)):
        counts["free" if assert_verdict_sound(oracle, qa, qb, r, floor, what=f"segment {i}") else "collision"] += 1
    return counts


def assert_path_verdict_sound(oracle: Oracle, path: Sequence[object], result, floor: float = FLOOR,
                              what: str = "path") -> bool:
    """A decided path verdict is sound: free, :func:`assert_path_free`; colliding, the witness on
    segment ``result.segment`` is real (:func:`assert_witness`). Returns ``result.free``."""
    assert not getattr(result, "inconclusive", False), f"{what}: inconclusive where a verdict was expected"
    if result.free:
        assert_path_free(oracle, path, floor, what=what)
    else:
        s = result.segment
        assert s is not None and 0 <= s < max(len(path) - 1, 1), f"{what}: witness segment {s} of {len(path)} vertices"
        assert_witness(oracle, path[s], path[s + 1] if s + 1 < len(path) else path[s], result,
                       what=f"{what}, segment {s}: witness")
    return bool(result.free)
