// The certificate (paper eqs. 2 and 3), stated once for the compiled core.
//
// For bodies A_i, A_j and a sub-segment [qa, qb] of a straight c-space segment:
//
//     λ_ij(qa, qb)  <  η_ij(qa) + η_ij(qb) − 2·s                                     (★)
//
// λ bounds the length of the curve any point of either body traces relative to the other
// (motion.cpp), η are lower bounds on the workspace distance at the two ends (distance.cpp),
// s = 0 proves the pair never touches on the sub-segment (eq. 2), s = δ that its distance stays
// above δ everywhere on it (eq. 3, "strict"). Proof (s = 0): if the bodies touched at q(t_c),
// the two points meeting there were ≥ η(qa) apart at qa and ≥ η(qb) apart at qb, so the curves
// they traced are together ≥ η(qa) + η(qb) long, which (★) says is more than possible. With
// s = δ the same argument applies to two points closer than δ. A covered sub-segment also
// bounds the pair's distance anywhere on it from below by (η_a + η_b − λ) / 2.
//
// The non-covered length λ − (η_a + η_b − 2s) orders the queues (§3.4): the larger it is, the
// more likely a collision hides in the entry.
#pragma once

namespace oe {

// Deficit of (★) [m]; negative means covered.
inline double deficit(double lambda, double eta_a, double eta_b, double strict2) {
  return lambda - (eta_a + eta_b - strict2);
}

// Lower bound [m] on the pair's distance anywhere on a covered sub-segment.
inline double clearance_bound(double lambda, double eta_a, double eta_b) {
  return 0.5 * (eta_a + eta_b - lambda);
}

// The η one end must reach for (★) to hold on a sub-segment whose other end has η = eta_other.
inline double eta_needed(double lambda, double eta_other, double strict2) {
  return lambda + strict2 - eta_other;
}

}  // namespace oe
