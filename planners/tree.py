"""Milestone trees of the SBL planners, sized for 10^5 milestones per tree.

Every per-step operation of the planner is O(1) or sublinear in the tree size; only operations
whose output is linear (a subtree transfer, a path) are linear:

* :class:`Node` — a milestone; ``safe`` is the lazy flag of the edge to its parent (SBL paper,
  OMPL ``SBL.cpp``: edges are created unchecked and marked safe once the checker proves them).
* density grid (SBL's milestone selection): cell key → list of nodes, with each node's position
  in its cell (swap-remove, O(1)) and the list of non-empty cells (uniform cell choice, O(1)).
* :class:`NearestIndex` — exact nearest milestone (Euclidean, OMPL's RealVector metric) within a
  distance limit: one level of pivots (the first level of a GNAT, Brin 1995). Every milestone
  sits in the bucket of a pivot; a bucket keeps its members' coordinates and an upper bound
  ``r`` on their distance to the pivot, so ``|q − x| ≥ |q − pivot| − r`` lower-bounds every
  member ``x`` and whole buckets are skipped. Pivots are re-chosen (√N of them, evenly spaced in
  insertion order) whenever the index doubled since the last choice: amortised O(√N · n) per
  insertion, and a query costs √N pivot distances plus the buckets it cannot skip. Below
  :data:`BRUTE_LIMIT` coordinates (N × dimension) a query is one vectorised scan instead.

A removed node's slot is filled by the last node (swap-remove) everywhere, so removals are O(1)
apart from the parent's child list (its degree).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["Node", "Tree", "NearestIndex", "subtree", "ancestors", "check_trees"]


class Node:
    """A milestone. ``safe`` is the flag of the edge to ``parent`` (True = certified)."""

    __slots__ = ("q", "parent", "children", "safe", "tree", "slot", "cell", "cell_pos", "bucket", "bucket_pos",
                 "nn_pos")

    def __init__(self, q: np.ndarray, parent: "Node | None", tree: int):
        self.q = q
        self.parent = parent
        self.children: list[Node] = []
        self.safe = parent is None
        self.tree = tree
        self.slot = -1
        self.cell: tuple | None = None
        self.cell_pos = -1
        self.bucket = -1
        self.bucket_pos = -1
        self.nn_pos = -1


class _Bucket:
    __slots__ = ("X", "nodes")

    def __init__(self, dim: int, capacity: int = 8):
        self.X = np.empty((max(8, capacity), dim))
        self.nodes: list[Node] = []


#: Below this many coordinates (milestones × dimension) the nearest query is one vectorised scan
#: of a contiguous array (faster than the pivot index at that size: no per-bucket Python work,
#: and insertion is a row copy); above it the pivot index is built.
BRUTE_LIMIT = 1 << 18


class NearestIndex:
    """Exact nearest node within a distance (see module docstring).

    Every member's coordinates are in one contiguous array (swap-remove). Small indexes answer by
    a vectorised scan of it. From ``brute_limit`` coordinates on, GNAT's pivot level is kept too:
    ``lo[b, p]`` / ``hi[b, p]`` bound the distances of bucket ``b``'s members to pivot ``p`` (kept
    on insertion; removals leave them valid, only looser). By the triangle inequality every member
    ``x`` of ``b`` has ``|q − x| ≥ max_p max(d(q, p) − hi[b, p], lo[b, p] − d(q, p))``: the buckets
    are visited by increasing bound and the search stops at the first bound above the best
    distance found (or the limit).

    Args:
        dim: dimension of the points.
        brute_limit: coordinates (members × dim) below which no pivot index is kept, >= 0.
    """

    def __init__(self, dim: int, brute_limit: int = BRUTE_LIMIT):
        self.dim = dim
        self.brute_limit = int(brute_limit)
        self.count = 0
        self.X = np.empty((64, dim))         # every member, contiguous (row nn_pos)
        self.nodes: list[Node] = []
        self.P = np.empty((0, dim))          # pivots (m × dim)
        self.lo = np.empty((0, 0))
        self.hi = np.empty((0, 0))
        self.buckets: list[_Bucket] = []
        self._next_rebuild = 0
        self.rebuilds = 0

    def __len__(self) -> int:
        return self.count

    @property
    def indexed(self) -> bool:
        """Whether the pivot level is in use (else queries scan every member)."""
        return bool(self.buckets)

    def _pivot_distances(self, q: np.ndarray) -> np.ndarray:
        D = self.P - q
        return np.sqrt(np.einsum("ij,ij->i", D, D))

    def add(self, node: Node) -> None:
        k = self.count
        if k == self.X.shape[0]:
            self.X = np.concatenate([self.X, np.empty_like(self.X)])
        self.X[k] = node.q
        node.nn_pos = k
        self.nodes.append(node)
        self.count += 1
        if self.buckets:
            dist = self._pivot_distances(node.q)
            self._put(int(np.argmin(dist)), node, dist)
            if self.count >= self._next_rebuild:
                self._rebuild()
        elif self.count * self.dim >= self.brute_limit:
            self._rebuild()

    def _put(self, b: int, node: Node, dist: np.ndarray) -> None:
        bucket = self.buckets[b]
        k = len(bucket.nodes)
        if k == bucket.X.shape[0]:
            bucket.X = np.concatenate([bucket.X, np.empty_like(bucket.X)])
        bucket.X[k] = node.q
        bucket.nodes.append(node)
        node.bucket, node.bucket_pos = b, k
        np.minimum(self.lo[b], dist, out=self.lo[b])
        np.maximum(self.hi[b], dist, out=self.hi[b])

    def remove(self, node: Node) -> None:
        k = node.nn_pos
        last = self.nodes.pop()
        self.count -= 1
        if last is not node:
            self.nodes[k] = last
            self.X[k] = self.X[self.count]
            last.nn_pos = k
        node.nn_pos = -1
        if node.bucket >= 0:
            bucket = self.buckets[node.bucket]
            j = node.bucket_pos
            moved = bucket.nodes.pop()
            if moved is not node:
                bucket.nodes[j] = moved
                bucket.X[j] = bucket.X[len(bucket.nodes)]
                moved.bucket_pos = j
            node.bucket = node.bucket_pos = -1        # the range table stays valid (looser)

    def _rebuild(self) -> None:
        """√N pivots evenly spaced over the members; every member to its nearest pivot (vectorised)."""
        n = self.count
        X = self.X[:n]
        m = max(1, int(math.isqrt(n)))
        self.P = X[np.linspace(0, n - 1, m).astype(np.int64)].copy()
        lo = np.full((m, m), math.inf)
        hi = np.zeros((m, m))
        assign = np.empty(n, dtype=np.int64)
        block = max(1, (1 << 21) // (m * self.dim))      # memory of one block: <= 2^21 doubles
        for a in range(0, n, block):
            # exact differences (not the |x|² − 2x·p + |p|² expansion, whose rounding could put a
            # range-table bound a few ulps inside the true distance)
            diff = X[a:a + block, None, :] - self.P[None, :, :]
            D = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
            own = np.argmin(D, axis=1)
            assign[a:a + block] = own
            np.minimum.at(lo, own, D)
            np.maximum.at(hi, own, D)
        self.lo, self.hi = lo, hi
        order = np.argsort(assign, kind="stable")
        counts = np.bincount(assign, minlength=m)
        self.buckets = []
        start = 0
        for b in range(m):
            idx = order[start:start + counts[b]]
            start += counts[b]
            bucket = _Bucket(self.dim, 2 * len(idx))
            bucket.X[:len(idx)] = X[idx]
            bucket.nodes = [self.nodes[i] for i in idx.tolist()]
            for pos, u in enumerate(bucket.nodes):
                u.bucket, u.bucket_pos = b, pos
            self.buckets.append(bucket)
        self._next_rebuild = 2 * n
        self.rebuilds += 1

    def nearest(self, q: np.ndarray, limit: float = math.inf) -> tuple[Node | None, float]:
        """The node nearest to ``q`` if it is at most ``limit`` away, with its distance; else
        ``(None, inf)``."""
        if self.count == 0:
            return None, math.inf
        if not self.buckets:
            diff = self.X[:self.count] - q
            d2 = np.einsum("ij,ij->i", diff, diff)
            j = int(np.argmin(d2))
            d = math.sqrt(float(d2[j]))
            return (self.nodes[j], d) if d <= limit else (None, math.inf)
        dp = self._pivot_distances(q)
        lower = np.maximum(dp[None, :] - self.hi, self.lo - dp[None, :]).max(axis=1)
        best, found = limit, None
        for b in np.argsort(lower).tolist():
            if lower[b] > best:
                break
            bucket = self.buckets[b]
            k = len(bucket.nodes)
            if k == 0:
                continue
            diff = bucket.X[:k] - q
            d2 = np.einsum("ij,ij->i", diff, diff)
            j = int(np.argmin(d2))
            d = math.sqrt(float(d2[j]))
            if d < best or (found is None and d <= best):
                best, found = d, bucket.nodes[j]
        return (found, best) if found is not None else (None, math.inf)


class Tree:
    """Milestones of one tree: nodes (swap-remove slots), density grid, nearest index, roots."""

    def __init__(self, index: int, dim: int, brute_limit: int = BRUTE_LIMIT):
        self.index = index
        self.nodes: list[Node] = []
        self.cells: dict[tuple, list[Node]] = {}
        self.keys: list[tuple] = []            # non-empty cells, for uniform cell selection
        self.key_pos: dict[tuple, int] = {}
        self._roots: dict[int, Node] = {}      # id -> root (O(1) removal; goal trees can have many)
        self.nn = NearestIndex(dim, brute_limit)

    @property
    def roots(self) -> list[Node]:
        """The parentless milestones (start or goal roots), in insertion order."""
        return list(self._roots.values())

    def __len__(self) -> int:
        return len(self.nodes)

    def add(self, node: Node, key: tuple) -> None:
        node.slot = len(self.nodes)
        node.tree = self.index
        node.cell = key
        self.nodes.append(node)
        cell = self.cells.get(key)
        if cell is None:
            cell = self.cells[key] = []
            self.key_pos[key] = len(self.keys)
            self.keys.append(key)
        node.cell_pos = len(cell)
        cell.append(node)
        self.nn.add(node)
        if node.parent is None:
            self._roots[id(node)] = node

    def remove(self, node: Node) -> None:
        last = self.nodes.pop()
        if last is not node:
            self.nodes[node.slot] = last
            last.slot = node.slot
        node.slot = -1
        key = node.cell
        cell = self.cells[key]
        moved = cell.pop()
        if moved is not node:
            cell[node.cell_pos] = moved
            moved.cell_pos = node.cell_pos
        node.cell_pos = -1
        if not cell:
            del self.cells[key]
            pos = self.key_pos.pop(key)
            moved_key = self.keys.pop()
            if moved_key != key:
                self.keys[pos] = moved_key
                self.key_pos[moved_key] = pos
        self.nn.remove(node)
        self._roots.pop(id(node), None)

    def select(self, rng: np.random.Generator) -> Node:
        """A milestone biased to sparse regions: a non-empty cell uniformly, then a member."""
        cell = self.cells[self.keys[int(rng.integers(len(self.keys)))]]
        return cell[int(rng.integers(len(cell)))]

    def nearest(self, q: np.ndarray, limit: float = math.inf) -> tuple[Node | None, float]:
        return self.nn.nearest(q, limit)


def subtree(node: Node) -> list[Node]:
    """``node`` and its descendants."""
    out, stack = [], [node]
    while stack:
        u = stack.pop()
        out.append(u)
        stack.extend(u.children)
    return out


def ancestors(node: Node) -> list[Node]:
    """``node`` and its ancestors up to the root (node first)."""
    out = []
    while node is not None:
        out.append(node)
        node = node.parent
    return out


def check_trees(trees: list[Tree]) -> list[str]:
    """Consistency of the bookkeeping (tests and debugging): a list of violations.

    Parent/child symmetry, every milestone reaches a root of its own tree without cycles, grid
    cells, slots and the nearest index agree with the tree membership.
    """
    problems = []
    for tree in trees:
        roots = set(tree._roots)
        members = {id(n) for n in tree.nodes}
        for k, node in enumerate(tree.nodes):
            if node.tree != tree.index or node.slot != k:
                problems.append(f"tree {tree.index}: milestone {k} has stale tree/slot data")
            cell = tree.cells.get(node.cell, [])
            if not (0 <= node.cell_pos < len(cell) and cell[node.cell_pos] is node):
                problems.append(f"tree {tree.index}: milestone {k} missing from its grid cell")
            nn = tree.nn
            if not (0 <= node.nn_pos < len(nn) and nn.nodes[node.nn_pos] is node
                    and np.array_equal(nn.X[node.nn_pos], node.q)):
                problems.append(f"tree {tree.index}: milestone {k} missing from the nearest index")
            if nn.indexed:
                nb = nn.buckets[node.bucket] if 0 <= node.bucket < len(nn.buckets) else None
                if nb is None or not (0 <= node.bucket_pos < len(nb.nodes) and nb.nodes[node.bucket_pos] is node
                                      and np.array_equal(nb.X[node.bucket_pos], node.q)):
                    problems.append(f"tree {tree.index}: milestone {k} missing from its pivot bucket")
                else:
                    dist = nn._pivot_distances(node.q)
                    if np.any(dist < nn.lo[node.bucket]) or np.any(dist > nn.hi[node.bucket]):
                        problems.append(f"tree {tree.index}: milestone {k} outside its bucket's range table")
            if (node.parent is None) != (id(node) in roots):
                problems.append(f"tree {tree.index}: milestone {k} root flag inconsistent")
            if node.parent is not None:
                if id(node.parent) not in members:
                    problems.append(f"tree {tree.index}: milestone {k} has a parent in another tree")
                if node not in node.parent.children:
                    problems.append(f"tree {tree.index}: milestone {k} missing from its parent's children")
            for c in node.children:
                if c.parent is not node:
                    problems.append(f"tree {tree.index}: milestone {k} lists a child that is not its own")
            seen, u = 0, node
            while u.parent is not None and seen <= len(tree.nodes):
                u, seen = u.parent, seen + 1
            if seen > len(tree.nodes) or id(u) not in roots:
                problems.append(f"tree {tree.index}: milestone {k} does not reach a root of its tree")
        n_cells = sum(len(c) for c in tree.cells.values())
        if n_cells != len(tree.nodes) or set(tree.keys) != set(tree.cells):
            problems.append(f"tree {tree.index}: grid holds {n_cells} milestones for {len(tree.nodes)} in the tree")
        if len(tree.nn) != len(tree.nodes) or (tree.nn.indexed and sum(len(b.nodes) for b in tree.nn.buckets)
                                               != len(tree.nodes)):
            problems.append(f"tree {tree.index}: nearest index holds {len(tree.nn)} milestones for {len(tree.nodes)}")
    return problems
