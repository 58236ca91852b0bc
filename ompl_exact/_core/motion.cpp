// Motion bounds λ (paper §3.3): how far any point of a body can travel, relative to the other
// body of its pair, along a straight c-space segment — from the kinematic tree, no Jacobians.
//
// The derivation is the one of ompl_exact/motion.py (the Python reference states it at length):
// along q(t) = qa + t (qb − qa) a point p of a body on joint J moves with
//     |ṗ| ≤ Σ_{k ∈ chain(J)} w_k |Δq_k|,  w_k = E_k (revolute: a bound on the distance from the
//     body to joint k's axis over all configurations within the limits) or 1 (prismatic),
// so λ = Σ w_k |Δq_k| bounds the length of its curve. E_k is bounded level by level down the
// chain in the frame of joint k (rotations about axes parallel to k's keep the distance to k's
// axis; otherwise fall back to the distance to the joint origin, D). Maxima over the body are
// taken over its hull points plus the hull radius (max of a convex function over conv(P) ⊕
// ball(r) ≤ max over P + r). A pair's bound drops the joints at and above the deepest common
// ancestor of its two bodies: they move both rigidly, and curve lengths may be measured in that
// joint's frame (distances are frame-independent).
//
// Assumptions, each checked where the data comes in: every joint is 1-DOF revolute or
// prismatic with finite limits; endpoints are within the limits widened by the tolerance the
// validation admits (JointInfo::max_abs_q includes it).
#include <cmath>

#include "core.hpp"

