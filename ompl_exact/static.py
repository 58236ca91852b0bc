"""Static validity of single configurations for OMPL's StateValidityChecker (no motion)."""

from __future__ import annotations

import numpy as np

from . import _compiled
from .constants import MIN_MARGIN
from .errors import UnknownNameError

__all__ = ["StaticChecker"]


class StaticChecker:
    """Fast static validity test for one world, for OMPL's StateValidityChecker.

    A state is valid when every pair is farther apart than the margin ``max(clearance,
    MIN_MARGIN)`` — the same rule the exact checkers apply to the configurations they evaluate
    with the same clearance. With the compiled core (default): one C++ call over all pairs — in
    worlds of 64+ pairs the bodies' boxes are swept and pruned first, so only pairs whose boxes
    come within the margin are tested — each settled by its body capsules when they are apart,
    else by coal's collision traversal (no warm start), stopping at the first collision and trying
    the last colliding pair first. Without it
    (``OMPL_EXACT_BACKEND=python`` or no core): ``pin.computeCollisions`` with the same requests.
    It owns its mutable data; use one per thread. ``q`` is *not* validated: OMPL states are
    inside the bounds.

    Attributes:
        margin: the security margin in [m].
        calls: number of configurations tested.
    """

    def __init__(self, world, clearance: float = 0.0, backend: str = "auto"):
        """``world``: the :class:`~ompl_exact.CollisionWorld`; ``clearance`` in [m]; ``backend``:
        ``"auto"``, ``"compiled"`` or ``"python"``."""
        if backend not in ("auto", "compiled", "python"):
            raise UnknownNameError("static checker backend", backend, ["auto", "compiled", "python"])
        world.require_checkable()  # a static part in contact: every state collides (StaticOverlapError)
        self.margin = max(float(clearance), MIN_MARGIN)
        self.calls = 0
        if _compiled.resolve_backend(backend) == "compiled":
            self._test = _compiled.static_tester(world, self.margin)
        else:
            geometry_data = world._make_geometry_data(self.margin)
            collide_all = world._collide_all
            self._test = lambda q: not collide_all(q, geometry_data)

    def __call__(self, q: np.ndarray) -> bool:
        """True when ``q`` is collision-free (every pair farther apart than :attr:`margin`)."""
        self.calls += 1
        return self._test(q)
