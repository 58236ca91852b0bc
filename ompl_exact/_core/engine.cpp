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

struct Vertex {
  PointPtr point;
  std::vector<double> eta;   // per pair: coal η at the vertex (NaN: not computed yet; −1: within)
  std::vector<double> upto;  // per pair: the η that query was asked to prove (it is exact below)
};

struct Segment {
  std::vector<double> qa, qb, dq, dq_abs, lam;  // lam: per pair global λ on the whole segment [m]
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

// Sweep: the bodies' world boxes at p (capsule ends ± radius for moving bodies, the hull's box
// for static ones), each grown by half the largest margin, sorted along x; pairs of boxes that
// overlap on all three axes are the candidates. Any other pair is separated along some axis by
// more than the largest margin, so farther apart than its own margin: free at p. Worth it from a
// few dozen pairs on (car-body: 1,125 pairs, lattice-9: 16,299).
constexpr size_t kSweepMinPairs = 64;

void Engine::candidates(Point& p, std::vector<int>& out) {
  out.clear();
  const size_t nb = w_.bodies.size();
  lo_.resize(nb);
  hi_.resize(nb);
  const double pad = 0.5 * max_margin_ + kRoundingSlack;
  for (size_t i = 0; i < nb; ++i) {
    const Body& b = w_.bodies[i];
    if (b.slot < 0) {
      lo_[i] = w_.box_lo[i] - Vec3s::Constant(pad);
      hi_[i] = w_.box_hi[i] + Vec3s::Constant(pad);
    } else {
      const Vec3s& a = p.cap[2 * (size_t)b.slot];
      const Vec3s& c = p.cap[2 * (size_t)b.slot + 1];
      const Vec3s r = Vec3s::Constant(b.capsule.radius + pad);
      lo_[i] = a.cwiseMin(c) - r;
      hi_[i] = a.cwiseMax(c) + r;
    }
  }
  sweep_.resize(nb);
  for (size_t i = 0; i < nb; ++i) sweep_[i] = {lo_[i][0], (int)i};
  std::sort(sweep_.begin(), sweep_.end());
  for (size_t x = 0; x < nb; ++x) {
    const int i = sweep_[x].second;
    for (size_t y = x + 1; y < nb && sweep_[y].first <= hi_[(size_t)i][0]; ++y) {
      const int j = sweep_[y].second;
      if (lo_[(size_t)j][1] > hi_[(size_t)i][1] || lo_[(size_t)i][1] > hi_[(size_t)j][1] ||
          lo_[(size_t)j][2] > hi_[(size_t)i][2] || lo_[(size_t)i][2] > hi_[(size_t)j][2])
        continue;
      auto it = w_.pair_of.find(((uint64_t)std::min(i, j) << 32) | (uint64_t)std::max(i, j));
      if (it != w_.pair_of.end()) out.push_back(it->second);
    }
  }
  std::sort(out.begin(), out.end());
}

// First pair within its margin at p (the cheapest deciding query per pair), or -1.
int Engine::probe(Point& p, Stats& st) {
  place(p, st);
  st.probes += 1;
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
  v->eta.assign(w_.pairs.size(), std::numeric_limits<double>::quiet_NaN());
  v->upto.assign(w_.pairs.size(), 0.0);
  vertices_.put(kq, v, 2 * c_.cache_size);  // filled lazily; a NaN entry is "not computed"
  return v;
}

// coal η of pair k at a vertex (cached on it), or -1 when within the margin.
// coal η of pair k at a vertex, or -1 when within the margin; refined up to `need` [m] (the most
// any entry of the segment can ask of it), kept on the vertex for other segments.
double Engine::endpoint_eta(Vertex& v, int k, double need, Stats& st, bool& within) {
  double& e = v.eta[(size_t)k];
  double& upto = v.upto[(size_t)k];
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
                               Stats& st) {
  auto s = std::make_shared<Segment>();
  const int n = w_.nq;
  s->qa.assign(qa, qa + n);
  s->qb.assign(qb, qb + n);
  s->dq.resize((size_t)n);
  std::vector<double> dq_abs((size_t)n);
  for (int i = 0; i < n; ++i) {
    s->dq[(size_t)i] = qb[i] - qa[i];
    dq_abs[(size_t)i] = std::fabs(s->dq[(size_t)i]);
  }
  s->dq_abs = dq_abs;
  s->va = va;
  s->vb = vb;
  s->points = {va->point, vb->point};
  s->at[0.0] = 0;
  s->at[1.0] = 1;
  const size_t np = w_.pairs.size();
  s->lam.resize(np);
  place(*va->point, st);
  place(*vb->point, st);
  std::vector<Entry> heap;
  double clearance = kInf;
  for (size_t k = 0; k < np; ++k) {
    Lam L{w_.pair_lambda((int)k, dq_abs.data()), -1.0, 1.0};
    s->lam[k] = L.lam;
    if (c_.segment_lambda && L.lam > 0.0) {  // both ends are points of the segment
      L = least(L, Lam{local_lambda(w_, (int)k, *va->point, 1.0, dq_abs.data()), 0.0, 1.0});
      L = least(L, Lam{local_lambda(w_, (int)k, *vb->point, 1.0, dq_abs.data()), 1.0, 1.0});
    }
    const double lam = L.lam;
    const double s2 = c_.strict2[k];
    // Capsules at both ends may settle the pair (and prove both ends beyond the margin).
    const double ca = dist_.capsule_bound((int)k, *va->point), cb = dist_.capsule_bound((int)k, *vb->point);
    if (ca > c_.margin[k] && cb > c_.margin[k] && deficit(lam, ca, cb, s2) < -kCoverSlack) {
      st.capsule_bounds += 2;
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
    double eb = endpoint_eta(*vb, (int)k, need, st, within);
    if (within) {
      s->status = 0;
      s->witness = Witness{1.0, s->qb, (int)k, c_.margin[k]};
      return s;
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
PathOutcome Engine::collision(int i, const Segment& s, bool flip, std::vector<int8_t>& status,
                              const std::vector<SegmentPtr>& segs, int reused, Stats& st) {
  PathOutcome out;
  for (size_t j = 0; j < segs.size(); ++j) {  // proven parts of the path, and every copy of this one
    if (segs[j] && segs[j]->status == 1) status[j] = 1;
    else if (segs[j].get() == &s) status[j] = 0;
  }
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
          const int k = probe(*p, st);
          if (k >= 0) {
            auto dead = std::make_shared<Segment>();
            dead->status = 0;
            dead->witness = Witness{flipped[(size_t)i] ? 1.0 - t : t, p->q, k, c_.margin[(size_t)k]};
            segments_.put(keys[(size_t)i], dead, c_.cache_size);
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
    VertexPtr va = vertex(a, st), vb = vertex(b, st);
    SegmentPtr seg = new_segment(a, b, va, vb, st);
    for (auto& tp : probed[(size_t)i]) {
      const double t = flip ? 1.0 - tp.first : tp.first;
      if (seg->at.count(t)) continue;
      seg->points.push_back(tp.second);
      seg->at[t] = (int)seg->points.size() - 1;
    }
    segments_.put(keys[(size_t)i], seg, c_.cache_size);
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
std::vector<SegmentOutcome> check_many(std::shared_ptr<const World> world, std::shared_ptr<const Config> config,
                                       const std::vector<double>& qs, int n, int threads) {
  std::vector<SegmentOutcome> out((size_t)n);
  const int nq = world->nq;
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_lock;
  auto work = [&]() {
    try {
      Engine engine(world, config);  // each thread its own mutable data
      for (int i = next++; i < n; i = next++)
        out[(size_t)i] = engine.check_segment(qs.data() + (size_t)(2 * i) * nq, qs.data() + (size_t)(2 * i + 1) * nq);
    } catch (...) {
      std::lock_guard<std::mutex> g(error_lock);
      if (!error) error = std::current_exception();
      next = n;  // the others stop at their next segment
    }
  };
  const int k = std::max(1, std::min(threads, n));
  std::vector<std::thread> pool;
  for (int t = 1; t < k; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

}  // namespace oe
