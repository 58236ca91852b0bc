// The certifier: per-pair bisection in priority queues (paper §3.1, §3.4), the path checker's two
// levels of queues and caches (paths.cpp), last_free (paths.cpp), static checks and broad phases
// (broad.cpp), and batches on threads (paths.cpp).
//
// Segment [qa, qb]. Every pair starts with one entry spanning the segment, unless (★)
// (certificate.hpp) already holds with the endpoint bounds. An entry [ta, tb] of pair k that is
// not covered is processed by computing η at its midpoint for that pair only — a pair within its
// margin there ends the check with a witness — and its two halves go back into the queue if
// still not covered. One queue per segment, ordered by decreasing non-covered length, so close,
// fast-moving pairs are refined first. When the queue is empty the segment is proven free.
//
// λ of an entry is λ of its pair on the whole segment times its length (λ is linear in |Δq|).
// The η an entry's midpoint must reach to cover both halves, half + 2s − min(η_a, η_b), is
// what the query is asked for (distance.cpp: capsule bound first, then coal refining only that
// far). Probes: before any bound, the first bisection points (t = 1/2, 1/4, 3/4, ...) are tested
// for every pair by the cheapest query that decides collision; a "fat" collision is found there.
//
// Failure atomicity. A step computes the bound of its entry before taking the entry out of the
// queue, so an exception (coal, the test hook, an interrupt raised at a signal poll between
// steps) leaves the queue as it was; `busy` is set while the queue changes, and a cached state
// found busy is dropped, never resumed. New states and vertex bounds enter the caches only once
// complete. A work budget (Config::max_pair_queries, max_seconds) ends a check only between
// units of work (paths.cpp), never inside a step, so it leaves no busy state either. Termination: a free evaluated configuration has η >= margin − slack > 0 unless coal
// gave no bound there (η = 0); an entry deeper than kMaxDepth raises instead of looping.
#include <algorithm>
#include <cmath>
#include <limits>

#include "states.hpp"

