"""The numeric constants of the checker, each stated once for Python.

The compiled core states each shared one once more, in ``ompl_exact/_core/core.hpp``, and its
bindings export them under the same names (``ompl_exact._core.MIN_MARGIN``, ...);
``tests/test_constants.py`` compares the two sets, name for name and value for value.
:mod:`ompl_exact.verify` restates a few on purpose (it imports nothing of the checker); the same
test compares those.

A leaf module (it imports nothing), so every module of the package may use it without an import
circle. Why one module rather than one per subject: the values are read by the world, the motion
bounds, the distance bounds, the settings and both engines, and a single place is what the
comparison with the core needs.
"""

from __future__ import annotations

__all__ = [
    "MIN_MARGIN",
    "ROUNDING_SLACK",
    "UNSET_BOUND",
    "GJK_TOLERANCE",
    "GJK_MAX_ITERATIONS",
    "GJK_RETRY_FACTOR",
    "MAX_UNBOUNDED_PER_CHECK",
    "COVER_SLACK",
    "MAX_DEPTH",
    "LIMIT_TOLERANCE",
    "PARALLEL_TOLERANCE",
    "AXIS_NORM_TOLERANCE",
    "ROTATION_TOLERANCE",
    "DEFAULT_CLEARANCE",
    "DEFAULT_BREAK_DISTANCE",
    "DEFAULT_PROBE_DEPTH",
    "DEFAULT_PROBE_RESOLUTION",
    "FIRST_COLLISION_TOLERANCE",
]

# ---------------------------------------------------------------- distance bounds η (ompl_exact.distance)
#: Smallest security margin ever used [m]: closer than 10 µm counts as contact. Any margin above
#: GJK's tolerance turns coal's "collision with 0 < |v| < tol" residual into a collision (a 3 cm
#: penetration reported free otherwise, see :mod:`ompl_exact.distance`).
MIN_MARGIN = 1e-5

#: Absolute slack [m] subtracted from every lower bound for floating-point rounding: kinematics,
#: relative transforms and sums round at ~1e-16 relative, below 1e-12 m for coordinates under
#: 100 m and chains of a few hundred joints — three orders under this.
ROUNDING_SLACK = 1e-9

#: coal's ``distance_lower_bound`` starts at +max: a value of at least this [m] was never set by
#: the traversal, so it is no bound.
UNSET_BOUND = 1e12

#: GJK's relative convergence tolerance τ (coal's default, set explicitly): η's slack τ·(1 + D)
#: is derived for exactly this stopping rule (:mod:`ompl_exact.distance`).
GJK_TOLERANCE = 1e-6

#: GJK iterations per query (coal's default, set explicitly).
GJK_MAX_ITERATIONS = 128

#: A query that gave no bound is tried once more with this many times the GJK iterations.
GJK_RETRY_FACTOR = 16

#: Queries coal fails to bound (after the retry) within one check before the check gives up with
#: :class:`~ompl_exact.errors.CertificationError`. Each such query is answered with η = 0, which
#: is sound (a distance is never negative) but covers nothing: a pair coal cannot bound anywhere
#: would otherwise make the bisection double its queue at every level.
MAX_UNBOUNDED_PER_CHECK = 64

# ---------------------------------------------------------------- the certificate and the bisection
#: (★) is taken to hold only with this much to spare [m]: a certificate then still verifies when
#: its bounds are re-evaluated by other code, whose sums round differently (~1e-15 m for λ up to
#: 10 m).
COVER_SLACK = 1e-12

#: A bisection deeper than this has halved λ 60 times (a 1e-18 fraction of the segment): only a
#: pair whose η is never positive (coal giving no bound, again and again) gets there. The check
#: then raises :class:`~ompl_exact.errors.CertificationError` instead of looping.
MAX_DEPTH = 60

# ---------------------------------------------------------------- kinematics (ompl_exact.motion, models)
#: Joint limits are compared with this slack [rad or m], so states sampled exactly on a bound by
#: OMPL (or rounded by interpolation) are accepted; the motion bounds widen the limits by it.
LIMIT_TOLERANCE = 1e-9

#: Two unit axes count as parallel when |a × b| is below this: rounding of exactly parallel URDF
#: axes (the motion bounds keep tracking the distance to an axis through parallel rotations).
PARALLEL_TOLERANCE = 1e-12

#: An unaligned joint's axis must be a unit vector to within this [dimensionless]: Pinocchio
#: moves a joint by its axis as given, while the motion bounds measure distances to a unit axis.
AXIS_NORM_TOLERANCE = 1e-12

#: A placement's rotation must be orthonormal to within this (entries of RᵀR − I): the bounds
#: assume rigid motion, and Pinocchio composes whatever matrix it is given.
ROTATION_TOLERANCE = 1e-9

# ---------------------------------------------------------------- defaults of the checkers' settings
#: Clearance δ [m] when none is given (:mod:`ompl_exact.settings`): every configuration the
#: checker evaluates at least 1 mm from contact.
DEFAULT_CLEARANCE = 1e-3

#: Default break distance [m] of coal's traversal: bounding-volume pairs closer than this
#: (relative to the margin) are refined (the paper's δ of GREEDY-DIST). Larger is tighter and
#: slower on fine meshes; 0.02 was the best median time with no heavy tail on the UR5 in the 3 mm
#: cage (the sweep is in results/levers.md).
DEFAULT_BREAK_DISTANCE = 0.02

#: Probe levels before the bisection (7 static tests on a long segment): probes find most
#: collisions before any bound is computed; deeper probes cost free segments more than they save
#: colliding ones (measured on/off: results/levers.md, scripts/bench_levers.py).
DEFAULT_PROBE_DEPTH = 3

#: Probes stop where their spacing drops below this fraction of the joint-limit box's diagonal
#: (OMPL's state validity checking resolution metric; :class:`~ompl_exact.CheckerConfig`).
DEFAULT_PROBE_RESOLUTION = 0.01

#: Segment-parameter tolerance of the first-collision search (:meth:`ompl_exact.SegmentChecker.
#: last_free`'s default; :func:`ompl_exact.certify`'s witness lies at most this far past the
#: proven-free prefix of its segment).
FIRST_COLLISION_TOLERANCE = 1e-3
