// Broad phases and static checks: sweep-and-prune on the bodies' boxes at a configuration (probes,
// state validity) and along a segment (boxes grown by each body's world λ); probes; static checks.
#include <algorithm>
#include <cmath>

#include "states.hpp"

namespace oe {

// Sweep-and-prune on the boxes lo_/hi_ (one per body), each grown by `pad` [m]: sorted along x,
// then every pair overlapping on x is tested on y and z. The boxes are copied in sorted order,
// one array per bound, and the y/z test collects a row's overlaps without a branch per pair:
// a segment's boxes grown by λ overlap on x for many pairs of a 189-body world (lattice-9,
// where segment_candidates was ~6 % of the smoothing profile). Same pairs, same order as the
// plain loop.
template <typename F>
void Engine::sweep(double pad, F&& on_overlap) {
  const size_t nb = w_.bodies.size();
  sweep_.resize(nb);
  for (size_t i = 0; i < nb; ++i) sweep_[i] = {lo_[i][0], (int)i};
  std::sort(sweep_.begin(), sweep_.end());
  const double grow = 2.0 * pad;
  soa_.resize(5 * nb);
  double* xhi = soa_.data();
  double* ylo = xhi + nb;
  double* yhi = ylo + nb;
  double* zlo = yhi + nb;
  double* zhi = zlo + nb;
  for (size_t x = 0; x < nb; ++x) {
    const size_t i = (size_t)sweep_[x].second;
    xhi[x] = hi_[i][0];
    ylo[x] = lo_[i][1];
    yhi[x] = hi_[i][1];
    zlo[x] = lo_[i][2];
    zhi[x] = hi_[i][2];
  }
  row_.resize(nb);
  for (size_t x = 0; x < nb; ++x) {
    const double limit = xhi[x] + grow, ylo_i = ylo[x], yhi_i = yhi[x] + grow, zlo_i = zlo[x], zhi_i = zhi[x] + grow;
    size_t n = 0;
    for (size_t y = x + 1; y < nb && sweep_[y].first <= limit; ++y) {
      const bool apart = (ylo[y] > yhi_i) | (ylo_i > yhi[y] + grow) | (zlo[y] > zhi_i) | (zlo_i > zhi[y] + grow);
      row_[n] = (int)y;
      n += !apart;
    }
    const int i = sweep_[x].second;
    for (size_t m = 0; m < n; ++m) on_overlap(i, sweep_[(size_t)row_[m]].second);
  }
}

namespace {
// Lower bound [m] on the distance between any point of box i and any point of box j: their
// largest gap along an axis (negative when they overlap), less the rounding slack.
inline double box_gap(const Vec3s& lo_i, const Vec3s& hi_i, const Vec3s& lo_j, const Vec3s& hi_j) {
  const Vec3s g = (lo_j - hi_i).cwiseMax(lo_i - hi_j);
  return g.maxCoeff() - kRoundingSlack;
}
}  // namespace

// Static broad phase: the bodies' world boxes at p (capsule ends ± radius for moving bodies, the
// hull's box for static ones; both contain the body), grown by half the largest margin; pairs of
// boxes that overlap on all three axes are the candidates. Any other pair is separated along
// some axis by more than the largest margin, so farther apart than its own margin: free at p.
// Worth it from a few dozen pairs on (car-body: 1,125 pairs, lattice-9: 16,299): kSweepMinPairs.

void Engine::fill_boxes(const Point& p, const double* grow) {
  const size_t nb = w_.bodies.size();
  lo_.resize(nb);
  hi_.resize(nb);
  for (size_t i = 0; i < nb; ++i) {
    const Body& b = w_.bodies[i];
    if (b.slot < 0) {
      lo_[i] = w_.box_lo[i];
      hi_[i] = w_.box_hi[i];
    } else {
      const Vec3s& a = p.cap[2 * (size_t)b.slot];
      const Vec3s& c = p.cap[2 * (size_t)b.slot + 1];
      const Vec3s r = Vec3s::Constant(b.capsule.radius + kRoundingSlack + (grow ? grow[i] : 0.0));
      lo_[i] = a.cwiseMin(c) - r;
      hi_[i] = a.cwiseMax(c) + r;
    }
  }
}

// Ascending order of the pairs a sweep found (each once): std::sort for a few, else one pass
// over a per-pair mark (lattice-9: 16,299 pairs, ~900 candidates per shortcut, where the sort
// took ~4 % of the smoothing profile).
void Engine::sort_pairs(std::vector<int>& v) {
  const size_t np = w_.pairs.size();
  if (v.size() * 16 < np) {
    std::sort(v.begin(), v.end());
    return;
  }
  mark_.assign(np, 0);
  for (int k : v) mark_[(size_t)k] = 1;
  size_t x = 0;
  for (size_t k = 0; k < np; ++k)
    if (mark_[k]) v[x++] = (int)k;
}

void Engine::candidates(Point& p, std::vector<int>& out) {
  out.clear();
  fill_boxes(p, nullptr);
  sweep(0.5 * max_margin_, [&](int i, int j) {
    const int k = w_.pair_index(i, j);
    if (k >= 0) out.push_back(k);
  });
  sort_pairs(out);
}

// Segment sweep (issue: segments that move few joints). Every point of body b travels at most
// λ_b in the world frame along the segment: the local bound about the segment's start `a`
// over b's whole chain (motion.cpp, body_local_prefix: the joints' actual axis distances at `a`,
// each term capped by the global weight's, so never more than Σ_{j ∈ chain(b)} W_j |Δq_j|). So b
// stays within its box at `a` grown by λ_b. Two bodies whose grown boxes are more than the
// pair's margin apart along some axis are that far apart all along the segment: the pair is
// settled without a query. Such a gap g is also a certificate entry of the usual form, about
// ref_t = 0: at `a` the ungrown boxes are g + λ_i + λ_j apart, at the other end the bodies are
// still in the grown boxes (≥ g), and the pair's local λ about `a` ≤ λ_i + λ_j (its terms are a
// prefix of each chain's: floating-point sums of terms ≥ 0 never decrease), so
// λ < (g + λ_i + λ_j) + g − 2s whenever g > s (margins exceed s: settings.py). Pairs farther
// than the break distance apart are not visited at all: their distance, like coal's bounds, is
// reported as at least that much. (With the global weights W_j alone the boxes were larger:
// lattice-9 smoothing did 2,463 capsule bounds per free check instead of 1,811, RESULTS.md.)
void Engine::segment_candidates(Point& a, const double* dq_abs, Broad& out) {
  out = Broad();
  const size_t np = w_.pairs.size();
  if (!c_.use_sweep || np < kSweepMinPairs) return;
  out.used = true;
  const size_t nb = w_.bodies.size();
  // Per body, the partial sums of its chain's global W_j |Δq_j| from its own joint upwards: the
  // first `below` of them are the body's share of a pair's global λ (the joints below the
  // pair's common ancestor, Pair::below_a/below_b). The box growth is the local bound (above);
  // a body none of whose joints moves (sum 0) keeps its box.
  body_lam_.assign(nb, 0.0);
  chain_sum_.resize(chain_begin_.back());
  out.lam_a.assign(chain_begin_.back(), 0.0);  // a chain that does not move: all 0, as local λ
  for (size_t i = 0; i < nb; ++i) {
    double acc = 0.0;
    double* out_i = chain_sum_.data() + chain_begin_[i];
    out_i[0] = 0.0;
    const std::vector<Body::Link>& chain = w_.bodies[i].chain;
    for (size_t x = 0; x < chain.size(); ++x) out_i[x + 1] = acc += chain[x].weight * dq_abs[chain[x].idx_v];
    body_lam_[i] = acc;  // the global bound (the lever Config::segment_lambda off)
    if (acc > 0.0 && c_.segment_lambda) body_lam_[i] = body_local_prefix(w_, (int)i, a, dq_abs, out.lam_a.data() + chain_begin_[i]);
  }
  fill_boxes(a, body_lam_.data());
  const double horizon = std::max(c_.break_distance, max_margin_);
  out.clearance = horizon;
  sweep(0.5 * horizon + kRoundingSlack, [&](int i, int j) {  // unvisited: g > horizon
    const int k = w_.pair_index(i, j);
    if (k < 0) return;
    const double g = box_gap(lo_[(size_t)i], hi_[(size_t)i], lo_[(size_t)j], hi_[(size_t)j]);
    if (g > c_.margin[(size_t)k]) out.clearance = std::min(out.clearance, g);
    else out.cand.push_back(k);
  });
  sort_pairs(out.cand);
  out.cand_lam.resize(out.cand.size());
  // The pair's global λ (World::pair_lambda's terms, summed per body: O(1) per candidate).
  for (size_t x = 0; x < out.cand.size(); ++x) {
    const Pair& pr = w_.pairs[(size_t)out.cand[x]];
    out.cand_lam[x] = chain_sum_[chain_begin_[(size_t)pr.a] + (size_t)pr.below_a] +
                      chain_sum_[chain_begin_[(size_t)pr.b] + (size_t)pr.below_b];
  }
  if (!c_.record) return;
  // The certificate lists every pair: the settled ones with the entry derived above.
  is_cand_.assign(np, 0);
  for (int k : out.cand) is_cand_[(size_t)k] = 1;
  for (size_t k = 0; k < np; ++k) {
    if (is_cand_[k]) continue;
    const Pair& pr = w_.pairs[k];
    const double g = box_gap(lo_[(size_t)pr.a], hi_[(size_t)pr.a], lo_[(size_t)pr.b], hi_[(size_t)pr.b]);
    const double grown = body_lam_[(size_t)pr.a] + body_lam_[(size_t)pr.b];
    if (c_.segment_lambda) {  // the pair's local λ about a (ref_t 0)
      const double lam = out.lam_a[chain_begin_[(size_t)pr.a] + (size_t)pr.below_a] +
                         out.lam_a[chain_begin_[(size_t)pr.b] + (size_t)pr.below_b];
      out.covers.push_back(Cover{(int)k, 0.0, 1.0, lam, 0.0, 1.0, g + grown, g});
    } else {
      out.covers.push_back(Cover{(int)k, 0.0, 1.0, w_.pair_lambda((int)k, dq_abs), -1.0, 1.0, g + grown, g});
    }
  }
}

// First pair within its margin at p (the cheapest deciding query per pair), or -1.
int Engine::probe(Point& p, Stats& st, const Broad* broad) {
  place(p, st);
  st.probes += 1;
  if (broad != nullptr && broad->used) {
    // Only the segment's candidates can be within a margin here, and of those the pairs that do
    // not move relative to each other (λ = 0) are as at the segment's ends, tested there. The
    // candidates were found with boxes grown for the whole segment; at p most of them are
    // farther apart than the margin already by their boxes at p (which contain the bodies), a
    // test 5-10× cheaper than the capsule bound.
    fill_boxes(p, nullptr);
    for (size_t x = 0; x < broad->cand.size(); ++x) {
      const int k = broad->cand[x];
      if (broad->cand_lam[x] <= 0.0) continue;
      const Pair& pr = w_.pairs[(size_t)k];
      if (box_gap(lo_[(size_t)pr.a], hi_[(size_t)pr.a], lo_[(size_t)pr.b], hi_[(size_t)pr.b]) > c_.margin[(size_t)k]) continue;
      if (dist_.static_bound(k, p, c_.margin[(size_t)k], st) < 0.0) return k;
    }
    return -1;
  }
  if (c_.use_sweep && w_.pairs.size() >= kSweepMinPairs) {
    candidates(p, cand_);
    for (int k : cand_)  // ascending: the same witness as the plain loop
      if (dist_.static_bound(k, p, c_.margin[(size_t)k], st) < 0.0) return k;
    return -1;
  }
  for (size_t k = 0; k < w_.pairs.size(); ++k)  // fixed order: the same witness every time
    if (dist_.static_bound((int)k, p, c_.margin[k], st) < 0.0) return (int)k;
  return -1;
}

int Engine::static_check(const double* q) {
  Stats st;
  dist_.begin_check();
  PointPtr p = new_point(q, st);
  const int k = probe(*p, st);
  st.probes -= 1;  // not a probe: a static check
  totals_ += st;
  return k;
}

// A yes/no static test (OMPL's state validity): no witness to report, so the pairs can be tried
// most-recently-colliding first — planners' rejected samples tend to hit the same pairs.
bool Engine::static_free(const double* q) {
  Stats st;
  dist_.begin_check();
  Point p;
  p.q.assign(q, q + w_.nq);
  place(p, st);
  bool free = true;
  if (c_.use_sweep && w_.pairs.size() >= kSweepMinPairs) {
    candidates(p, cand_);
    for (int k : cand_)
      if (dist_.static_bound(k, p, c_.margin[(size_t)k], st) < 0.0) {
        free = false;
        break;
      }
  } else {
    for (size_t i = 0; i < static_order_.size(); ++i) {
      const int k = static_order_[i];
      if (dist_.static_bound(k, p, c_.margin[(size_t)k], st) < 0.0) {
        if (i > 0) std::rotate(static_order_.begin(), static_order_.begin() + (long)i, static_order_.begin() + (long)i + 1);
        free = false;
        break;
      }
    }
  }
  totals_ += st;
  return free;
}
}  // namespace oe