namespace oe {

void (*signal_hook)() = nullptr;

Stats& Stats::operator+=(const Stats& o) {
  pair_queries += o.pair_queries;
  capsule_bounds += o.capsule_bounds;
  fk_evaluations += o.fk_evaluations;
  points += o.points;
  probes += o.probes;
  unbounded += o.unbounded;
  max_depth = std::max(max_depth, o.max_depth);
  return *this;
}

// ---------------------------------------------------------------------- engine
Engine::Engine(std::shared_ptr<const World> world, std::shared_ptr<const Config> config)
    : wp_(std::move(world)), w_(*wp_), cp_(std::move(config)), c_(*cp_), kin_(w_), dist_(w_) {
  if (c_.margin.size() != w_.pairs.size() || c_.strict2.size() != w_.pairs.size())
    throw std::invalid_argument("config: one margin and one strict clearance per pair");
  dist_.use_capsules_ = c_.use_capsules;
  dist_.use_fronts_ = c_.use_fronts;
  if (c_.gjk_max_iterations < 1) throw std::invalid_argument("config: gjk_max_iterations must be >= 1");
  dist_.gjk_iterations_ = (size_t)c_.gjk_max_iterations;
  static_order_.resize(w_.pairs.size());
  for (size_t k = 0; k < static_order_.size(); ++k) static_order_[k] = (int)k;
  for (double m : c_.margin) max_margin_ = std::max(max_margin_, m);
  chain_begin_.assign(w_.bodies.size() + 1, 0);
  for (size_t i = 0; i < w_.bodies.size(); ++i) chain_begin_[i + 1] = chain_begin_[i] + w_.bodies[i].chain.size() + 1;
  // The caches hold at most cache_size segments and twice as many vertices, and at most
  // kCacheBudget bytes of configurations between them: a 180-DOF configuration with its body
  // placements and axis distances is ~50 kB, so 2,048 of them would be ~100 MB; an undecided
  // segment keeps its bisection points (counted as 8).
  const double point_bytes = (double)sizeof(Point) + 8.0 * w_.nq + 48.0 * (double)w_.model.njoints +
                             (double)w_.moving.size() * (double)(sizeof(Transform3s) + 2 * sizeof(Vec3s)) +
                             8.0 * (double)w_.axis_e_size;  // Point::axis_e
  const double vertex_bytes = point_bytes + (w_.pairs.size() < kSweepMinPairs ? 16.0 * (double)w_.pairs.size() : 4096.0);
  vertex_capacity_ = std::min<int64_t>(2 * c_.cache_size, std::max<int64_t>(16, (int64_t)(0.5 * kCacheBudget / vertex_bytes)));
  segment_capacity_ = std::min<int64_t>(c_.cache_size, std::max<int64_t>(16, (int64_t)(0.5 * kCacheBudget / (8.0 * point_bytes))));
  if (c_.cache_size <= 0) vertex_capacity_ = segment_capacity_ = 0;
}

std::string Engine::key(const double* q) const {
  return std::string(reinterpret_cast<const char*>(q), sizeof(double) * (size_t)w_.nq);
}

PointPtr Engine::new_point(const double* q, Stats& st) {
  auto p = std::make_shared<Point>();
  p->q.assign(q, q + w_.nq);
  st.points += 1;
  return p;
}

void Engine::place(Point& p, Stats& st) {
  if (p.placed) return;
  kin_.place(p);
  st.fk_evaluations += 1;
}

void Engine::poll_signals() {
  if (signal_hook != nullptr && ++steps_since_poll_ >= 256) {
    steps_since_poll_ = 0;
    signal_hook();  // throws (e.g. KeyboardInterrupt) at this safe point, between steps
  }
}


VertexPtr Engine::vertex(const double* q, Stats& st) {
  const std::string kq = key(q);
  if (VertexPtr* hit = vertices_.get(kq)) return *hit;
  auto v = std::make_shared<Vertex>();
  v->point = new_point(q, st);
  if (w_.pairs.size() < kSweepMinPairs) v->dense.resize(w_.pairs.size());
  vertices_.put(kq, v, vertex_capacity_);  // filled lazily; a NaN entry is "not computed"
  return v;
}

// coal η of pair k at a vertex (cached on it), or -1 when within the margin.
// coal η of pair k at a vertex, or -1 when within the margin; refined up to `need` [m] (the most
// any entry of the segment can ask of it), kept on the vertex for other segments.
double Engine::endpoint_eta(Vertex& v, int k, double need, Stats& st, bool& within) {
  VertexBound& vbk = v.bound(k);
  double& e = vbk.eta;
  double& upto = vbk.upto;
  if (!std::isnan(e) && (e < 0.0 || e >= need || upto >= need)) {
    within = e < 0.0;
    return e;
  }
  place(*v.point, st);
  bool in = false;
  const double brk = std::min(need, c_.break_distance);
  const double got = dist_.coal_eta(k, *v.point, c_.margin[(size_t)k], brk, st, in, need);
  e = in ? -1.0 : got;  // written once complete: an exception above leaves the old value
  upto = need;
  within = in;
  return e;
}

SegmentPtr Engine::new_segment(const double* qa, const double* qb, const VertexPtr& va, const VertexPtr& vb,
                               const Broad& broad, Stats& st) {
  auto s = std::make_shared<Segment>();
  const int n = w_.nq;
  s->qa.assign(qa, qa + n);
  s->qb.assign(qb, qb + n);
  s->dq.resize((size_t)n);
  s->dq_abs.resize((size_t)n);
  for (int i = 0; i < n; ++i) {
    s->dq[(size_t)i] = qb[i] - qa[i];
    s->dq_abs[(size_t)i] = std::fabs(s->dq[(size_t)i]);
  }
  const double* dq_abs = s->dq_abs.data();
  s->va = va;
  s->vb = vb;
  s->points = {va->point, vb->point};
  s->at[0.0] = 0;
  s->at[1.0] = 1;
  place(*va->point, st);
  place(*vb->point, st);
  std::vector<Entry> heap;
  // The broad phase settled every pair but its candidates (segment_candidates). With it, the
  // candidates' local λ at both ends come from per-body prefixes (Broad::lam_a, lam_b_ here):
  // the same values as local_lambda's, one chain walk per body instead of two per pair.
  if (broad.used && c_.segment_lambda) {
    lam_b_.assign(chain_begin_.back(), 0.0);
    for (size_t i = 0; i < w_.bodies.size(); ++i)
      if (!w_.bodies[i].chain.empty()) body_local_prefix(w_, (int)i, *vb->point, dq_abs, lam_b_.data() + chain_begin_[i]);
  }
  const auto ends_lambda = [&](const std::vector<double>& pre, const Pair& pr) {
    return pre[chain_begin_[(size_t)pr.a] + (size_t)pr.below_a] + pre[chain_begin_[(size_t)pr.b] + (size_t)pr.below_b];
  };
  const size_t count = broad.used ? broad.cand.size() : w_.pairs.size();
  double clearance = broad.used ? broad.clearance : kInf;
  if (c_.record) s->covers = broad.covers;
  for (size_t x = 0; x < count; ++x) {
    const size_t k = broad.used ? (size_t)broad.cand[x] : x;
    Lam L{broad.used ? broad.cand_lam[x] : w_.pair_lambda((int)k, dq_abs), -1.0, 1.0};
    if (c_.segment_lambda && L.lam > 0.0) {  // both ends are points of the segment
      const Pair& pr = w_.pairs[k];
      L = least(L, Lam{broad.used ? ends_lambda(broad.lam_a, pr) : local_lambda(w_, (int)k, *va->point, 1.0, dq_abs), 0.0, 1.0});
      L = least(L, Lam{broad.used ? ends_lambda(lam_b_, pr) : local_lambda(w_, (int)k, *vb->point, 1.0, dq_abs), 1.0, 1.0});
    }
    const double lam = L.lam;
    const double s2 = c_.strict2[k];
    // λ = 0: no joint below the pair's common ancestor moves (the bound is a sum of such
    // joints' |Δq| with positive weights, or a body on the joint's axis), so the two bodies keep
    // their relative placement and their distance all along: one end decides, and its bound
    // holds at the other end too (their relative placements differ by rounding only, ~1e-15 m,
    // far inside the slack every η keeps).
    const bool rigid = lam == 0.0;
    // Capsules at both ends may settle the pair (and prove both ends beyond the margin).
    const double ca = dist_.capsule_bound((int)k, *va->point);
    const double cb = rigid ? ca : dist_.capsule_bound((int)k, *vb->point);
    if (ca > c_.margin[k] && cb > c_.margin[k] && deficit(lam, ca, cb, s2) < -kCoverSlack) {
      st.capsule_bounds += rigid ? 1 : 2;
      clearance = std::min(clearance, oe::clearance_bound(lam, ca, cb));
      if (c_.record) s->covers.push_back(Cover{(int)k, 0.0, 1.0, lam, L.ref_t, L.ref_len, ca, cb});
      continue;
    }
    bool within = false;
    // Neither end ever needs more than λ + 2s (it would cover the whole segment alone).
    const double need = lam + s2;
    double ea = endpoint_eta(*va, (int)k, need, st, within);
    if (within) {
      s->status = 0;
      s->witness = Witness{0.0, s->qa, (int)k, c_.margin[k]};
      return s;
    }
    double eb = ea;
    if (rigid) {
      // The bound holds at the other end (above), so it is that vertex's bound too: kept there,
      // the next segment from it finds it. A walk step moves one joint, so most near pairs are
      // rigid on it and on the steps that follow; without this each accepted step queried them
      // all again at its new vertex (17 % of the lattice-9 walk's pair queries).
      VertexBound& at_b = vb->bound((int)k);
      const VertexBound& at_a = va->bound((int)k);
      // (Unless vb holds one that serves this need already, or a "within" found there.)
      if (std::isnan(at_b.eta) || (at_b.eta >= 0.0 && at_b.eta < need && at_b.upto < need)) at_b = at_a;
    } else {
      eb = endpoint_eta(*vb, (int)k, need, st, within);
      if (within) {
        s->status = 0;
        s->witness = Witness{1.0, s->qb, (int)k, c_.margin[k]};
        return s;
      }
    }
    ea = std::max(ea, ca);  // both are lower bounds: the larger one is
    eb = std::max(eb, cb);
    const double nc = deficit(lam, ea, eb, s2);
    if (nc < -kCoverSlack) {
      clearance = std::min(clearance, oe::clearance_bound(lam, ea, eb));
      if (c_.record) s->covers.push_back(Cover{(int)k, 0.0, 1.0, lam, L.ref_t, L.ref_len, ea, eb});
    } else {
      heap.push_back(Entry{-nc, (int)k, 0.0, 1.0, ea, eb, lam, L.ref_t, L.ref_len, 0, 1, 0});
    }
  }
  std::make_heap(heap.begin(), heap.end(), EntryAfter());
  s->heap = std::move(heap);
  s->clearance = clearance;
  if (s->heap.empty()) s->status = 1;
  return s;
}

int Engine::step(Segment& s, Stats& st) {
  poll_signals();
  const Entry e = s.heap.front();  // peek: the entry leaves the queue once its bound is known
  if (e.depth >= kMaxDepth)
    throw CertificationFailure("no usable distance bound: bisection reached its depth limit for pair " +
                             w_.bodies[(size_t)w_.pairs[(size_t)e.k].a].name + " / " +
                             w_.bodies[(size_t)w_.pairs[(size_t)e.k].b].name);
  const double tm = 0.5 * (e.ta + e.tb);
  int im;
  auto it = s.at.find(tm);
  if (it == s.at.end()) {
    std::vector<double> q((size_t)w_.nq);
    for (int i = 0; i < w_.nq; ++i) q[(size_t)i] = s.qa[(size_t)i] + tm * s.dq[(size_t)i];
    s.points.push_back(new_point(q.data(), st));
    im = (int)s.points.size() - 1;
    s.at[tm] = im;
  } else {
    im = it->second;
  }
  Point& pm = *s.points[(size_t)im];
  place(pm, st);
  const size_t K = (size_t)e.k;
  // λ of the two halves: half the entry's, or re-derived from the midpoint and each half's other
  // end, whichever is smaller (all bounds; motion.cpp, local_lambda).
  const double half_len = 0.5 * (e.tb - e.ta);
  Lam Ll{0.5 * e.lam, e.ref_t, e.ref_len}, Lr = Ll;  // half the parent's: the same derivation
  if (c_.segment_lambda && Ll.lam > 0.0) {
    const Lam at_m{local_lambda(w_, e.k, pm, half_len, s.dq_abs.data()), tm, half_len};
    Ll = least(least(Ll, at_m), Lam{local_lambda(w_, e.k, *s.points[(size_t)e.pa], half_len, s.dq_abs.data()), e.ta, half_len});
    Lr = least(least(Lr, at_m), Lam{local_lambda(w_, e.k, *s.points[(size_t)e.pb], half_len, s.dq_abs.data()), e.tb, half_len});
  }
  const double lam_l = Ll.lam, lam_r = Lr.lam;
  const double s2 = c_.strict2[K];
  const double need = std::max(eta_needed(lam_l, e.ea, s2), eta_needed(lam_r, e.eb, s2));
  const double em = dist_.eta(e.k, pm, c_.margin[K], need, c_.break_distance, st);
  s.busy = true;
  std::pop_heap(s.heap.begin(), s.heap.end(), EntryAfter());
  s.heap.pop_back();
  const int depth = e.depth + 1;
  if (depth > s.max_depth) s.max_depth = depth;
  if (depth > st.max_depth) st.max_depth = depth;
  if (em < 0.0) {
    s.status = 0;
    s.witness = Witness{tm, pm.q, e.k, c_.margin[K]};
    s.busy = false;
    return 0;
  }
  double nc = deficit(lam_l, e.ea, em, s2);
  if (nc < -kCoverSlack) {
    s.clearance = std::min(s.clearance, oe::clearance_bound(lam_l, e.ea, em));
    if (c_.record) s.covers.push_back(Cover{e.k, e.ta, tm, lam_l, Ll.ref_t, Ll.ref_len, e.ea, em});
  } else {
    s.heap.push_back(Entry{-nc, e.k, e.ta, tm, e.ea, em, lam_l, Ll.ref_t, Ll.ref_len, e.pa, im, depth});
    std::push_heap(s.heap.begin(), s.heap.end(), EntryAfter());
  }
  nc = deficit(lam_r, em, e.eb, s2);
  if (nc < -kCoverSlack) {
    s.clearance = std::min(s.clearance, oe::clearance_bound(lam_r, em, e.eb));
    if (c_.record) s.covers.push_back(Cover{e.k, tm, e.tb, lam_r, Lr.ref_t, Lr.ref_len, em, e.eb});
  } else {
    s.heap.push_back(Entry{-nc, e.k, tm, e.tb, em, e.eb, lam_r, Lr.ref_t, Lr.ref_len, im, e.pb, depth});
    std::push_heap(s.heap.begin(), s.heap.end(), EntryAfter());
  }
  if (s.heap.empty()) s.status = 1;
  s.busy = false;
  return s.status;
}

}  // namespace oe
