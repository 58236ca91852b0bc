"""Lazy path tests of the SBL planners: unchecked edges, bridges, and the subtree transfer.

These functions are the part of :class:`planners.sbl.SBLCore` that decides what a candidate
path costs and what a collision changes (module docstring of :mod:`planners.sbl`, steps 4-5):

* every edge carries the lazy flag ``safe`` (on the child :class:`~planners.tree.Node`); a path
  test hands the checker only the span between the first and the last unchecked edge, in one
  call, so that its path-level priority queue ranks them together (paper §3.4); edges it proves
  free become safe, even when the path as a whole fails;
* a colliding bridge changes nothing; a colliding tree edge is removed and the part cut off from
  its root — it holds the bridge end — is re-rooted there and transferred to the other tree
  through the bridge (SBL paper; OMPL's SBL.cpp deletes it instead), every edge keeping its flag;
* in single-tree mode (unsampleable goal) the cut-off subtree is deleted;
* an *inconclusive* test (the checker's work budget ran out, :class:`ompl_exact.PathResult`)
  shows no collision, so it changes nothing but the flags of the edges it did prove free: no edge
  is cut, no milestone dropped, and no path is reported this round. The checker keeps the
  undecided queues in its cache, so the next test of those edges resumes the work.

Costs: a test is linear in the candidate path; a transfer is linear in the moved subtree (each
node leaves one tree's grid and nearest index and enters the other's, O(1) amortised each).
"""

from __future__ import annotations

import numpy as np

from .tree import Node, ancestors, subtree

__all__ = ["check_bridge", "check_branch", "START", "GOAL"]

START, GOAL = 0, 1


# Functions of the planner (``planner._trees``, ``planner._check(qs, stats)``) rather than a mixin:
# nanobind's ob.Planner accepts a single base class.


def check_bridge(planner, a: Node, b: Node, stats) -> list[np.ndarray] | None:
    """Test start … — … goal through the bridge a–b; update flags and trees on collision."""
    stats.bridges += 1
    s_end, g_end = (a, b) if a.tree == START else (b, a)
    s_chain = ancestors(s_end)[::-1]          # start root … s_end
    g_chain = ancestors(g_end)                # g_end … goal root
    verts = s_chain + g_chain
    ns = len(s_chain)
    # edges[i] joins verts[i] and verts[i+1]: the child node holding the flag, or None (bridge).
    edges: list[Node | None] = s_chain[1:] + [None] + g_chain[:-1]
    r, first, window, bridge_safe = _test_span(planner, verts, edges, stats)
    if r.free:
        return [v.q for v in verts]
    if r.inconclusive:  # not shown to collide: the trees stay as they are (module docstring)
        stats.inconclusive += 1
        return None
    bad = vertex_hit(r, window)
    if bad is not None:
        drop(planner, bad, stats)
        return None
    hit = first + r.segment
    edge = edges[hit]
    if edge is None:
        stats.bridge_collisions += 1
        return None
    stats.edge_collisions += 1
    # The edge (edge.parent, edge) collides. The cut-off part holds this side's bridge end;
    # SBL (paper) moves it to the other tree through the bridge.
    if hit < ns - 1:
        here, there = s_end, g_end
    else:
        here, there = g_end, s_end
    cut(edge)
    reroot(here)
    here.parent = there
    here.safe = bridge_safe
    there.children.append(here)
    src, dst = planner._trees[edge.tree], planner._trees[there.tree]
    moved = subtree(here)
    for u in moved:
        src.remove(u)
        dst.add(u, u.cell)
    stats.transfers += 1
    stats.nodes_transferred += len(moved)
    return None


def check_branch(planner, node: Node, stats) -> list[np.ndarray] | None:
    """Single-tree mode: test root … node (node satisfies the goal); delete on collision."""
    stats.bridges += 1
    chain = ancestors(node)[::-1]
    edges = chain[1:]
    if all(e.safe for e in edges):
        return [v.q for v in chain]
    r, first, window, _ = _test_span(planner, chain, edges, stats)
    if r.free:
        return [v.q for v in chain]
    if r.inconclusive:  # not shown to collide: the tree stays as it is (module docstring)
        stats.inconclusive += 1
        return None
    bad = vertex_hit(r, window)
    if bad is not None:
        drop(planner, bad, stats)
        return None
    edge = edges[first + r.segment]
    stats.edge_collisions += 1
    cut(edge)
    tree = planner._trees[edge.tree]
    gone = subtree(edge)
    for u in gone:
        tree.remove(u)
    stats.nodes_deleted += len(gone)
    return None


def _test_span(planner, verts: list[Node], edges: list[Node | None], stats):
    """One checker call on the span from the first to the last unchecked edge (``edges[i]`` joins
    ``verts[i]`` and ``verts[i+1]``; None = the bridge, always unchecked); the edges it proves free
    become safe. Returns the checker's result, the span's first edge index, its vertices, and
    whether the bridge was proven free. Needs at least one unchecked edge."""
    unchecked = [e is None or not e.safe for e in edges]
    first = unchecked.index(True)
    last = len(unchecked) - 1 - unchecked[::-1].index(True)
    stats.edges_tested += sum(unchecked[first:last + 1])
    window = verts[first:last + 2]
    r = planner._check([v.q for v in window], stats)
    bridge_safe = False
    for k, st in enumerate(r.segment_status):
        if st is True:
            e = edges[first + k]
            if e is None:
                bridge_safe = True
            elif not e.safe:
                e.safe = True
                stats.edges_proven += 1
    return r, first, window, bridge_safe


def vertex_hit(r, window: list[Node]) -> Node | None:
    """The milestone the checker rejected as a vertex (closer than its margin), if that is
    what ``r`` reports. Bisection and probe witnesses are interior (0 < t < 1); a vertex hit
    is reported at t = 0 or 1 of an adjacent segment; an inconclusive result reports none."""
    if getattr(r, "inconclusive", False) or r.t not in (0.0, 1.0):
        return None
    node = window[r.segment + (1 if r.t == 1.0 else 0)]
    return node if np.array_equal(node.q, r.q) else None


def drop(planner, node: Node, stats) -> None:
    """Delete a milestone the static prefilter accepted but the checker's vertex test rejects
    (a borderline case of the two margins), with its subtree."""
    if node.parent is None:
        raise RuntimeError("a root milestone failed the checker's vertex test after being accepted")
    cut(node)
    tree = planner._trees[node.tree]
    gone = subtree(node)
    for u in gone:
        tree.remove(u)
    stats.nodes_deleted += len(gone)
    stats.vertex_rejections += 1


def cut(child: Node) -> None:
    child.parent.children.remove(child)
    child.parent = None
    child.safe = False


def reroot(x: Node) -> None:
    """Make ``x`` the root of its (parentless-rooted) tree, reversing the edges on the way."""
    path = ancestors(x)
    flags = [u.safe for u in path[:-1]]          # flag of edge (path[i], path[i+1])
    for i in range(len(path) - 1):
        child, par = path[i], path[i + 1]
        par.children.remove(child)
        child.children.append(par)
        par.parent = child
        par.safe = flags[i]
    x.parent = None
