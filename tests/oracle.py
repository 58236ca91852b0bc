"""The test-suite's independent oracle: the library's judge (:mod:`ompl_exact.judge`:
conservative advancement with coal's exact distances and a crude motion bound of its own, no
code shared with the checker) with a pair set the tests state explicitly.

The pair set matters as much as the distances: every pair of bodies on different Pinocchio
joints, minus an *explicit* list of excluded body pairs — for robots from files, the links the
URDF makes adjacent and the SRDF disables, parsed here from the XML by :func:`urdf_exclusions`.
A pair the world silently drops is therefore still checked here, and a test fails.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable
from pathlib import Path

from ompl_exact.judge import Judge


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
        for child, (name, _kind, parent) in parent_joint.items():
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

    def __init__(self, world, excluded: Iterable[frozenset[str]] = ()):
        super().__init__(world, excluded=list(excluded))

    def check(self, qa, qb, floor: float = 2.5e-4, contact: float = 0.0):
        return super().check(qa, qb, spacing=floor, contact=contact)

    def path_collides(self, path, floor: float = 2.5e-4) -> bool:
        return self.path(path, spacing=floor).collides
