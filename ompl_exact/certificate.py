r"""The certificate that proves a sub-segment free for one pair of bodies (paper eqs. 2 and 3).

For bodies ``A_i``, ``A_j`` and a sub-segment ``[qa, qb]`` of a straight c-space segment:

    λ_ij(qa, qb)  <  η_ij(qa) + η_ij(qb) − 2·s                                     (★)

* ``λ_ij`` bounds the length of the curve any point of either body traces relative to the other
  (:mod:`ompl_exact.motion`), linear in |qb − qa|;
* ``η_ij`` are lower bounds on the workspace distance at the two ends
  (:mod:`ompl_exact.distance`);
* ``s = 0`` proves the pair never touches on the sub-segment (eq. 2); ``s = δ`` proves its
  distance stays above δ everywhere on it (eq. 3, "strict" clearance, §5).

Proof (s = 0; s > 0 in :mod:`ompl_exact.motion`): if the bodies touched at some ``q(t_c)``, the
two body points meeting there were ≥ η(qa) apart at ``qa`` and ≥ η(qb) apart at ``qb``, so the
curves they traced have total length ≥ η(qa) + η(qb), which (★) says is more than possible.

The *non-covered length* (§3.4) ``λ − (η_a + η_b − 2s)`` orders the checker's queue: the larger it
is, the more likely a collision hides in the entry. A sub-segment that satisfies (★) also yields a
lower bound on the pair's distance anywhere on it: ``(η_a + η_b − λ) / 2``.
"""

from __future__ import annotations

from .constants import COVER_SLACK

__all__ = ["non_covered_length", "is_covered", "clearance_lower_bound", "COVER_SLACK"]


def non_covered_length(lam: float, eta_a: float, eta_b: float, strict_clearance: float = 0.0) -> float:
    """Deficit of (★) in [m]: ``λ − (η_a + η_b − 2s)``; negative means covered, otherwise bisect."""
    return lam - (eta_a + eta_b - 2.0 * strict_clearance)


def is_covered(lam: float, eta_a: float, eta_b: float, strict_clearance: float = 0.0) -> bool:
    """True when (★) holds with :data:`COVER_SLACK` to spare: the pair is proven free (or > s
    apart) on the sub-segment."""
    return lam < eta_a + eta_b - 2.0 * strict_clearance - COVER_SLACK


def clearance_lower_bound(lam: float, eta_a: float, eta_b: float) -> float:
    """Lower bound [m] on the pair distance on a sub-segment (meaningful when positive)."""
    return 0.5 * (eta_a + eta_b - lam)
