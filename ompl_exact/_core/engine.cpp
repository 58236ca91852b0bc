// The certifier: per-pair bisection in priority queues (paper §3.1, §3.4), the path checker's two
// levels of queues and caches, last_free, static checks, and batches on threads.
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
// complete. Termination: a free evaluated configuration has η >= margin − slack > 0 unless coal
// gave no bound there (η = 0); an entry deeper than kMaxDepth raises instead of looping.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "core.hpp"

namespace oe {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Worlds with at least this many pairs use the broad phases (boxes, sweep-and-prune) below.
constexpr size_t kSweepMinPairs = 64;
// Bytes of configurations the two caches may hold together (see Engine::Engine).
constexpr double kCacheBudget = 256.0 * 1024 * 1024;
}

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

// ---------------------------------------------------------------------- LRU
template <typename V>
V* LRU<V>::get(const std::string& key) {
  auto it = index_.find(key);
  if (it == index_.end()) return nullptr;
  list_.splice(list_.end(), list_, it->second);
  return &it->second->second;
}

template <typename V>
void LRU<V>::put(const std::string& key, V value, int64_t capacity) {
  if (capacity <= 0) return;
  auto it = index_.find(key);
  if (it != index_.end()) {
    it->second->second = std::move(value);
    list_.splice(list_.end(), list_, it->second);
  } else {
    list_.emplace_back(key, std::move(value));
    index_[key] = std::prev(list_.end());
  }
  while ((int64_t)list_.size() > capacity) {
    index_.erase(list_.front().first);
    list_.pop_front();
  }
}

template <typename V>
void LRU<V>::erase(const std::string& key) {
  auto it = index_.find(key);
  if (it == index_.end()) return;
  list_.erase(it->second);
  index_.erase(it);
}

// ---------------------------------------------------------------------- states
struct Entry {
  double key;      // −deficit (min-heap on key = max-heap on the non-covered length)
  int k;
  double ta, tb, ea, eb;
  double lam;      // λ of the pair on [ta, tb] [m]
  double ref_t, ref_len;  // how λ was derived (Cover)
  int pa, pb;      // point indices in the segment
  int depth;
};
struct EntryAfter {  // strict total order (key, pair, ta): deterministic
  bool operator()(const Entry& a, const Entry& b) const {
    if (a.key != b.key) return a.key > b.key;
    if (a.k != b.k) return a.k > b.k;
    return a.ta > b.ta;
  }
};

struct VertexBound {
  double eta = std::numeric_limits<double>::quiet_NaN();  // coal η (NaN: not computed; −1: within)
  double upto = 0.0;         // the η that query was asked to prove (it is exact below)
};
// A path vertex and the bounds computed there, shared by the segments that meet at it. Small
// worlds keep one slot per pair; large ones a map of the pairs actually queried (the broad
// phase settles most of them without a query, and 16 bytes × 16,299 pairs per cached vertex
// would be 260 kB on lattice-9).
struct Vertex {
  PointPtr point;
  std::vector<VertexBound> dense;
  std::unordered_map<int, VertexBound> sparse;
  VertexBound& bound(int k) { return dense.empty() ? sparse[k] : dense[(size_t)k]; }
};

struct Segment {
  std::vector<double> qa, qb, dq, dq_abs;
  std::vector<Entry> heap;
  std::vector<PointPtr> points;          // 0 = qa, 1 = qb
  std::unordered_map<double, int> at;    // t -> point index (dyadic: exact keys)
  VertexPtr va, vb;
  int8_t status = -1;                    // 1 free, 0 colliding, -1 undecided
  Witness witness;
  double clearance = kInf;
  int max_depth = 0;
  bool busy = false;
  std::vector<Cover> covers;             // Config::record: the covered entries (canonical orientation)
};

