// Private to the engine's translation units: the LRU cache's methods, and the states the engine
// keeps (queue entries, vertices, segments).
#pragma once

#include <cmath>
#include <limits>
#include <unordered_map>

#include "core.hpp"

namespace oe {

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

// The smallest of a few λ bounds, with its derivation (Cover).
struct Lam {
  double lam, ref_t, ref_len;
};
inline Lam least(const Lam& a, const Lam& b) { return b.lam < a.lam ? b : a; }

}  // namespace oe
