"""Distance lower bounds η from coal's collision traversal (paper §3.2, GREEDY-DIST).

The paper's GREEDY-DIST walks two bounding-volume hierarchies like a collision query, stops
refining a pair of volumes as soon as they are farther apart than a threshold, and returns the
minimum of the distances it saw: a lower bound on the true distance, at the cost of a collision
query. coal's collision traversal does exactly this when asked for ``distance_lower_bound``:

* a pair of bounding volumes (OBBs dilated by m/2 each, ``obbDisjointAndLowerBoundDistance`` in
  coal's ``src/BV/OBB.cpp``) is pruned when its separating-axis lower bound exceeds
  ``break_distance``, and that bound enters the minimum;
* a pair of leaves (triangle/triangle, triangle/primitive, primitive/primitive) enters the
  minimum with its GJK (or closed-form) distance minus the margin;
* the pair is reported in collision when a leaf is closer than the margin m.

So ``lb`` is relative to the margin: ``lb ≈ d - m``. The bound we use:

    η = D − tol · (1 + |D|) − ROUNDING_SLACK,   D = lb + m,   when the pair is not in collision,

where ``tol`` is the request's ``gjk_tolerance``. Why it is a bound:

* *GJK's stopping rule.* coal's default convergence criterion (``GJK::checkConvergence``, case
  ``Default``, in coal's ``src/narrowphase/gjk.cpp``) stops when ``rl − α ≤ tol·(1 + rl)``, where
  ``rl`` — the value returned — is the norm of a point of the Minkowski difference (≥ the true
  distance) and ``α`` the best separating-plane distance found (≤ the true distance). So a leaf's
  true distance is ≥ ``f(rl)`` with ``f(x) = x − tol·(1 + x)``. Separating-axis bounds of pruned
  bounding-volume pairs are lower bounds already, and ``f(x) ≤ x``. ``f`` is increasing, so the
  minimum over leaves and volumes, ``D``, gives ``true distance ≥ f(D)``. This uses the slack up
  exactly: nothing of it is left for rounding.
* *Rounding.* Hence the separate :data:`ROUNDING_SLACK` (1 nm): forward kinematics, coal's
  relative transforms and ``lb + m`` round at ~1e-16 relative; for coordinates below 100 m and
  chains of a few hundred joints that is below 1e-12 m, three orders under the slack.
* *Convergence.* The rule above holds only when GJK converged. coal's traversal does not report a
  leaf whose GJK ran out of iterations (it logs and returns the current, non-bound value), and its
  Python bindings expose no status, so this module (the Python reference) *assumes* convergence
  within ``gjk_max_iterations``; the compiled core checks every leaf's GJK status and treats a
  failed one as "no bound here". Values no bound can have — NaN, ±inf, a bound coal never set
  (:data:`~ompl_exact.constants.UNSET_BOUND`), or ``D < 0`` without a collision — are classified
  as :data:`UNBOUNDED` by :func:`eta_from_bound`; both backends then retry the query once with
  more GJK iterations and else answer η = 0, and give up after
  :data:`~ompl_exact.constants.MAX_UNBOUNDED_PER_CHECK` such queries in one check
  (:mod:`ompl_exact.reference`).

When the pair *is* in collision the traversal stopped at the first hit and ``lb`` is not a bound:
the distance is then below the margin (a collision, or a "pseudo-collision" when m > 0, paper
§3.1).

Settings, and why:

* ``security_margin = max(δ, MIN_MARGIN)``. With a zero margin and no contact computation, GJK
  can return "collision" with a residual ``0 < |v| < tol`` that coal reads as a positive distance,
  i.e. a 3 cm penetration reported free (a cylinder 3.2 cm deep in a 2 mm box, with GJK warm-started
  by earlier queries and contacts off — Pinocchio's defaults — on coal 3.0.x; margin >= 1e-5 fixed it
  in 16.8k near-contact cases; tests/test_world.py::test_penetration_is_never_reported_free keeps
  the geometry). Any margin above ``tol`` turns that residual into a collision. The floor also
  bounds the bisection depth: every free sample has η > MIN_MARGIN - 2·tol > 0, so a sub-segment
  whose λ is below that is certified.
* ``gjk_initial_guess = DefaultGuess``: no warm start, so η depends only on the configuration,
  not on the query history (deterministic results and statistics).
* ``distance_upper_bound`` left at +inf. Pinocchio's ``computeCollision`` sets it to m + 1e-6,
  which makes GJK stop at the first separating plane: valid but useless bounds (1e-6 at 0.57 m)
  for primitive pairs and for the leaves of mesh pairs. We therefore call coal directly.
* OBBRSS meshes only: kIOS ignores the margin (coal issue #755).

* ``gjk_variant = DefaultGJK``, ``gjk_convergence_criterion = Default`` (relative),
  ``gjk_tolerance`` and ``gjk_max_iterations`` (coal's defaults, :mod:`ompl_exact.constants`),
  set explicitly: the slack above is derived for exactly this stopping rule. The compiled core
  sets the same (``configure_request`` in ``_core/distance.cpp``; a test compares them).

Assumptions: coal's separating-axis tests are the conservative bounds their source states; in
this module, GJK converges (see above). The test-suite checks η ≤ exact distance on thousands of
random configurations with meshes and primitives (1 mm wires, 2 mm plates, thin tori).
"""

