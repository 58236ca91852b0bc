"""Tests of planners.tree: the milestone trees of SBL / A-SBL (density grid, nearest index,
swap-remove slots, roots). Pure data structures: numpy only, no checker.

The nearest index is judged against brute force over the same milestones; removals (single
nodes, whole subtrees, transfers between trees as SBL does them) must keep every invariant that
:func:`planners.tree.check_trees` lists.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planners import lazy
from planners.tree import NearestIndex, Node, Tree, ancestors, check_trees, subtree


def brute(nodes, q, limit=math.inf):
    if not nodes:
        return None, math.inf
    d = [float(np.linalg.norm(n.q - q)) for n in nodes]
    i = int(np.argmin(d))
    return (nodes[i], d[i]) if d[i] <= limit else (None, math.inf)


def grow(tree: Tree, rng, n: int, dim: int, clustered: bool = True) -> list[Node]:
    """Random tree: each new node near a random existing node (like SBL's expansion)."""
    nodes = list(tree.nodes)
    if not nodes:
        root = Node(rng.uniform(-1, 1, dim), None, tree.index)
        tree.add(root, (0,))
        nodes.append(root)
    for _ in range(n):
        par = nodes[int(rng.integers(len(nodes)))]
        q = par.q + rng.normal(0, 0.1, dim) if clustered else rng.uniform(-3, 3, dim)
        node = Node(q, par, tree.index)
        par.children.append(node)
        tree.add(node, (int(np.floor(q[0] * 4)), int(np.floor(q[1] * 4))))
        nodes.append(node)
    return nodes


@pytest.mark.slow
@pytest.mark.parametrize("dim,clustered,brute_limit", [(2, True, 128), (6, True, 384), (36, True, 2304),
                                                       (6, False, 384), (6, True, 10**9)])
def test_nearest_equals_brute_force(dim, clustered, brute_limit):
    rng = np.random.default_rng(dim)
    tree = Tree(0, dim, brute_limit)
    grow(tree, rng, 3000, dim, clustered)          # pivot index from 64 nodes on: rebuilds at 64, 128, ... 2048
    assert tree.nn.indexed == (brute_limit < 3000 * dim)
    assert tree.nn.rebuilds >= (6 if tree.nn.indexed else 0)
    for _ in range(200):
        q = rng.uniform(-3, 3, dim) if rng.random() < 0.5 else tree.nodes[int(rng.integers(len(tree)))].q + \
            rng.normal(0, 0.05, dim)
        got, d = tree.nearest(q)
        want, dw = brute(tree.nodes, q)
        assert d == pytest.approx(dw, rel=1e-12, abs=1e-12)
        assert got is want or np.linalg.norm(got.q - q) == pytest.approx(dw, rel=1e-12)
        lim = dw * 0.999 if rng.random() < 0.5 else dw * 1.001
        got, d = tree.nearest(q, lim)
        assert (got is None) == (dw > lim)


def test_nearest_limit_is_inclusive_and_empty_index():
    nn = NearestIndex(2, brute_limit=0)
    assert nn.nearest(np.zeros(2)) == (None, math.inf)
    node = Node(np.array([3.0, 4.0]), None, 0)
    nn.add(node)
    assert nn.nearest(np.zeros(2), 5.0) == (node, 5.0)
    assert nn.nearest(np.zeros(2), 4.999) == (None, math.inf)
    nn.remove(node)
    assert len(nn) == 0 and nn.nearest(np.zeros(2)) == (None, math.inf)


@pytest.mark.slow
def test_removals_keep_invariants_and_nearest_exact():
    rng = np.random.default_rng(1)
    dim = 8
    tree = Tree(0, dim, brute_limit=512)            # index from 64 milestones on
    grow(tree, rng, 1500, dim)
    assert tree.nn.indexed
    for step in range(300):
        # remove a random leaf-or-subtree the way SBL deletes (cut, then remove the subtree)
        victim = tree.nodes[int(rng.integers(1, len(tree)))]
        if victim.parent is None:
            continue
        lazy.cut(victim)
        for u in subtree(victim):
            tree.remove(u)
        if step % 50 == 0:
            assert check_trees([tree]) == []
        q = rng.uniform(-1, 1, dim)
        got, d = tree.nearest(q)
        _, dw = brute(tree.nodes, q)
        assert d == pytest.approx(dw, rel=1e-12)
        if len(tree) < 50:
            grow(tree, rng, 200, dim)
    assert check_trees([tree]) == []
    # every cell list and the non-empty cell list agree; select() returns members only
    members = {id(n) for n in tree.nodes}
    for _ in range(100):
        assert id(tree.select(rng)) in members


def test_transfer_through_a_bridge_keeps_both_trees_consistent():
    """SBL's transfer: cut a tree edge, re-root the cut-off part at the bridge end, hang it below
    the other tree's bridge end; flags travel with their edges."""
    rng = np.random.default_rng(2)
    dim = 4
    trees = [Tree(0, dim, 256), Tree(1, dim, 256)]
    a_nodes = grow(trees[0], rng, 400, dim)
    grow(trees[1], rng, 400, dim)
    for n in a_nodes[1:]:
        n.safe = bool(rng.random() < 0.5)
    here = a_nodes[-1]                        # bridge end in tree 0
    there = trees[1].nodes[17]                # bridge end in tree 1
    chain = ancestors(here)
    edge = chain[len(chain) // 2]             # a tree edge on the path from the root to ``here``
    assert edge.parent is not None
    flags_before = {(id(n.parent), id(n)): n.safe for n in trees[0].nodes if n.parent is not None}
    lazy.cut(edge)
    lazy.reroot(here)
    here.parent, here.safe = there, True
    there.children.append(here)
    moved = subtree(here)
    for u in moved:
        trees[0].remove(u)
        trees[1].add(u, u.cell)
    assert check_trees(trees) == []
    assert len(trees[0]) + len(trees[1]) == 802
    # reversed edges keep their flags (the flag belongs to the edge, not the direction)
    for u in moved:
        if u is here:
            continue
        key = (id(u.parent), id(u))
        rev = (id(u), id(u.parent))
        assert flags_before.get(key, flags_before.get(rev)) == u.safe
    # nearest of the receiving tree sees the moved nodes
    got, d = trees[1].nearest(moved[-1].q)
    assert d == 0.0 and got is moved[-1]


def test_roots_are_removable_in_constant_time():
    tree = Tree(1, 2)
    roots = [Node(np.array([float(i), 0.0]), None, 1) for i in range(1000)]
    for r in roots:
        tree.add(r, (0,))
    assert len(tree.roots) == 1000
    for r in roots[::2]:
        tree.remove(r)
    assert [r.q[0] for r in tree.roots] == [float(i) for i in range(1, 1000, 2)]
    assert check_trees([tree]) == []