namespace {

// The smallest of a few λ bounds, with its derivation (Cover).
struct Lam {
  double lam, ref_t, ref_len;
};
inline Lam least(const Lam& a, const Lam& b) { return b.lam < a.lam ? b : a; }

}  // namespace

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
  // The caches hold at most cache_size segments and twice as many vertices, and at most
  // kCacheBudget bytes of configurations between them: a 180-DOF configuration with its body
  // placements is ~35 kB, so 2,048 of them would be ~70 MB; an undecided segment keeps its
  // bisection points (counted as 8).
  const double point_bytes = (double)sizeof(Point) + 8.0 * w_.nq + 48.0 * (double)w_.model.njoints +
                             (double)w_.moving.size() * (double)(sizeof(Transform3s) + 2 * sizeof(Vec3s));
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

// Sweep-and-prune on the boxes lo_/hi_ (one per body), each grown by `pad` [m]: sorted along x,
// then every pair overlapping on x is tested on y and z.
template <typename F>
void Engine::sweep(double pad, F&& on_overlap) {
  const size_t nb = w_.bodies.size();
  sweep_.resize(nb);
  for (size_t i = 0; i < nb; ++i) sweep_[i] = {lo_[i][0], (int)i};
  std::sort(sweep_.begin(), sweep_.end());
  const double grow = 2.0 * pad;
  for (size_t x = 0; x < nb; ++x) {
    const int i = sweep_[x].second;
    const Vec3s& hi_i = hi_[(size_t)i];
    const Vec3s& lo_i = lo_[(size_t)i];
    for (size_t y = x + 1; y < nb && sweep_[y].first <= hi_i[0] + grow; ++y) {
      const int j = sweep_[y].second;
      const Vec3s& lo_j = lo_[(size_t)j];
      const Vec3s& hi_j = hi_[(size_t)j];
      if (lo_j[1] > hi_i[1] + grow || lo_i[1] > hi_j[1] + grow || lo_j[2] > hi_i[2] + grow || lo_i[2] > hi_j[2] + grow)
        continue;
      on_overlap(i, j);
    }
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

void Engine::candidates(Point& p, std::vector<int>& out) {
  out.clear();
  fill_boxes(p, nullptr);
  sweep(0.5 * max_margin_, [&](int i, int j) {
    auto it = w_.pair_of.find(((uint64_t)std::min(i, j) << 32) | (uint64_t)std::max(i, j));
    if (it != w_.pair_of.end()) out.push_back(it->second);
  });
  std::sort(out.begin(), out.end());
}

// Segment sweep (issue: segments that move few joints). Every point of body b travels at most
// λ_b = Σ_{j ∈ chain(b)} w_j |Δq_j| in the world frame along the segment (motion.cpp: the same
// bound as a pair's, over the whole chain), so b stays within its box at `a` grown by λ_b. Two
// bodies whose grown boxes are more than the pair's margin apart along some axis are that far
// apart all along the segment: the pair is settled without a query. Such a gap g is also a
// certificate entry of the usual form: at `a` the ungrown boxes are g + λ_i + λ_j apart, at the
// other end the bodies are still in the grown boxes (≥ g), and the pair's λ ≤ λ_i + λ_j, so
// λ < (g + λ_i + λ_j) + g − 2s whenever g > s (margins exceed s: settings.py). Pairs farther
// than the break distance apart are not visited at all: their distance, like coal's bounds, is
// reported as at least that much.
void Engine::segment_candidates(Point& a, const double* dq_abs, Broad& out) {
  out = Broad();
  const size_t np = w_.pairs.size();
  if (!c_.use_sweep || np < kSweepMinPairs) return;
  out.used = true;
  const size_t nb = w_.bodies.size();
  body_lam_.assign(nb, 0.0);
  for (size_t i = 0; i < nb; ++i)
    for (const Body::Link& l : w_.bodies[i].chain) body_lam_[i] += l.weight * dq_abs[l.idx_v];
  fill_boxes(a, body_lam_.data());
  const double horizon = std::max(c_.break_distance, max_margin_);
  out.clearance = horizon;
  sweep(0.5 * horizon + kRoundingSlack, [&](int i, int j) {  // unvisited: g > horizon
    auto it = w_.pair_of.find(((uint64_t)std::min(i, j) << 32) | (uint64_t)std::max(i, j));
    if (it == w_.pair_of.end()) return;
    const int k = it->second;
    const double g = box_gap(lo_[(size_t)i], hi_[(size_t)i], lo_[(size_t)j], hi_[(size_t)j]);
    if (g > c_.margin[(size_t)k]) out.clearance = std::min(out.clearance, g);
    else out.cand.push_back(k);
  });
  std::sort(out.cand.begin(), out.cand.end());
  out.cand_lam.resize(out.cand.size());
  for (size_t x = 0; x < out.cand.size(); ++x) out.cand_lam[x] = w_.pair_lambda(out.cand[x], dq_abs);
  if (!c_.record) return;
  // The certificate lists every pair: the settled ones with the entry derived above.
  is_cand_.assign(np, 0);
  for (int k : out.cand) is_cand_[(size_t)k] = 1;
  for (size_t k = 0; k < np; ++k) {
    if (is_cand_[k]) continue;
    const Pair& pr = w_.pairs[k];
    const double g = box_gap(lo_[(size_t)pr.a], hi_[(size_t)pr.a], lo_[(size_t)pr.b], hi_[(size_t)pr.b]);
    const double grown = body_lam_[(size_t)pr.a] + body_lam_[(size_t)pr.b];
    out.covers.push_back(Cover{(int)k, 0.0, 1.0, w_.pair_lambda((int)k, dq_abs), -1.0, 1.0, g + grown, g});
  }
}

// First pair within its margin at p (the cheapest deciding query per pair), or -1.
int Engine::probe(Point& p, Stats& st, const Broad* broad) {
  place(p, st);
  st.probes += 1;
  if (broad != nullptr && broad->used) {
    // Only the segment's candidates can be within a margin here, and of those the pairs that do
    // not move relative to each other (λ = 0) are as at the segment's ends, tested there.
    for (size_t x = 0; x < broad->cand.size(); ++x) {
      const int k = broad->cand[x];
      if (broad->cand_lam[x] > 0.0 && dist_.static_bound(k, p, c_.margin[(size_t)k], st) < 0.0) return k;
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
  // The broad phase settled every pair but its candidates (segment_candidates).
  const size_t count = broad.used ? broad.cand.size() : w_.pairs.size();
  double clearance = broad.used ? broad.clearance : kInf;
  if (c_.record) s->covers = broad.covers;
  for (size_t x = 0; x < count; ++x) {
    const size_t k = broad.used ? (size_t)broad.cand[x] : x;
    Lam L{broad.used ? broad.cand_lam[x] : w_.pair_lambda((int)k, dq_abs), -1.0, 1.0};
    if (c_.segment_lambda && L.lam > 0.0) {  // both ends are points of the segment
      L = least(L, Lam{local_lambda(w_, (int)k, *va->point, 1.0, dq_abs), 0.0, 1.0});
      L = least(L, Lam{local_lambda(w_, (int)k, *vb->point, 1.0, dq_abs), 1.0, 1.0});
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
    if (!rigid) {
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

namespace {

// Probe parameters of the first `levels` bisection levels, in bisection order.
std::vector<std::vector<double>> probe_levels_ts(int levels) {
  std::vector<std::vector<double>> out;
  for (int level = 1; level <= levels; ++level) {
    const double n = std::ldexp(1.0, level);
    std::vector<double> ts;
    for (int i = 1; i < (int)n; i += 2) ts.push_back(i / n);
    out.push_back(ts);
  }
  return out;
}

int probe_levels(const Config& c, double length) {
  if (c.probe_spacing <= 0.0) return c.probe_depth;
  int levels = 0;
  while (levels < c.probe_depth && length > c.probe_spacing * std::ldexp(1.0, levels)) ++levels;
  return levels;
}

double norm_diff(const double* a, const double* b, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += (b[i] - a[i]) * (b[i] - a[i]);
  return std::sqrt(s);
}

}  // namespace


// ---------------------------------------------------------------------- paths
namespace {
// A decided segment state keeps only its verdict (and certificate entries): its points and
// queue are dropped, so the cache holds what the next query can reuse and no more.
void release_decided(const std::vector<SegmentPtr>& segs) {
  for (const SegmentPtr& s : segs) {
    if (!s || s->status == -1 || s->points.empty()) continue;
    s->points = {};
    s->at = {};
    s->heap = {};
    s->va.reset();
    s->vb.reset();
  }
}
}  // namespace

PathOutcome Engine::collision(int i, const Segment& s, bool flip, std::vector<int8_t>& status,
                              const std::vector<SegmentPtr>& segs, int reused, Stats& st) {
  PathOutcome out;
  for (size_t j = 0; j < segs.size(); ++j) {  // proven parts of the path, and every copy of this one
    if (segs[j] && segs[j]->status == 1) status[j] = 1;
    else if (segs[j].get() == &s) status[j] = 0;
  }
  release_decided(segs);
  status[(size_t)i] = 0;
  out.free = false;
  out.segment = i;
  out.witness = s.witness;
  if (flip) out.witness.t = 1.0 - out.witness.t;
  out.status = status;
  out.reused = reused;
  out.stats = st;
  totals_ += st;
  return out;
}

PathOutcome Engine::check_path(const double* qs, int n_vertices) {
  Stats st;
  dist_.begin_check();
  const int n = w_.nq;
  const int n_seg = n_vertices - 1;
  PathOutcome out;
  if (n_seg <= 0) {  // a single configuration: a static check
    PointPtr p = new_point(qs, st);
    const int k = probe(*p, st);
    st.probes -= 1;
    out.free = k < 0;
    if (!out.free) out.witness = Witness{0.0, p->q, k, c_.margin[(size_t)k]};
    out.stats = st;
    totals_ += st;
    return out;
  }
  std::vector<int8_t> status((size_t)n_seg, -1);
  std::vector<SegmentPtr> segs((size_t)n_seg);
  std::vector<std::string> keys((size_t)n_seg);
  std::vector<bool> flipped((size_t)n_seg);
  int reused = 0;
  // Cached segments first: a known collision ends the check at once.
  for (int i = 0; i < n_seg; ++i) {
    std::string ka = key(qs + (size_t)i * n), kb = key(qs + (size_t)(i + 1) * n);
    flipped[(size_t)i] = kb < ka;
    keys[(size_t)i] = flipped[(size_t)i] ? kb + ka : ka + kb;
    SegmentPtr* hit = segments_.get(keys[(size_t)i]);
    if (hit == nullptr) continue;
    if ((*hit)->busy) {  // interrupted mid-step by an earlier call: its queue may miss an entry
      segments_.erase(keys[(size_t)i]);
      continue;
    }
    segs[(size_t)i] = *hit;
    reused += 1;
    cache_hits_ += 1;
    if (segs[(size_t)i]->status == 0) return collision(i, *segs[(size_t)i], flipped[(size_t)i], status, segs, reused, st);
    if (segs[(size_t)i]->status == 1) status[(size_t)i] = 1;
  }
  // A segment repeated within the path (either direction) is one state: later occurrences alias
  // the first and never enter the queues themselves.
  std::vector<int> alias((size_t)n_seg);
  std::unordered_map<std::string, int> first_of;
  for (int i = 0; i < n_seg; ++i) alias[(size_t)i] = first_of.emplace(keys[(size_t)i], i).first->second;
  std::vector<int> fresh;
  for (int i = 0; i < n_seg; ++i)
    if (!segs[(size_t)i] && alias[(size_t)i] == i) fresh.push_back(i);
  // New segments' vertices (canonical orientation) and broad phases, before any probe.
  std::vector<VertexPtr> va_of((size_t)n_seg), vb_of((size_t)n_seg);
  std::vector<Broad> broad((size_t)n_seg);
  {
    std::vector<double> dq_abs((size_t)n);
    for (int i : fresh) {
      const bool flip = flipped[(size_t)i];
      const double* a = qs + (size_t)(flip ? i + 1 : i) * n;
      const double* b = qs + (size_t)(flip ? i : i + 1) * n;
      va_of[(size_t)i] = vertex(a, st);
      vb_of[(size_t)i] = vertex(b, st);
      if (!c_.use_sweep || w_.pairs.size() < kSweepMinPairs) continue;
      place(*va_of[(size_t)i]->point, st);
      for (int j = 0; j < n; ++j) dq_abs[(size_t)j] = std::fabs(b[j] - a[j]);
      segment_candidates(*va_of[(size_t)i]->point, dq_abs.data(), broad[(size_t)i]);
    }
  }

  // Probes on new segments, level by level, longest first: a "fat" collision anywhere on the
  // path is found before any bound. Probe points (path orientation) are kept for the bisection.
  std::vector<std::unordered_map<double, PointPtr>> probed((size_t)n_seg);
  {
    std::vector<double> length((size_t)n_seg, 0.0);
    std::vector<int> levels((size_t)n_seg, 0);
    int max_levels = 0;
    for (int i : fresh) {
      length[(size_t)i] = norm_diff(qs + (size_t)i * n, qs + (size_t)(i + 1) * n, n);
      levels[(size_t)i] = probe_levels(c_, length[(size_t)i]);
      max_levels = std::max(max_levels, levels[(size_t)i]);
    }
    std::vector<int> by_length = fresh;
    std::stable_sort(by_length.begin(), by_length.end(), [&](int a, int b) { return length[(size_t)a] > length[(size_t)b]; });
    const auto level_ts = probe_levels_ts(max_levels);
    std::vector<double> q((size_t)n);
    for (int level = 0; level < max_levels; ++level) {
      for (int i : by_length) {
        if (level >= levels[(size_t)i]) continue;
        const double* a = qs + (size_t)i * n;
        const double* b = qs + (size_t)(i + 1) * n;
        for (double t : level_ts[(size_t)level]) {
          for (int j = 0; j < n; ++j) q[(size_t)j] = a[j] + t * (b[j] - a[j]);
          PointPtr p = new_point(q.data(), st);
          probed[(size_t)i][t] = p;
          const int k = probe(*p, st, &broad[(size_t)i]);
          if (k >= 0) {
            auto dead = std::make_shared<Segment>();
            dead->status = 0;
            dead->witness = Witness{flipped[(size_t)i] ? 1.0 - t : t, p->q, k, c_.margin[(size_t)k]};
            segments_.put(keys[(size_t)i], dead, segment_capacity_);
            segs[(size_t)i] = dead;
            return collision(i, *dead, flipped[(size_t)i], status, segs, reused, st);
          }
        }
      }
    }
  }
  // New segments: vertex bounds and queues, stored in canonical orientation once complete.
  for (int i : fresh) {
    const bool flip = flipped[(size_t)i];
    const double* a = qs + (size_t)(flip ? i + 1 : i) * n;
    const double* b = qs + (size_t)(flip ? i : i + 1) * n;
    SegmentPtr seg = new_segment(a, b, va_of[(size_t)i], vb_of[(size_t)i], broad[(size_t)i], st);
    for (auto& tp : probed[(size_t)i]) {
      const double t = flip ? 1.0 - tp.first : tp.first;
      if (seg->at.count(t)) continue;
      seg->points.push_back(tp.second);
      seg->at[t] = (int)seg->points.size() - 1;
    }
    segments_.put(keys[(size_t)i], seg, segment_capacity_);
    segs[(size_t)i] = seg;
    if (seg->status == 0) return collision(i, *seg, flip, status, segs, reused, st);
  }
  for (int i = 0; i < n_seg; ++i) {
    if (!segs[(size_t)i]) segs[(size_t)i] = segs[(size_t)alias[(size_t)i]];
    if (segs[(size_t)i]->status == 1) status[(size_t)i] = 1;
  }
  // The path queue: one entry per undecided segment state, keyed by its first entry.
  using PE = std::pair<double, int>;  // (−top deficit... stored as the entry key, segment index)
  auto pe_after = [](const PE& x, const PE& y) { return x.first != y.first ? x.first > y.first : x.second > y.second; };
  std::vector<PE> path_heap;
  for (int i = 0; i < n_seg; ++i)
    if (segs[(size_t)i]->status == -1 && alias[(size_t)i] == i) path_heap.emplace_back(segs[(size_t)i]->heap.front().key, i);
  std::make_heap(path_heap.begin(), path_heap.end(), pe_after);
  while (!path_heap.empty()) {
    std::pop_heap(path_heap.begin(), path_heap.end(), pe_after);
    const int i = path_heap.back().second;
    path_heap.pop_back();
    Segment& seg = *segs[(size_t)i];
    const int r = step(seg, st);
    if (r == 0) return collision(i, seg, flipped[(size_t)i], status, segs, reused, st);
    if (r == -1) {
      path_heap.emplace_back(seg.heap.front().key, i);
      std::push_heap(path_heap.begin(), path_heap.end(), pe_after);
    }
  }
  release_decided(segs);
  double clearance = kInf;
  for (int i = 0; i < n_seg; ++i) {
    status[(size_t)i] = 1;
    clearance = std::min(clearance, segs[(size_t)i]->clearance);
  }
  if (c_.record) {  // the certificate, segment by segment in path orientation
    out.covers.resize((size_t)n_seg);
    for (int i = 0; i < n_seg; ++i) {
      for (Cover c : segs[(size_t)i]->covers) {
        if (flipped[(size_t)i]) {
          c = Cover{c.k, 1.0 - c.tb, 1.0 - c.ta, c.lam, c.ref_t < 0.0 ? c.ref_t : 1.0 - c.ref_t, c.ref_len, c.eta_b, c.eta_a};
        }
        out.covers[(size_t)i].push_back(c);
      }
    }
  }
  out.free = true;
  out.clearance = clearance;
  out.status = status;
  out.reused = reused;
  out.stats = st;
  totals_ += st;
  return out;
}

SegmentOutcome Engine::check_segment(const double* qa, const double* qb) {
  std::vector<double> qs(2 * (size_t)w_.nq);
  std::memcpy(qs.data(), qa, sizeof(double) * (size_t)w_.nq);
  std::memcpy(qs.data() + w_.nq, qb, sizeof(double) * (size_t)w_.nq);
  const PathOutcome p = check_path(qs.data(), 2);
  SegmentOutcome out;
  out.free = p.free;
  out.witness = p.witness;
  out.clearance = p.clearance;
  out.stats = p.stats;
  return out;
}

// ---------------------------------------------------------------------- last_free
// Entries processed left to right (smallest ta first): when the leftmost open entry starts at ta,
// [0, ta] is covered for every pair. Stops once a witness lies within `tol` of that point.
LastFreeOutcome Engine::last_free(const double* qa, const double* qb, double tol) {
  Stats st;
  dist_.begin_check();
  LastFreeOutcome out;
  const int n = w_.nq;
  const size_t np = w_.pairs.size();
  struct LF {
    double ta, key;
    int k;
    double tb, ea, eb;  // eb < 0: the right end is within the margin
    int pa, pb, depth;
  };
  auto after = [](const LF& x, const LF& y) {
    if (x.ta != y.ta) return x.ta > y.ta;
    if (x.key != y.key) return x.key > y.key;
    return x.k > y.k;
  };
  std::vector<PointPtr> points = {new_point(qa, st), new_point(qb, st)};
  std::unordered_map<double, int> at = {{0.0, 0}, {1.0, 1}};
  place(*points[0], st);
  place(*points[1], st);
  std::vector<double> ea(np), eb(np), dq((size_t)n), dq_abs((size_t)n), lam(np);
  for (int i = 0; i < n; ++i) {
    dq[(size_t)i] = qb[i] - qa[i];
    dq_abs[(size_t)i] = std::fabs(dq[(size_t)i]);
  }
  for (size_t k = 0; k < np; ++k) {
    ea[k] = dist_.eta((int)k, *points[0], c_.margin[k], c_.break_distance, c_.break_distance, st);
    if (ea[k] < 0.0) {
      out.has_free = false;
      out.has_collision = true;
      out.witness = Witness{0.0, points[0]->q, (int)k, c_.margin[k]};
      out.stats = st;
      totals_ += st;
      return out;
    }
  }
  double t_hit = kInf;
  std::vector<LF> heap;
  for (size_t k = 0; k < np; ++k) {
    lam[k] = w_.pair_lambda((int)k, dq_abs.data());
    eb[k] = dist_.eta((int)k, *points[1], c_.margin[k], c_.break_distance, c_.break_distance, st);
    if (eb[k] < 0.0) {
      if (!out.has_collision) out.witness = Witness{1.0, points[1]->q, (int)k, c_.margin[k]};
      out.has_collision = true;
      t_hit = 1.0;
      heap.push_back(LF{0.0, -kInf, (int)k, 1.0, ea[k], -1.0, 0, 1, 0});
      continue;
    }
    const double nc = deficit(lam[k], ea[k], eb[k], c_.strict2[k]);
    if (nc >= -kCoverSlack) heap.push_back(LF{0.0, -nc, (int)k, 1.0, ea[k], eb[k], 0, 1, 0});
  }
  std::make_heap(heap.begin(), heap.end(), after);
  double t_free = 1.0;
  bool done = false;
  std::vector<double> q((size_t)n);
  while (!heap.empty()) {
    poll_signals();
    const LF e = heap.front();
    if (e.ta >= t_hit) {
      std::pop_heap(heap.begin(), heap.end(), after);
      heap.pop_back();
      continue;
    }
    if (t_hit - e.ta <= tol) {
      t_free = e.ta;  // everything left of ta is covered; a witness lies within tol
      done = true;
      break;
    }
    if (e.depth >= kMaxDepth) throw CertificationFailure("no usable distance bound: bisection reached its depth limit");
    const double tm = 0.5 * (e.ta + e.tb);
    int im;
    auto it = at.find(tm);
    if (it == at.end()) {
      for (int i = 0; i < n; ++i) q[(size_t)i] = qa[i] + tm * dq[(size_t)i];
      points.push_back(new_point(q.data(), st));
      im = (int)points.size() - 1;
      at[tm] = im;
    } else {
      im = it->second;
    }
    Point& pm = *points[(size_t)im];
    place(pm, st);
    const size_t K = (size_t)e.k;
    const double half = 0.5 * (e.tb - e.ta) * lam[K];
    const double em = dist_.eta(e.k, pm, c_.margin[K], c_.break_distance, c_.break_distance, st);
    std::pop_heap(heap.begin(), heap.end(), after);
    heap.pop_back();
    const int depth = e.depth + 1;
    st.max_depth = std::max<int64_t>(st.max_depth, depth);
    if (em < 0.0) {
      if (tm < t_hit) {
        t_hit = tm;
        out.has_collision = true;
        out.witness = Witness{tm, pm.q, e.k, c_.margin[K]};
      }
      heap.push_back(LF{e.ta, -kInf, e.k, tm, e.ea, -1.0, e.pa, im, depth});
      std::push_heap(heap.begin(), heap.end(), after);
      continue;
    }
    double nc = e.eb < 0.0 ? kInf : 0.0;
    const double left = deficit(half, e.ea, em, c_.strict2[K]);
    if (left >= -kCoverSlack) {
      heap.push_back(LF{e.ta, -left, e.k, tm, e.ea, em, e.pa, im, depth});
      std::push_heap(heap.begin(), heap.end(), after);
    }
    if (tm < t_hit) {
      nc = e.eb < 0.0 ? kInf : deficit(half, em, e.eb, c_.strict2[K]);
      if (nc >= -kCoverSlack) {
        heap.push_back(LF{tm, -nc, e.k, e.tb, em, e.eb, im, e.pb, depth});
        std::push_heap(heap.begin(), heap.end(), after);
      }
    }
  }
  // The entry ending at a witness is never covered, so with a witness the loop ends at the
  // tolerance test; 0 is the safe answer should that ever not hold.
  if (!done) t_free = out.has_collision ? 0.0 : 1.0;
  out.has_free = true;
  out.t_free = t_free;
  out.stats = st;
  totals_ += st;
  return out;
}

// ---------------------------------------------------------------------- tests and tools
std::vector<double> Engine::eta_all(const double* q, double need) {
  Stats st;
  PointPtr p = new_point(q, st);
  place(*p, st);
  std::vector<double> out(w_.pairs.size());
  for (size_t k = 0; k < out.size(); ++k) {
    const double e = dist_.eta((int)k, *p, c_.margin[k], need, c_.break_distance, st);
    out[k] = e < 0.0 ? std::numeric_limits<double>::quiet_NaN() : e;
  }
  totals_ += st;
  return out;
}

std::vector<double> Engine::placements(const double* q) {
  Stats st;
  PointPtr p = new_point(q, st);
  place(*p, st);
  std::vector<double> out(12 * w_.bodies.size());
  for (size_t g = 0; g < w_.bodies.size(); ++g) {
    const Body& b = w_.bodies[g];
    const Transform3s& T = b.slot < 0 ? w_.static_tf[g] : p->tf[(size_t)b.slot];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out[12 * g + (size_t)(3 * r + c)] = T.getRotation()(r, c);
    for (int r = 0; r < 3; ++r) out[12 * g + 9 + (size_t)r] = T.getTranslation()[r];
  }
  return out;
}

void Engine::clear_cache() {
  segments_.clear();
  vertices_.clear();
}

// ---------------------------------------------------------------------- batches on threads
namespace {
// Runs job(engine, i) for i in [0, n) on min(threads, n) threads (this one included), each with
// its own Engine (the thread contract: mutable data per thread, the World shared read-only). The
// first exception stops the others at their next item and is rethrown here.
template <class Job>
void run_batch(const std::shared_ptr<const World>& world, const std::shared_ptr<const Config>& config, int n,
               int threads, Job job) {
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_lock;
  auto work = [&]() {
    try {
      Engine engine(world, config);
      for (int i = next++; i < n; i = next++) job(engine, i);
    } catch (...) {
      std::lock_guard<std::mutex> g(error_lock);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  const int k = std::max(1, std::min(threads, n));
  std::vector<std::thread> pool;
  for (int t = 1; t < k; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}
}  // namespace

std::vector<SegmentOutcome> check_many(std::shared_ptr<const World> world, std::shared_ptr<const Config> config,
                                       const std::vector<double>& qs, int n, int threads) {
  std::vector<SegmentOutcome> out((size_t)n);
  const size_t nq = (size_t)world->nq;
  run_batch(world, config, n, threads, [&](Engine& e, int i) {
    out[(size_t)i] = e.check_segment(qs.data() + 2 * (size_t)i * nq, qs.data() + (2 * (size_t)i + 1) * nq);
  });
  return out;
}

std::vector<PathOutcome> check_paths(std::shared_ptr<const World> world, std::shared_ptr<const Config> config,
                                     const std::vector<double>& qs, const std::vector<int64_t>& offsets, int threads) {
  const int n = (int)offsets.size() - 1;
  std::vector<PathOutcome> out((size_t)std::max(n, 0));
  const size_t nq = (size_t)world->nq;
  run_batch(world, config, n, threads, [&](Engine& e, int i) {
    out[(size_t)i] = e.check_path(qs.data() + (size_t)offsets[(size_t)i] * nq,
                                  (int)(offsets[(size_t)i + 1] - offsets[(size_t)i]));
  });
  return out;
}

}  // namespace oe