from __future__ import annotations

import coal

from .constants import (
    DEFAULT_BREAK_DISTANCE,
    GJK_MAX_ITERATIONS,
    GJK_TOLERANCE,
    MIN_MARGIN,
    ROUNDING_SLACK,
    UNSET_BOUND,
)

# MIN_MARGIN, DEFAULT_BREAK_DISTANCE and ROUNDING_SLACK are stated in ompl_exact.constants and
# re-exported here, where the module docstring derives them.
__all__ = [
    "MIN_MARGIN",
    "DEFAULT_BREAK_DISTANCE",
    "ROUNDING_SLACK",
    "UNBOUNDED",
    "make_request",
    "eta_from_bound",
    "eta_from_result",
    "PairDistance",
]


class _Unbounded:
    """Marker: coal returned a value that is no distance bound (NaN, inf, unset, negative)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "UNBOUNDED"


#: Returned by :func:`eta_from_bound` when the query gave no usable bound.
UNBOUNDED = _Unbounded()


def make_request(margin: float, break_distance: float = DEFAULT_BREAK_DISTANCE) -> coal.CollisionRequest:
    """A coal collision request with the settings of the module docstring.

    Args:
        margin: security margin m in [m]; raised to :data:`MIN_MARGIN` when smaller.
        break_distance: traversal break distance in [m] (>= 0).
    """
    req = coal.CollisionRequest()
    req.security_margin = max(float(margin), MIN_MARGIN)
    req.break_distance = float(break_distance)
    req.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
    # The stopping rule η's slack is derived for (module docstring), not left to coal's defaults.
    req.gjk_tolerance = GJK_TOLERANCE
    req.gjk_max_iterations = GJK_MAX_ITERATIONS
    req.gjk_variant = coal.GJKVariant.DefaultGJK
    req.gjk_convergence_criterion = coal.GJKConvergenceCriterion.Default
    req.gjk_convergence_criterion_type = coal.GJKConvergenceCriterionType.Relative
    # Contacts are not needed: a collision ends the query. The margin floor (not EPA) is what
    # closes the "penetration reported free" hole.
    req.enable_contact = False
    req.num_max_contacts = 1
    return req


def eta_from_bound(lower_bound: float, margin: float, gjk_tolerance: float):
    """η [m] from a non-colliding query's ``distance_lower_bound`` (module docstring), or
    :data:`UNBOUNDED` when the value cannot be a bound (NaN, inf, never set, ``lb + m < 0``)."""
    d = lower_bound + margin
    if not 0.0 <= d < UNSET_BOUND:  # false for NaN too
        return UNBOUNDED
    return d - gjk_tolerance * (1.0 + d) - ROUNDING_SLACK


def eta_from_result(result: coal.CollisionResult, margin: float, gjk_tolerance: float):
    """η [m] from a finished collision query: ``None`` when the pair is within the margin,
    :data:`UNBOUNDED` when coal's value is no bound, else the bound."""
    if result.isCollision():
        return None
    return eta_from_bound(result.distance_lower_bound, margin, gjk_tolerance)


class PairDistance:
    """η queries for one pair of coal geometries (a thin, allocation-free wrapper).

    Args:
        geometry_a, geometry_b: coal geometries of the two bodies.
        margin: security margin in [m] (raised to :data:`MIN_MARGIN`).
        break_distance: traversal break distance in [m].
    """

    __slots__ = ("margin", "tolerance", "_functor", "_request", "_result")

    def __init__(self, geometry_a: coal.CollisionGeometry, geometry_b: coal.CollisionGeometry,
                 margin: float, break_distance: float = DEFAULT_BREAK_DISTANCE):
        self._request = make_request(margin, break_distance)
        self.margin = float(self._request.security_margin)
        self.tolerance = float(self._request.gjk_tolerance)
        self._functor = coal.ComputeCollision(geometry_a, geometry_b)
        self._result = coal.CollisionResult()

    def eta(self, tf_a: coal.Transform3s, tf_b: coal.Transform3s):
        """η [m] at the given world placements: ``None`` within the margin, :data:`UNBOUNDED`
        when coal's value is no bound (see :func:`eta_from_result`)."""
        res = self._result
        res.clear()  # a stale contact would make collide return at once
        self._functor(tf_a, tf_b, self._request, res)
        return eta_from_result(res, self.margin, self.tolerance)
