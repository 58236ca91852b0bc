// Paths (two levels of queues over a path's segments, paper §3.4; caches shared across calls),
// single segments, last_free, tools for tests, and batches on threads.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

#include "states.hpp"

namespace oe {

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

// The budget ran out between two units of work (check_path), so every state is as a step left
// it: none busy, undecided queues complete (and cached: the next call resumes them). Reports the
// proven part of the path: segments proven free, the first one not proven, and its covered
// prefix. In a segment's queue the open entries of each pair are the parts of [0, 1] not yet
// covered for that pair; every t below the smallest open `ta` is covered for every pair (the
// pairs settled at set-up are covered on all of [0, 1]), so [0, min ta] is proven free — in
// canonical orientation. For a segment the path runs the other way the proven part next to the
// path's earlier vertex is [max tb, 1] canonical, 1 − max tb in path orientation.
PathOutcome Engine::inconclusive(const std::vector<SegmentPtr>& segs, const std::vector<int>& alias,
                                 const std::vector<bool>& flipped, std::vector<int8_t>& status, int reused,
                                 Stats& st) {
  PathOutcome out;
  const auto state = [&](size_t j) -> const Segment* {  // aliases may not be resolved yet
    return segs[j] ? segs[j].get() : segs[(size_t)alias[j]].get();
  };
  int first = -1;
  for (size_t j = 0; j < segs.size(); ++j) {
    const Segment* s = state(j);
    if (s != nullptr && s->status == 1) status[j] = 1;
    else if (first < 0) first = (int)j;
  }
  double t_free = 0.0;
  // (first >= 0 always: the budget is only looked at while some segment is undecided.)
  const Segment* s = first < 0 ? nullptr : state((size_t)first);
  if (s != nullptr && s->status == -1 && !s->heap.empty()) {
    double lo = 1.0, hi = 0.0;
    for (const Entry& e : s->heap) {
      lo = std::min(lo, e.ta);
      hi = std::max(hi, e.tb);
    }
    t_free = flipped[(size_t)first] ? 1.0 - hi : lo;
  }
  release_decided(segs);
  out.inconclusive = true;
  out.segment = first;
  out.t_free = t_free;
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
  // Work budget (Config::max_pair_queries, max_seconds). It is looked at before each unit of
  // work — a probe task (one probe level of one segment), a new segment's set-up (new_segment:
  // its endpoint bounds), a bisection step — never inside one, so every state stays as a unit
  // leaves it (complete, not busy) and the next call resumes from the cache. The first unit of
  // a call always runs: each call gets further, so repeated calls on the same path end (while
  // the states stay cached). Overshoot: a call does at most max_pair_queries − 1 + U pair
  // queries, U the largest unit it ran; with P pairs (coal_eta retries once: <= 2 per query),
  // a step <= 2, a probe task at level l (2^(l−1) points) <= 2·P·2^(l−1), a set-up <= 4·P (P
  // pairs at two endpoints); in time, one such unit.
  using Clock = std::chrono::steady_clock;
  const bool budgeted = c_.max_pair_queries > 0 || c_.max_seconds > 0.0;
  const Clock::time_point t0 = c_.max_seconds > 0.0 ? Clock::now() : Clock::time_point{};
  int64_t units = 0;
  const auto spent = [&]() {
    if (!budgeted || units++ == 0) return false;
    if (c_.max_pair_queries > 0 && st.pair_queries >= c_.max_pair_queries) return true;
    return c_.max_seconds > 0.0 && std::chrono::duration<double>(Clock::now() - t0).count() >= c_.max_seconds;
  };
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
  // path is found before any bound. Levels an earlier check found free are skipped
  // (probed_levels_): A-SBL tests the same tree edges in path after path, and a test that ends at
  // one edge's probe collision used to forget the others' probes (A-SBL's cage-gun path tests,
  // seed 0: 1,641 probes, 695 with this).
  // (Longest sub-segment first over the whole path, as a discrete checker's shared queue, was
  // tried: half the probes, but the collisions it finds first are on long bridges rather than on
  // tree edges, and A-SBL on cage-gun grew 1.7× the milestones.) Probe points (path orientation)
  // are kept for the bisection.
  std::vector<std::unordered_map<double, PointPtr>> probed((size_t)n_seg);
  std::vector<int> done((size_t)n_seg, 0);  // probe levels found free, this check or an earlier one
  // Keeps the probe levels done on new segments that have no state yet (a check that ends early).
  const auto keep_probed = [&](int except) {
    for (int j : fresh)
      if (j != except && !segs[(size_t)j] && done[(size_t)j] > 0)
        probed_levels_.put(keys[(size_t)j], done[(size_t)j], segment_capacity_);
  };
  {
    std::vector<double> length((size_t)n_seg, 0.0);
    std::vector<int> levels((size_t)n_seg, 0);
    int max_levels = 0;
    for (int i : fresh) {
      length[(size_t)i] = norm_diff(qs + (size_t)i * n, qs + (size_t)(i + 1) * n, n);
      levels[(size_t)i] = probe_levels(c_, length[(size_t)i]);
      max_levels = std::max(max_levels, levels[(size_t)i]);
    }
    struct Task {
      double span;  // c-space length of the sub-segments this level halves
      int level, seg;
    };
    std::vector<Task> tasks;
    for (int i : fresh) {
      if (int* d = probed_levels_.get(keys[(size_t)i])) done[(size_t)i] = std::min(*d, levels[(size_t)i]);
      for (int level = done[(size_t)i]; level < levels[(size_t)i]; ++level)
        tasks.push_back(Task{std::ldexp(length[(size_t)i], -level), level, i});
    }
    // Level, then length, then path order: a fixed order, so the same witness.
    std::sort(tasks.begin(), tasks.end(), [](const Task& x, const Task& y) {
      if (x.level != y.level) return x.level < y.level;
      return x.span != y.span ? x.span > y.span : x.seg < y.seg;
    });
    const auto level_ts = probe_levels_ts(max_levels);
    std::vector<double> q((size_t)n);
    for (const Task& task : tasks) {
      if (spent()) {  // tasks run whole levels: every segment's count is exact
        keep_probed(-1);
        return inconclusive(segs, alias, flipped, status, reused, st);
      }
      const int level = task.level, i = task.seg;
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
          probed_levels_.erase(keys[(size_t)i]);
          keep_probed(i);  // tasks run whole levels: every other segment's count is exact
          return collision(i, *dead, flipped[(size_t)i], status, segs, reused, st);
        }
      }
      done[(size_t)i] = level + 1;
    }
  }
  // New segments: vertex bounds and queues, stored in canonical orientation once complete.
  for (int i : fresh) {
    if (spent()) {  // the segments set up so far are cached, the others keep their probe levels
      keep_probed(-1);
      return inconclusive(segs, alias, flipped, status, reused, st);
    }
    const bool flip = flipped[(size_t)i];
    const double* a = qs + (size_t)(flip ? i + 1 : i) * n;
    const double* b = qs + (size_t)(flip ? i : i + 1) * n;
    SegmentPtr seg = new_segment(a, b, va_of[(size_t)i], vb_of[(size_t)i], broad[(size_t)i], st);
    probed_levels_.erase(keys[(size_t)i]);  // the segment's own state is cached from here on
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
    if (spent()) return inconclusive(segs, alias, flipped, status, reused, st);  // between steps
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
  out.inconclusive = p.inconclusive;
  out.t_free = p.t_free;
  out.witness = p.witness;
  out.clearance = p.clearance;
  out.stats = p.stats;
  return out;
}