namespace oe {

namespace {

double perp_norm(const Vec3s& axis, const Vec3s& v) {
  const double along = v.dot(axis);
  return std::sqrt(std::max(0.0, v.squaredNorm() - along * along));
}

std::vector<int> chain_of(const pinocchio::Model& m, int joint) {
  std::vector<int> out;
  for (int j = joint; j != 0; j = (int)m.parents[(size_t)j]) out.push_back(j);
  return std::vector<int>(out.rbegin(), out.rend());
}

// D for chain[pos]: bound on |p − o| over the body's points and all configurations.
double origin_bound(const World& w, const std::vector<int>& chain, size_t pos, const Body& b) {
  double d = 0.0;
  for (const Vec3s& x : b.hull) d = std::max(d, x.norm());
  d += b.hull_radius;
  for (size_t i = chain.size() - 1; i > pos; --i) {
    const int ci = chain[i];
    d += w.model.jointPlacements[(size_t)ci].translation().norm();
    if (!w.joints[(size_t)ci].revolute) d += w.joints[(size_t)ci].max_abs_q;
  }
  return d;
}

// E for the revolute joint chain[pos]: bound on the distance from its axis to the body's points.
double axis_bound(const World& w, const std::vector<int>& chain, size_t pos, const Body& b) {
  Vec3s axis = w.joints[(size_t)chain[pos]].axis;
  double total = 0.0;
  for (size_t i = pos + 1; i < chain.size(); ++i) {
    const int ci = chain[i];
    const pinocchio::SE3& M = w.model.jointPlacements[(size_t)ci];
    total += perp_norm(axis, M.translation());
    axis = M.rotation().transpose() * axis;
    const JointInfo& ji = w.joints[(size_t)ci];
    if (!ji.revolute) {
      total += perp_norm(axis, ji.axis) * ji.max_abs_q;
      continue;
    }
    if (axis.cross(ji.axis).norm() < kParallelTolerance) continue;  // rotation keeps the axis distance
    return total + origin_bound(w, chain, i, b);
  }
  double m = 0.0;
  for (const Vec3s& x : b.hull) m = std::max(m, perp_norm(axis, x));
  return total + m + b.hull_radius;
}

}  // namespace

void compute_lambda_weights(World& w) {
  const pinocchio::Model& m = w.model;
  // Per body, one weight per joint of its chain.
  std::vector<std::vector<std::pair<int, double>>> body_w(w.bodies.size());
  std::vector<std::vector<int>> chains(w.bodies.size());
  for (size_t g = 0; g < w.bodies.size(); ++g) {
    Body& b = w.bodies[g];
    chains[g] = chain_of(m, b.joint);
    for (size_t pos = 0; pos < chains[g].size(); ++pos) {
      const int k = chains[g][pos];
      const double wk = w.joints[(size_t)k].revolute ? axis_bound(w, chains[g], pos, b) : 1.0;
      body_w[g].emplace_back(m.joints[(size_t)k].idx_v(), wk);
    }
    b.chain.clear();
    for (size_t pos = chains[g].size(); pos-- > 0;)
      b.chain.push_back(Body::Link{chains[g][pos], body_w[g][pos].first, w.joints[(size_t)chains[g][pos]].revolute,
                                   body_w[g][pos].second});
  }
  w.axis_e_begin.assign(w.moving.size(), 0);
  w.axis_e_size = 0;
  for (size_t s = 0; s < w.moving.size(); ++s) {
    w.axis_e_begin[s] = w.axis_e_size;
    w.axis_e_size += (int)w.bodies[(size_t)w.moving[s]].chain.size();
  }
  w.w_dof.clear();
  w.w_val.clear();
  for (Pair& p : w.pairs) {
    const std::vector<int>& ca = chains[(size_t)p.a];
    const std::vector<int>& cb = chains[(size_t)p.b];
    size_t common = 0;  // joints shared from the root: they move both bodies rigidly
    while (common < ca.size() && common < cb.size() && ca[common] == cb[common]) ++common;
    p.below_a = (int)(ca.size() - common);
    p.below_b = (int)(cb.size() - common);
    std::vector<double> dense((size_t)m.nv, 0.0);
    for (size_t i = common; i < ca.size(); ++i) dense[(size_t)body_w[(size_t)p.a][i].first] += body_w[(size_t)p.a][i].second;
    for (size_t i = common; i < cb.size(); ++i) dense[(size_t)body_w[(size_t)p.b][i].first] += body_w[(size_t)p.b][i].second;
    p.w_begin = (int)w.w_dof.size();
    for (int v = 0; v < m.nv; ++v)
      if (dense[(size_t)v] != 0.0) {
        w.w_dof.push_back(v);
        w.w_val.push_back(dense[(size_t)v]);
      }
    p.w_end = (int)w.w_dof.size();
  }
}


// ---------------------------------------------------------------------- λ per sub-segment
// On a sub-segment S = {q(t)} that contains the placed configuration q_r, a point p of body b
// is, at every t, at most  e_j(q_r) + ℓ_j(S)  from joint j's axis, where e_j(q_r) is its distance
// there (≤ the body capsule's farthest end point from the axis plus the capsule radius: a convex
// function of p) and ℓ_j(S) the length of p's curve relative to joint j's frame over S — the axis
// is fixed in that frame, joints above j move axis and point rigidly, j itself turns p about it.
// ℓ_j(S) ≤ Σ_{i below j} w_i |Δq_i| (the same bound, one joint deeper), so the weights are built
// from the body's own joint upwards: w_j = min(W_j, e_j(q_r) + Σ_{i below j} w_i |Δq_i|) for a
// revolute j (W_j the global bound), 1 for a prismatic one. λ of the pair = the sum of both
// bodies' w_j |Δq_j| over the joints below their common ancestor (as the global bound).
namespace {

// Squared distance from x to the axis through o along the unit u (one square root for the
// larger of two: sqrt is monotone and correctly rounded, so max(√a, √b) = √max(a, b) exactly).
double point_axis_distance2(const Vec3s& x, const Vec3s& o, const Vec3s& u) {
  const Vec3s v = x - o;
  const double along = v.dot(u);
  return std::max(0.0, v.squaredNorm() - along * along);
}

double body_local_lambda(const World& w, const Body& b, int below, Point& ref, double len,
                         const double* dq_abs, double* prefix = nullptr) {
  if (below == 0) return 0.0;  // (a static body has no chain: below > 0 means slot >= 0)
  const Vec3s& ca = ref.cap[2 * (size_t)b.slot];
  const Vec3s& cb = ref.cap[2 * (size_t)b.slot + 1];
  if (ref.axis_e.empty()) ref.axis_e.assign((size_t)w.axis_e_size, -1.0);
  double* cached = ref.axis_e.data() + w.axis_e_begin[(size_t)b.slot];
  double acc = 0.0;  // λ of the body relative to the frame of the joint being considered
  for (int i = 0; i < below; ++i) {
    const Body::Link& l = b.chain[(size_t)i];
    const double dq = len * dq_abs[l.idx_v];
    // A joint that does not move adds nothing, whatever its weight (walks and shortcuts move few
    // of a chain's joints: the axis distances below were 15 % of lattice-9's smoothing time).
    if (dq != 0.0) {
      double wj = 1.0;
      if (l.revolute) {
        double& e = cached[i];
        if (e < 0.0) {
          const Vec3s& o = ref.axis_o[(size_t)l.joint];
          const Vec3s& u = ref.axis_u[(size_t)l.joint];
          e = std::sqrt(std::max(point_axis_distance2(ca, o, u), point_axis_distance2(cb, o, u))) + b.capsule.radius;
        }
        wj = std::min(l.weight, e + acc);
      }
      acc += wj * dq;
    }
    if (prefix != nullptr) prefix[i + 1] = acc;  // the value for below = i + 1
  }
  return acc;
}

}  // namespace

double body_local_prefix(const World& w, int body, Point& ref, const double* dq_abs, double* prefix) {
  const Body& b = w.bodies[(size_t)body];
  prefix[0] = 0.0;
  return body_local_lambda(w, b, (int)b.chain.size(), ref, 1.0, dq_abs, prefix);
}

double local_lambda(const World& w, int k, Point& ref, double len, const double* dq_abs) {
  const Pair& p = w.pairs[(size_t)k];
  const Body& A = w.bodies[(size_t)p.a];
  const Body& B = w.bodies[(size_t)p.b];
  return body_local_lambda(w, A, p.below_a, ref, len, dq_abs) + body_local_lambda(w, B, p.below_b, ref, len, dq_abs);
}

}  // namespace oe
