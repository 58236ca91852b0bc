"""Planner-data export for visualization and benchmarks.

The OMPL 2.0.1 bindings abort the process when C++ calls a Python override of
``getPlannerData`` (nanobind copies the non-copyable PlannerData), so the SBL planners export
their trees through methods of their own names:

* :func:`to_planner_data` (``planner.export_planner_data()``): an ``ob.PlannerData`` — start-tree
  vertices tagged 1, goal-tree vertices tagged 2, roots registered as start/goal vertices,
  start-tree edges parent → child and goal-tree edges child → parent (towards the goal roots),
  like OMPL's SBL;
* :func:`export_trees` (``planner.trees()``): plain Python (lists of floats), JSON-ready, with the
  per-edge ``safe`` flag (True = certified by the planner's checker).
"""

from __future__ import annotations

from ompl import base as ob

__all__ = ["to_planner_data", "export_trees"]

_TAGS = (1, 2)


def _nodes(planner):
    for tree in planner._trees:
        yield from tree.nodes


def to_planner_data(planner) -> ob.PlannerData:
    """The planner's trees as an ``ob.PlannerData`` (see module docstring)."""
    si = planner.getSpaceInformation()
    data = ob.PlannerData(si)
    index = {}
    states = []                                    # keep the states alive while adding
    for node in _nodes(planner):
        s = si.allocState()
        for i, x in enumerate(node.q):
            s[i] = float(x)
        states.append(s)
        v = ob.PlannerDataVertex(s, _TAGS[node.tree])
        if node.parent is None:
            k = data.addStartVertex(v) if node.tree == 0 else data.addGoalVertex(v)
        else:
            k = data.addVertex(v)
        index[id(node)] = k
    for node in _nodes(planner):
        if node.parent is None:
            continue
        a, b = index[id(node.parent)], index[id(node)]
        if node.tree == 0:
            data.addEdge(a, b)
        else:
            data.addEdge(b, a)
    return data


def export_trees(planner) -> dict:
    """``{"start": tree, "goal": tree}`` with ``tree = {"vertices": [[...], ...], "roots": [i, ...],
    "edges": [[parent, child, safe], ...]}`` (indices into that tree's vertex list)."""
    out = {}
    for name, tree in zip(("start", "goal"), planner._trees):
        idx = {id(n): i for i, n in enumerate(tree.nodes)}
        out[name] = {
            "vertices": [[float(x) for x in n.q] for n in tree.nodes],
            "roots": [idx[id(n)] for n in tree.nodes if n.parent is None],
            "edges": [[idx[id(n.parent)], idx[id(n)], bool(n.safe)] for n in tree.nodes if n.parent is not None],
        }
    return out