// ---------------------------------------------------------------------- last_free
// Entries processed left to right (smallest ta first): when the leftmost open entry starts at ta,
// [0, ta] is covered for every pair. Stops once a witness lies within `tol` of that point.
// The covered entries are kept (LastFreeOutcome::covers): a certificate's witness carries those
// of [0, t_free] so that a verifier can replay the free prefix (ompl_exact/verify.py).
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
    else out.covers.push_back(Cover{(int)k, 0.0, 1.0, lam[k], -1.0, 1.0, ea[k], eb[k]});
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
    } else {
      out.covers.push_back(Cover{e.k, e.ta, tm, half, -1.0, 1.0, e.ea, em});
    }
    if (tm < t_hit) {
      nc = e.eb < 0.0 ? kInf : deficit(half, em, e.eb, c_.strict2[K]);
      if (nc >= -kCoverSlack) {
        heap.push_back(LF{tm, -nc, e.k, e.tb, em, e.eb, im, e.pb, depth});
        std::push_heap(heap.begin(), heap.end(), after);
      } else {
        out.covers.push_back(Cover{e.k, tm, e.tb, half, -1.0, 1.0, em, e.eb});
      }
    }
  }
  // The entry ending at a witness is never covered, so with a witness the loop ends at the
  // tolerance test; 0 is the safe answer should that ever not hold.
  if (!done) t_free = out.has_collision ? 0.0 : 1.0;
  if (out.has_collision)  // entries right of t_free prove nothing the outcome claims
    out.covers.erase(std::remove_if(out.covers.begin(), out.covers.end(), [t_free](const Cover& c) { return c.ta >= t_free; }),
                     out.covers.end());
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
  probed_levels_.clear();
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
