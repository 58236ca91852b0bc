// ompl-exact compiled backend: the exact segment / path checker of ompl_exact.checker and
// ompl_exact.path (Schwarzer, Saha & Latombe, "Exact Collision Checking of Robot Paths", §3),
// in C++ on top of coal, behind a plain C ABI for ctypes (see ompl_exact/native.py).
//
// This file mirrors the Python reference line by line; the Python sources are the
// specification (ompl_exact/_kernel.py, checker.py, path.py). In particular:
//   * η = lb + m − tol·(1 + |lb + m|) from coal's collision traversal, None (here: a flag)
//     when coal reports a collision (distance below the margin); NaN or >= 1e12 is an error;
//   * forward kinematics composes placements exactly as Pinocchio does (same Eigen
//     expressions: joint placement · joint transform, oMi = oMi[parent] · liMi,
//     oMg = oMi · geometry placement), so transforms agree with Pinocchio to the last bit
//     when Eigen and the compiler round the same way;
//   * queues are ordered by the same keys as the Python tuples (strict total orders), so
//     the sequence of processed entries is the same as with heapq;
//   * the path checker keeps the same two LRU caches (segment states, vertex bounds).
//
// Counters: pair_queries (coal collide calls for η), fk_evaluations (configurations whose
// kinematics were computed: once per point, all moving bodies at once), points (points
// created, as PythonKernel.point), probes (static all-pair tests).
//
// Build: see ompl_exact/native.py (g++ -O2 -std=c++17 -shared -fPIC -ffp-contract=off).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <list>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "coal/BVH/BVH_model.h"
#include "coal/collision.h"
#include "coal/collision_data.h"
#include "coal/shape/geometric_shapes.h"

#define OE_API extern "C" __attribute__((visibility("default")))

namespace oe {

using coal::CoalScalar;
using coal::Matrix3s;
using coal::Transform3s;
using coal::Vec3s;

static const double kInf = std::numeric_limits<double>::infinity();

enum JointType : int32_t { RX = 0, RY = 1, RZ = 2, RU = 3, PX = 4, PY = 5, PZ = 6, PU = 7 };
enum ShapeKind : int32_t { BOX = 0, SPHERE = 1, CYLINDER = 2, CAPSULE = 3, CONE = 4, ELLIPSOID = 5 };

// Number of request slots passed from Python (see native.py, _REQUEST_FIELDS).
static const int kRequestSlots = 22;

struct SE3 {
  Matrix3s R;
  Vec3s t;
};

// Pinocchio's SE3::act_impl(SE3): (R1 R2, t1 + R1 t2).
static inline void se3_mul(const SE3& a, const SE3& b, SE3& out) {
  out.R = a.R * b.R;
  out.t = a.t + a.R * b.t;
}

struct Joint {
  int parent = 0;
  int type = RX;
  Vec3s axis = Vec3s::Zero();
  SE3 placement;
  int idx_q = 0;
};

struct Geom {
  int joint = 0;
  SE3 placement;
  std::shared_ptr<coal::CollisionGeometry> geometry;
  int slot = -1;  // index in Point::tf for moving geometries, -1 for static ones
};

// A configuration on a segment with the transforms of all moving bodies (filled by FK on
// first use).
struct Point {
  std::vector<double> q;
  bool fk = false;
  std::vector<Transform3s> tf;
};
using PointPtr = std::shared_ptr<Point>;

struct Pair {
  int a = 0, b = 0;
  double margin = 0, tol = 0, s2 = 0;
  double break_cap = 0;          // the configured break distance (η requests)
  coal::CollisionRequest req;    // η queries
  coal::CollisionRequest preq;   // static probes
  std::unique_ptr<coal::ComputeCollision> functor, probe_functor;
  coal::CollisionResult res;
};

// Queue entry of a segment (checker._Segment): key = −nc; order (key, pair, ta).
struct Entry {
  double key;
  int k;
  double ta, tb, ea, eb;
  Point* pa;
  Point* pb;
  int depth;
};
struct EntryAfter {  // "a comes after b" for std::push_heap (min-heap on (key, k, ta))
  bool operator()(const Entry& a, const Entry& b) const {
    if (a.key != b.key) return a.key > b.key;
    if (a.k != b.k) return a.k > b.k;
    return a.ta > b.ta;
  }
};

// Queue entry of last_free: order (ta, key, pair); eb_none = e_b is None.
struct LFEntry {
  double ta, key;
  int k;
  double tb, ea, eb;
  bool eb_none;
  Point* pa;
  Point* pb;
  int depth;
};
struct LFEntryAfter {
  bool operator()(const LFEntry& a, const LFEntry& b) const {
    if (a.ta != b.ta) return a.ta > b.ta;
    if (a.key != b.key) return a.key > b.key;
    return a.k > b.k;
  }
};

struct Witness {
  double t = 0;
  std::vector<double> q;
  int k = -1;
  double margin = 0;
};

// Bisection state of one segment (checker._Segment).
struct Segment {
  std::vector<double> qa, qb, dq, lam;
  std::vector<Entry> heap;
  std::unordered_map<double, PointPtr> points;
  PointPtr pa, pb;
  int status = -1;  // 1 free, 0 collision, -1 undecided
  Witness witness;
  double clearance = kInf;
  int max_depth = 0;
  bool started = false;

  double top() const { return heap.empty() ? -kInf : -heap.front().key; }
};
using SegmentPtr = std::shared_ptr<Segment>;

struct Vertex {
  PointPtr point;
  std::vector<double> etas;
  int hit = -1;
};
using VertexPtr = std::shared_ptr<Vertex>;

// OrderedDict-like LRU map keyed by byte strings.
template <class V>
class LRU {
 public:
  V* get(const std::string& key) {  // with move_to_end
    auto it = index_.find(key);
    if (it == index_.end()) return nullptr;
    items_.splice(items_.end(), items_, it->second);
    return &it->second->second;
  }
  // d[key] = value: replaces in place (keeps the position) or appends.
  void set(const std::string& key, V value) {
    auto it = index_.find(key);
    if (it != index_.end()) {
      it->second->second = std::move(value);
      return;
    }
    items_.emplace_back(key, std::move(value));
    index_.emplace(key, std::prev(items_.end()));
  }
  void trim(size_t max_size) {
    while (items_.size() > max_size) {
      index_.erase(items_.front().first);
      items_.pop_front();
    }
  }
  void clear() {
    items_.clear();
    index_.clear();
  }
  size_t size() const { return items_.size(); }

 private:
  std::list<std::pair<std::string, V>> items_;
  std::unordered_map<std::string, typename std::list<std::pair<std::string, V>>::iterator> index_;
};

struct Counters {
  int64_t pair_queries = 0, fk_evaluations = 0, points = 0, probes = 0;
};

}  // namespace oe

// Result record shared by all checks (mirrored by ctypes in native.py).
struct oe_result {
  int32_t free_;          // 1 free, 0 collision
  int32_t pair;           // colliding pair or -1
  int32_t segment;        // check_path: colliding segment or -1
  int32_t reused;         // check_path: segments taken from the cache
  double t;               // witness parameter (NaN when none)
  double distance_bound;  // margin of the colliding pair (NaN when none)
  double clearance_bound; // free check_segment: clearance bound (NaN otherwise)
  double t_free;          // last_free: t_free (NaN = None)
  int64_t pair_queries, fk_evaluations, points, max_depth, probes;
  int32_t has_q;          // 1 when q_out holds the witness
  int32_t pad;
};

namespace oe {

class Engine {
 public:
  Engine(int nq, int njoints, int ngeoms, int npairs)
      : nq_(nq), joints_(njoints), geoms_(ngeoms), pairs_(npairs), W_((size_t)npairs * nq, 0.0) {}

  // ------------------------------------------------------------------ construction
  void set_joint(int j, int parent, int type, const double* axis, const double* R, const double* t, int idx_q) {
    check_index(j, (int)joints_.size(), "joint");
    Joint& J = joints_[j];
    J.parent = parent;
    J.type = type;
    J.axis = Vec3s(axis[0], axis[1], axis[2]);
    set_se3(J.placement, R, t);
    J.idx_q = idx_q;
  }

  void set_geom_placement(int g, int joint, const double* R, const double* t) {
    check_index(g, (int)geoms_.size(), "geometry");
    geoms_[g].joint = joint;
    set_se3(geoms_[g].placement, R, t);
  }

  void set_mesh(int g, const double* V, int64_t nv, const int64_t* F, int64_t nt) {
    check_index(g, (int)geoms_.size(), "geometry");
    auto m = std::make_shared<coal::BVHModel<coal::OBBRSS>>();
    std::vector<Vec3s> verts((size_t)nv);
    for (int64_t i = 0; i < nv; ++i) verts[(size_t)i] = Vec3s(V[3 * i], V[3 * i + 1], V[3 * i + 2]);
    std::vector<coal::Triangle> tris((size_t)nt);
    for (int64_t i = 0; i < nt; ++i) {
      for (int c = 0; c < 3; ++c)
        if (F[3 * i + c] < 0 || F[3 * i + c] >= nv) throw std::invalid_argument("triangle index out of range");
      tris[(size_t)i] = coal::Triangle((coal::Triangle::index_type)F[3 * i], (coal::Triangle::index_type)F[3 * i + 1],
                                       (coal::Triangle::index_type)F[3 * i + 2]);
    }
    // Same construction as coal's mesh loader / ompl_exact.geometry.mesh: one sub-model.
    m->beginModel((unsigned)nt, (unsigned)nv);
    m->addSubModel(verts, tris);
    m->endModel();
    m->computeLocalAABB();
    geoms_[g].geometry = m;
  }

  void set_shape(int g, int kind, const double* p, double swept_radius) {
    check_index(g, (int)geoms_.size(), "geometry");
    std::shared_ptr<coal::ShapeBase> s;
    switch (kind) {
      case BOX: {
        auto b = std::make_shared<coal::Box>();
        b->halfSide = Vec3s(p[0], p[1], p[2]);
        s = b;
        break;
      }
      case SPHERE: {
        auto b = std::make_shared<coal::Sphere>();
        b->radius = p[0];
        s = b;
        break;
      }
      case CYLINDER: {
        auto b = std::make_shared<coal::Cylinder>();
        b->radius = p[0];
        b->halfLength = p[1];
        s = b;
        break;
      }
      case CAPSULE: {
        auto b = std::make_shared<coal::Capsule>();
        b->radius = p[0];
        b->halfLength = p[1];
        s = b;
        break;
      }
      case CONE: {
        auto b = std::make_shared<coal::Cone>();
        b->radius = p[0];
        b->halfLength = p[1];
        s = b;
        break;
      }
      case ELLIPSOID: {
        auto b = std::make_shared<coal::Ellipsoid>();
        b->radii = Vec3s(p[0], p[1], p[2]);
        s = b;
        break;
      }
      default:
        throw std::invalid_argument("unknown shape kind " + std::to_string(kind));
    }
    s->setSweptSphereRadius(swept_radius);
    s->computeLocalAABB();
    geoms_[g].geometry = s;
  }

  void set_pair(int k, int a, int b, double margin, double tol, double s2, const double* req, const double* preq) {
    check_index(k, (int)pairs_.size(), "pair");
    check_index(a, (int)geoms_.size(), "geometry");
    check_index(b, (int)geoms_.size(), "geometry");
    Pair& P = pairs_[k];
    P.a = a;
    P.b = b;
    P.margin = margin;
    P.tol = tol;
    P.s2 = s2;
    fill_request(P.req, req);
    P.break_cap = P.req.break_distance;
    fill_request(P.preq, preq);
  }

  void set_config(const double* W, const double* probe_ts, int n_probe, int64_t cache_size,
                  double probe_spacing) {
    std::copy(W, W + W_.size(), W_.begin());
    probe_ts_.assign(probe_ts, probe_ts + n_probe);
    cache_size_ = cache_size;
    probe_spacing_ = probe_spacing;
    // Probe levels for the path checker: 1, 2, 4, ... parameters per level.
    levels_.clear();
    size_t i = 0, n = 1;
    while (i < probe_ts_.size()) {
      size_t e = std::min(probe_ts_.size(), i + n);
      levels_.emplace_back(probe_ts_.begin() + i, probe_ts_.begin() + e);
      i += n;
      n *= 2;
    }
  }

  void finalize() {
    n_moving_ = 0;
    statics_.assign(geoms_.size(), Transform3s());
    for (size_t g = 0; g < geoms_.size(); ++g) {
      Geom& G = geoms_[g];
      if (!G.geometry) throw std::invalid_argument("geometry " + std::to_string(g) + " was not set");
      if (G.joint < 0 || G.joint >= (int)joints_.size()) throw std::invalid_argument("bad parent joint");
      if (G.joint == 0) {
        G.slot = -1;
        statics_[g] = Transform3s(G.placement.R, G.placement.t);
      } else {
        G.slot = n_moving_++;
      }
    }
    for (size_t j = 1; j < joints_.size(); ++j) {
      if (joints_[j].parent < 0 || joints_[j].parent >= (int)j) throw std::invalid_argument("bad joint parent");
      if (joints_[j].idx_q < 0 || joints_[j].idx_q >= nq_) throw std::invalid_argument("bad joint idx_q");
    }
    for (Pair& P : pairs_) {
      P.functor.reset(new coal::ComputeCollision(geoms_[P.a].geometry.get(), geoms_[P.b].geometry.get()));
      P.probe_functor.reset(new coal::ComputeCollision(geoms_[P.a].geometry.get(), geoms_[P.b].geometry.get()));
    }
    oMi_.assign(joints_.size(), SE3{Matrix3s::Identity(), Vec3s::Zero()});
  }

  int n_pairs() const { return (int)pairs_.size(); }
  int nq() const { return nq_; }
  const Counters& counters() const { return cnt_; }

  // ------------------------------------------------------------------ kernel
  PointPtr point(const double* q) {
    cnt_.points += 1;
    auto p = std::make_shared<Point>();
    p->q.assign(q, q + nq_);
    return p;
  }
  PointPtr point(std::vector<double>&& q) {
    cnt_.points += 1;
    auto p = std::make_shared<Point>();
    p->q = std::move(q);
    return p;
  }
  // qa + t·dq, elementwise as numpy.
  PointPtr point_on(const std::vector<double>& qa, const std::vector<double>& dq, double t) {
    std::vector<double> q((size_t)nq_);
    for (int i = 0; i < nq_; ++i) q[(size_t)i] = qa[(size_t)i] + t * dq[(size_t)i];
    return point(std::move(q));
  }

  void fk(Point& p) {
    const double* q = p.q.data();
    SE3 li;
    for (size_t j = 1; j < joints_.size(); ++j) {
      const Joint& J = joints_[j];
      joint_transform(J, q[J.idx_q], li);
      if (J.parent > 0)
        se3_mul(oMi_[(size_t)J.parent], li, oMi_[j]);
      else
        oMi_[j] = li;
    }
    p.tf.resize((size_t)n_moving_);
    SE3 g;
    for (const Geom& G : geoms_) {
      if (G.slot < 0) continue;
      se3_mul(oMi_[(size_t)G.joint], G.placement, g);
      p.tf[(size_t)G.slot] = Transform3s(g.R, g.t);
    }
    p.fk = true;
    cnt_.fk_evaluations += 1;
  }

  inline const Transform3s& tf(Point& p, int g) {
    const Geom& G = geoms_[(size_t)g];
    if (G.slot < 0) return statics_[(size_t)g];
    if (!p.fk) fk(p);
    return p.tf[(size_t)G.slot];
  }

  // η of pair k at p; false when within the margin (Python: None). brk < 0: the configured
  // break distance; otherwise this query's (adaptive, see Python _Segment.step).
  bool eta(int k, Point& p, double& out, double brk = -1.0) {
    // Test hook (oe_inject_fault): fail the n-th query from now, as a coal exception would.
    if (fault_countdown_ > 0 && --fault_countdown_ == 0) throw std::runtime_error("injected fault (test hook)");
    Pair& P = pairs_[(size_t)k];
    P.req.break_distance = brk < 0.0 ? P.break_cap : brk;
    const Transform3s& ta = tf(p, P.a);
    const Transform3s& tb = tf(p, P.b);
    P.res.clear();  // a stale contact would make the query return at once
    (*P.functor)(ta, tb, P.req, P.res);
    cnt_.pair_queries += 1;
    if (P.res.isCollision()) return false;
    const double d = P.res.distance_lower_bound + P.margin;
    if (!(d >= 0.0 && d < 1e12)) {  // no bound (NaN, unset, negative): refuse, never certify
      char buf[200];
      std::snprintf(buf, sizeof buf, "coal returned an unusable distance bound %.17g for pair %d",
                    (double)P.res.distance_lower_bound, k);
      throw std::runtime_error(buf);
    }
    // GJK's stopping rule uses the tol·(1 + d) slack up exactly; 1e-9 m for rounding
    // (ompl_exact.distance.ROUNDING_SLACK, which explains both).
    out = d - P.tol * (1.0 + d) - 1e-9;
    return true;
  }

  // First pair within its margin at p (probe requests), or -1.
  int probe(Point& p) {
    if (!p.fk) fk(p);
    cnt_.probes += 1;
    for (size_t k = 0; k < pairs_.size(); ++k) {
      Pair& P = pairs_[k];
      P.res.clear();
      (*P.probe_functor)(tf(p, P.a), tf(p, P.b), P.preq, P.res);
      if (P.res.isCollision()) return (int)k;
    }
    return -1;
  }

  // ------------------------------------------------------------------ tests
  void eta_all(const double* q, double* out) {
    PointPtr p = point(q);
    for (int k = 0; k < n_pairs(); ++k) {
      double e;
      out[k] = eta(k, *p, e) ? e : std::numeric_limits<double>::quiet_NaN();
    }
  }
  int probe_q(const double* q) {
    PointPtr p = point(q);
    return probe(*p);
  }
  void placements(const double* q, double* out) {  // (ngeoms, 12): R row-major, t
    PointPtr p = point(q);
    for (size_t g = 0; g < geoms_.size(); ++g) {
      const Transform3s& T = tf(*p, (int)g);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) out[12 * g + 3 * r + c] = T.getRotation()(r, c);
      for (int r = 0; r < 3; ++r) out[12 * g + 9 + r] = T.getTranslation()[r];
    }
  }

  // ------------------------------------------------------------------ segment checks
  // lam_in: λ of every pair (n_pairs) as the Python side computes it (numpy's W @ |Δq|, whose
  // BLAS rounding differs from a plain loop), or null to compute it here.
  void check_segment(const double* a_, const double* b_, const double* lam_in, int64_t n_probe, oe_result& r,
                     double* q_out) {
    const Counters start = cnt_;
    std::vector<double> a(a_, a_ + nq_), b(b_, b_ + nq_), dq = diff(a, b);
    std::unordered_map<double, PointPtr> probed;
    if (n_probe < 0 || n_probe > (int64_t)probe_ts_.size()) n_probe = (int64_t)probe_ts_.size();
    for (int64_t ip = 0; ip < n_probe; ++ip) {
      const double t = probe_ts_[(size_t)ip];
      PointPtr p = point_on(a, dq, t);
      probed[t] = p;
      int k = probe(*p);
      if (k >= 0) return collision(r, q_out, start, t, p->q, k, 0);
    }
    PointPtr pa = point(a_), pb = point(b_);
    std::vector<double> ea, eb;
    int hit = endpoint(*pa, ea);
    if (hit >= 0) return collision(r, q_out, start, 0.0, a, hit, 0);
    hit = endpoint(*pb, eb);
    if (hit >= 0) return collision(r, q_out, start, 1.0, b, hit, 0);
    Segment seg;
    init_segment(seg, std::move(a), std::move(b), pa, pb, probed, lam_in);
    start_segment(seg, ea, eb);
    int status = seg.status;
    while (status < 0) status = step(seg);
    if (status == 0) return collision(r, q_out, start, seg.witness.t, seg.witness.q, seg.witness.k, seg.max_depth);
    fill(r, start, seg.max_depth);
    r.free_ = 1;
    r.clearance_bound = seg.clearance;
  }

  void last_free(const double* a_, const double* b_, double tol, const double* lam_in, oe_result& r,
                 double* q_out) {
    const Counters start = cnt_;
    std::vector<double> a(a_, a_ + nq_), b(b_, b_ + nq_), dq = diff(a, b);
    PointPtr pa = point(a_);
    std::vector<double> ea;
    int hit = endpoint(*pa, ea);
    if (hit >= 0) {
      collision(r, q_out, start, 0.0, a, hit, 0);
      r.t_free = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    PointPtr pb = point(b_);
    const int n = n_pairs();
    std::vector<double> eb_all((size_t)n);
    std::vector<char> eb_ok((size_t)n);
    for (int k = 0; k < n; ++k) eb_ok[(size_t)k] = eta(k, *pb, eb_all[(size_t)k]);
    std::vector<double> lam = lam_in ? std::vector<double>(lam_in, lam_in + n) : pair_bounds(dq);
    std::unordered_map<double, PointPtr> points;
    points[0.0] = pa;
    points[1.0] = pb;
    bool has_witness = false;
    Witness w;
    double t_hit = kInf;
    std::vector<LFEntry> heap;
    for (int k = 0; k < n; ++k) {
      const size_t K = (size_t)k;
      if (!eb_ok[K]) {
        t_hit = 1.0;
        if (!has_witness) {
          has_witness = true;
          w.t = 1.0;
          w.q = b;
          w.k = k;
        }
        heap.push_back(LFEntry{0.0, -kInf, k, 1.0, ea[K], 0.0, true, pa.get(), pb.get(), 0});
        continue;
      }
      const double nc = lam[K] - (ea[K] + eb_all[K] - pairs_[K].s2);
      if (nc >= 0.0) heap.push_back(LFEntry{0.0, -nc, k, 1.0, ea[K], eb_all[K], false, pa.get(), pb.get(), 0});
    }
    LFEntryAfter after;
    std::make_heap(heap.begin(), heap.end(), after);
    int depth_max = 0;
    double t_free = 1.0;
    bool broke = false;
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), after);
      const LFEntry e = heap.back();
      heap.pop_back();
      if (e.ta >= t_hit) continue;
      if (t_hit - e.ta <= tol) {
        t_free = e.ta;  // everything left of ta is covered; a witness lies within tol
        broke = true;
        break;
      }
      const double tm = 0.5 * (e.ta + e.tb);
      Point* pm;
      auto it = points.find(tm);
      if (it == points.end()) {
        PointPtr np = point_on(a, dq, tm);
        pm = np.get();
        points.emplace(tm, std::move(np));
      } else {
        pm = it->second.get();
      }
      double em;
      const bool ok = eta(e.k, *pm, em);
      const int depth = e.depth + 1;
      depth_max = std::max(depth_max, depth);
      const size_t K = (size_t)e.k;
      const double half = 0.5 * (e.tb - e.ta) * lam[K];
      if (!ok) {
        if (tm < t_hit) {
          t_hit = tm;
          has_witness = true;
          w.t = tm;
          w.q = pm->q;
          w.k = e.k;
        }
        heap.push_back(LFEntry{e.ta, -kInf, e.k, tm, e.ea, 0.0, true, e.pa, pm, depth});
        std::push_heap(heap.begin(), heap.end(), after);
        continue;
      }
      const double s2 = pairs_[K].s2;
      double nc = half - (e.ea + em - s2);
      if (nc >= 0.0) {
        heap.push_back(LFEntry{e.ta, -nc, e.k, tm, e.ea, em, false, e.pa, pm, depth});
        std::push_heap(heap.begin(), heap.end(), after);
      }
      if (tm < t_hit) {
        nc = e.eb_none ? kInf : half - (em + e.eb - s2);
        if (nc >= 0.0) {
          heap.push_back(LFEntry{tm, -nc, e.k, e.tb, em, e.eb, e.eb_none, pm, e.pb, depth});
          std::push_heap(heap.begin(), heap.end(), after);
        }
      }
    }
    if (!broke) t_free = has_witness ? 0.0 : 1.0;
    fill(r, start, depth_max);
    r.t_free = t_free;
    if (has_witness) {
      r.free_ = 0;
      r.t = w.t;
      r.pair = w.k;
      r.distance_bound = pairs_[(size_t)w.k].margin;
      std::copy(w.q.begin(), w.q.end(), q_out);
      r.has_q = 1;
    } else {
      r.free_ = 1;
    }
  }

  // ------------------------------------------------------------------ path checks
  // lams (n_seg × n_pairs) and lengths (n_seg): λ and |Δq| of every segment as numpy computes
  // them (W @ |Δq|, np.linalg.norm), or null to compute them here.
  void check_path(const double* qs_, int64_t nverts, const double* lams, const double* lengths, oe_result& r,
                  int8_t* status_out, double* q_out) {
    if (nverts < 1) throw std::invalid_argument("a path needs at least one configuration");
    const Counters start = cnt_;
    std::vector<std::vector<double>> qs((size_t)nverts);
    for (int64_t i = 0; i < nverts; ++i) qs[(size_t)i].assign(qs_ + i * nq_, qs_ + (i + 1) * nq_);
    const int64_t n_seg = nverts - 1;
    std::vector<int8_t> status((size_t)std::max<int64_t>(n_seg, 0), -1);
    auto finish_status = [&]() { std::copy(status.begin(), status.end(), status_out); };
    if (n_seg == 0) {  // a single configuration: a static check
      VertexPtr v = vertex(qs[0]);
      fill(r, start, 0);
      if (v->hit < 0) {
        r.free_ = 1;
        return;
      }
      r.free_ = 0;
      r.pair = v->hit;
      r.distance_bound = pairs_[(size_t)v->hit].margin;
      std::copy(qs[0].begin(), qs[0].end(), q_out);
      r.has_q = 1;
      return;
    }
    std::vector<SegmentPtr> segs((size_t)n_seg);
    std::vector<char> flipped((size_t)n_seg, 0);
    int reused = 0;
    // Cached segments first: a known collision ends the check at once.
    for (int64_t i = 0; i < n_seg; ++i) {
      bool flip;
      std::string key = cache_key(qs[(size_t)i], qs[(size_t)i + 1], flip);
      SegmentPtr* found = seg_cache_.get(key);
      if (!found) continue;
      cache_hits_ += 1;
      reused += 1;
      segs[(size_t)i] = *found;
      flipped[(size_t)i] = flip;
      if ((*found)->status == 0) {
        path_collision(r, q_out, start, i, segs, flipped, status, reused);
        return finish_status();
      }
      if ((*found)->status == 1) status[(size_t)i] = 1;
    }
    std::vector<int64_t> fresh;
    for (int64_t i = 0; i < n_seg; ++i)
      if (!segs[(size_t)i]) fresh.push_back(i);

    // Probes on new segments: level by level, longest segments first.
    std::vector<std::vector<double>> dqs((size_t)n_seg);
    std::vector<std::unordered_map<double, PointPtr>> probed((size_t)n_seg);
    std::vector<std::pair<double, int64_t>> by_length;
    std::vector<int> seg_levels((size_t)n_seg, 0);
    for (int64_t i : fresh) {
      dqs[(size_t)i] = diff(qs[(size_t)i], qs[(size_t)i + 1]);
      double len;
      if (lengths) {
        len = lengths[i];
      } else {
        double s = 0.0;
        for (double x : dqs[(size_t)i]) s += x * x;
        len = std::sqrt(s);
      }
      by_length.emplace_back(-len, i);
      seg_levels[(size_t)i] = probe_levels(len);
    }
    std::stable_sort(by_length.begin(), by_length.end(),
                     [](const std::pair<double, int64_t>& x, const std::pair<double, int64_t>& y) {
                       return x.first < y.first;
                     });
    for (size_t lv = 0; lv < levels_.size(); ++lv) {
      const std::vector<double>& level = levels_[lv];
      for (const auto& li : by_length) {
        const int64_t i = li.second;
        if ((int)lv >= seg_levels[(size_t)i]) continue;
        for (double t : level) {
          PointPtr p = point_on(qs[(size_t)i], dqs[(size_t)i], t);
          probed[(size_t)i][t] = p;
          int k = probe(*p);
          if (k >= 0) {
            status[(size_t)i] = 0;
            remember_collision(qs[(size_t)i], qs[(size_t)i + 1], t, p->q, k);
            fill(r, start, 0);
            r.free_ = 0;
            r.segment = (int32_t)i;
            r.t = t;
            r.pair = k;
            r.distance_bound = pairs_[(size_t)k].margin;
            std::copy(p->q.begin(), p->q.end(), q_out);
            r.has_q = 1;
            r.reused = reused;
            return finish_status();
          }
        }
      }
    }

    // Distance bounds at the vertices of new segments, then their queues.
    std::unordered_map<int64_t, VertexPtr> verts;
    for (int64_t i : fresh) {
      for (int side = 0; side < 2; ++side) {
        const int64_t j = i + side;
        const double t = side ? 1.0 : 0.0;
        auto it = verts.find(j);
        if (it == verts.end()) it = verts.emplace(j, vertex(qs[(size_t)j])).first;
        const Vertex& v = *it->second;
        if (v.hit >= 0) {
          status[(size_t)i] = 0;
          fill(r, start, 0);
          r.free_ = 0;
          r.segment = (int32_t)i;
          r.t = t;
          r.pair = v.hit;
          r.distance_bound = pairs_[(size_t)v.hit].margin;
          std::copy(qs[(size_t)j].begin(), qs[(size_t)j].end(), q_out);
          r.has_q = 1;
          r.reused = reused;
          return finish_status();
        }
      }
      bool flip;
      segs[(size_t)i] = new_segment(qs[(size_t)i], qs[(size_t)i + 1], verts[i], verts[i + 1], probed[(size_t)i],
                                    lams ? lams + i * (int64_t)n_pairs() : nullptr, flip);
      flipped[(size_t)i] = flip;
      if (segs[(size_t)i]->status == 1) status[(size_t)i] = 1;
    }

    // The path queue: one entry per undecided segment, keyed by its first entry.
    typedef std::pair<double, int64_t> PE;
    auto pe_after = [](const PE& x, const PE& y) {
      if (x.first != y.first) return x.first > y.first;
      return x.second > y.second;
    };
    std::vector<PE> path_heap;
    for (int64_t i = 0; i < n_seg; ++i)
      if (segs[(size_t)i]->status < 0) path_heap.emplace_back(-segs[(size_t)i]->top(), i);
    std::make_heap(path_heap.begin(), path_heap.end(), pe_after);
    while (!path_heap.empty()) {
      std::pop_heap(path_heap.begin(), path_heap.end(), pe_after);
      const int64_t i = path_heap.back().second;
      path_heap.pop_back();
      Segment& seg = *segs[(size_t)i];
      // The same cached segment object can sit at two indices of one path (a segment and its
      // reverse): it may have been decided through the other index.
      int st = seg.status;
      if (st < 0) st = step(seg);
      if (st == 0) {
        path_collision(r, q_out, start, i, segs, flipped, status, reused);
        return finish_status();
      }
      if (st == 1)
        status[(size_t)i] = 1;
      else {
        path_heap.emplace_back(-seg.top(), i);
        std::push_heap(path_heap.begin(), path_heap.end(), pe_after);
      }
    }
    int depth = 0;
    for (const SegmentPtr& s : segs)
      if (s) depth = std::max(depth, s->max_depth);
    fill(r, start, depth);
    r.free_ = 1;
    r.reused = reused;
    finish_status();
  }

  void clear_cache() {
    seg_cache_.clear();
    vert_cache_.clear();
  }
  int64_t cache_hits() const { return cache_hits_; }
  int64_t cached_segments() const { return (int64_t)seg_cache_.size(); }
  int64_t cached_vertices() const { return (int64_t)vert_cache_.size(); }

 private:
  static void check_index(int i, int n, const char* what) {
    if (i < 0 || i >= n) throw std::out_of_range(std::string(what) + " index out of range");
  }
  static void set_se3(SE3& M, const double* R, const double* t) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M.R(r, c) = R[3 * r + c];
    M.t = Vec3s(t[0], t[1], t[2]);
  }
  // Request fields in the order of native._REQUEST_FIELDS; NaN keeps coal's default (a
  // field the Python bindings do not expose).
  static void fill_request(coal::CollisionRequest& q, const double* f) {
    auto set = [&](int i, auto& field) {
      if (!std::isnan(f[i])) field = static_cast<typename std::decay<decltype(field)>::type>(f[i]);
    };
    set(0, q.security_margin);
    set(1, q.break_distance);
    set(2, q.distance_upper_bound);
    set(3, q.gjk_tolerance);
    set(4, q.gjk_max_iterations);
    if (!std::isnan(f[5])) q.gjk_variant = (coal::GJKVariant)(int)f[5];
    if (!std::isnan(f[6])) q.gjk_convergence_criterion = (coal::GJKConvergenceCriterion)(int)f[6];
    if (!std::isnan(f[7])) q.gjk_convergence_criterion_type = (coal::GJKConvergenceCriterionType)(int)f[7];
    if (!std::isnan(f[8])) q.gjk_initial_guess = (coal::GJKInitialGuess)(int)f[8];
    set(9, q.epa_max_iterations);
    set(10, q.epa_tolerance);
    set(11, q.collision_distance_threshold);
    if (!std::isnan(f[12])) q.enable_contact = f[12] != 0.0;
    set(13, q.num_max_contacts);
    COAL_COMPILER_DIAGNOSTIC_PUSH
    COAL_COMPILER_DIAGNOSTIC_IGNORED_DEPRECECATED_DECLARATIONS
    if (!std::isnan(f[14])) q.enable_cached_gjk_guess = f[14] != 0.0;
    if (!std::isnan(f[15])) q.enable_distance_lower_bound = f[15] != 0.0;
    COAL_COMPILER_DIAGNOSTIC_POP
    if (!std::isnan(f[16])) q.enable_timings = f[16] != 0.0;
    if (!std::isnan(f[17])) q.cached_gjk_guess = Vec3s(f[17], f[18], f[19]);
    if (!std::isnan(f[20])) q.cached_support_func_guess = coal::support_func_guess_t((int)f[20], (int)f[21]);
  }

  // liMi = jointPlacement · M_joint(q), with Pinocchio's se3Action expressions.
  static void joint_transform(const Joint& J, double q, SE3& out) {
    const SE3& m = J.placement;
    switch (J.type) {
      case RX: {
        double s, c;
        ::sincos(q, &s, &c);
        out.R.col(0) = m.R.col(0);
        out.R.col(1).noalias() = c * m.R.col(1) + s * m.R.col(2);
        out.R.col(2).noalias() = out.R.col(0).cross(out.R.col(1));
        out.t = m.t;
        break;
      }
      case RY: {
        double s, c;
        ::sincos(q, &s, &c);
        out.R.col(2).noalias() = c * m.R.col(2) + s * m.R.col(0);
        out.R.col(1) = m.R.col(1);
        out.R.col(0).noalias() = out.R.col(1).cross(out.R.col(2));
        out.t = m.t;
        break;
      }
      case RZ: {
        double s, c;
        ::sincos(q, &s, &c);
        out.R.col(0).noalias() = c * m.R.col(0) + s * m.R.col(1);
        out.R.col(2) = m.R.col(2);
        out.R.col(1).noalias() = out.R.col(2).cross(out.R.col(0));
        out.t = m.t;
        break;
      }
      case RU: {  // pinocchio::toRotationMatrix(axis, q), then a general SE3 product
        double sa, ca;
        ::sincos(q, &sa, &ca);
        const Vec3s& axis = J.axis;
        SE3 M;
        Vec3s sin_axis = sa * axis;
        Vec3s cos1_axis = (1.0 - ca) * axis;
        double tmp;
        tmp = cos1_axis.x() * axis.y();
        M.R(0, 1) = tmp - sin_axis.z();
        M.R(1, 0) = tmp + sin_axis.z();
        tmp = cos1_axis.x() * axis.z();
        M.R(0, 2) = tmp + sin_axis.y();
        M.R(2, 0) = tmp - sin_axis.y();
        tmp = cos1_axis.y() * axis.z();
        M.R(1, 2) = tmp - sin_axis.x();
        M.R(2, 1) = tmp + sin_axis.x();
        M.R.diagonal() = (cos1_axis.cwiseProduct(axis)).array() + ca;
        M.t.setZero();
        se3_mul(m, M, out);
        break;
      }
      case PX:
      case PY:
      case PZ: {
        const int axis = J.type - PX;
        out.R = m.R;
        out.t = m.t;
        out.t.noalias() += m.R.col(axis) * q;
        break;
      }
      case PU: {  // TransformTranslation(axis · q).se3Action(m)
        Vec3s tr;
        tr.noalias() = J.axis * q;
        out.R = m.R;
        out.t = m.t;
        out.t.noalias() += m.R * tr;
        break;
      }
      default:
        throw std::logic_error("unknown joint type");
    }
  }

  std::vector<double> diff(const std::vector<double>& a, const std::vector<double>& b) const {
    std::vector<double> d((size_t)nq_);
    for (int i = 0; i < nq_; ++i) d[(size_t)i] = b[(size_t)i] - a[(size_t)i];
    return d;
  }
  // λ of every pair: W · |dq|.
  std::vector<double> pair_bounds(const std::vector<double>& dq) const {
    const size_t n = pairs_.size();
    std::vector<double> lam(n);
    std::vector<double> ad((size_t)nq_);
    for (int i = 0; i < nq_; ++i) ad[(size_t)i] = std::fabs(dq[(size_t)i]);
    for (size_t k = 0; k < n; ++k) {
      const double* w = &W_[k * (size_t)nq_];
      double s = 0.0;
      for (int i = 0; i < nq_; ++i) s += w[i] * ad[(size_t)i];
      lam[k] = s;
    }
    return lam;
  }

  void fill(oe_result& r, const Counters& start, int depth) const {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    r.free_ = 0;
    r.pair = -1;
    r.segment = -1;
    r.reused = 0;
    r.t = nan;
    r.distance_bound = nan;
    r.clearance_bound = nan;
    r.t_free = nan;
    r.pair_queries = cnt_.pair_queries - start.pair_queries;
    r.fk_evaluations = cnt_.fk_evaluations - start.fk_evaluations;
    r.points = cnt_.points - start.points;
    r.max_depth = depth;
    r.probes = cnt_.probes - start.probes;
    r.has_q = 0;
  }
  void collision(oe_result& r, double* q_out, const Counters& start, double t, const std::vector<double>& q, int k,
                 int depth) const {
    fill(r, start, depth);
    r.free_ = 0;
    r.t = t;
    r.pair = k;
    r.distance_bound = pairs_[(size_t)k].margin;
    std::copy(q.begin(), q.end(), q_out);
    r.has_q = 1;
  }

  // η of every pair at an endpoint; stops at the first pair within its margin.
  int endpoint(Point& p, std::vector<double>& out) {
    out.clear();
    for (int k = 0; k < n_pairs(); ++k) {
      double e;
      if (!eta(k, p, e)) return k;
      out.push_back(e);
    }
    return -1;
  }

  void init_segment(Segment& s, std::vector<double> qa, std::vector<double> qb, const PointPtr& pa, const PointPtr& pb,
                    const std::unordered_map<double, PointPtr>& probed, const double* lam_in) {
    s.dq = diff(qa, qb);
    s.qa = std::move(qa);
    s.qb = std::move(qb);
    s.lam = lam_in ? std::vector<double>(lam_in, lam_in + n_pairs()) : pair_bounds(s.dq);
    s.points = probed;
    s.points[0.0] = pa;
    s.points[1.0] = pb;
    s.pa = pa;
    s.pb = pb;
  }

  void start_segment(Segment& s, const std::vector<double>& ea, const std::vector<double>& eb) {
    double clearance = kInf;
    s.heap.clear();
    for (int k = 0; k < n_pairs(); ++k) {
      const size_t K = (size_t)k;
      const double nc = s.lam[K] - (ea[K] + eb[K] - pairs_[K].s2);
      if (nc < 0.0) {
        const double c = 0.5 * (ea[K] + eb[K] - s.lam[K]);
        if (c < clearance) clearance = c;
      } else {
        s.heap.push_back(Entry{-nc, k, 0.0, 1.0, ea[K], eb[K], s.pa.get(), s.pb.get(), 0});
      }
    }
    std::make_heap(s.heap.begin(), s.heap.end(), EntryAfter());
    s.clearance = clearance;
    s.started = true;
    if (s.heap.empty()) s.status = 1;
  }

  // One entry of a segment's queue; returns the new status.
  int step(Segment& s) {
    EntryAfter after;
    // Peek, compute the bound, and only then pop: if eta() throws, the entry is still queued
    // and a cached segment keeps every unchecked interval (soundness issue, failure atomicity).
    const Entry e = s.heap.front();
    const double tm = 0.5 * (e.ta + e.tb);
    Point* pm;
    auto it = s.points.find(tm);
    if (it == s.points.end()) {
      PointPtr np = point_on(s.qa, s.dq, tm);
      pm = np.get();
      s.points.emplace(tm, std::move(np));
    } else {
      pm = it->second.get();
    }
    const size_t K = (size_t)e.k;
    const double half = 0.5 * (e.tb - e.ta) * s.lam[K];
    const double sk = pairs_[K].s2;
    // Adaptive break distance, as the Python reference: refine only to the bound that covers
    // both halves, η_m > half + s − min(η_a, η_b).
    const double need = half + sk - (e.ea < e.eb ? e.ea : e.eb);
    const double cap = pairs_[K].break_cap;
    double em;
    const bool ok = eta(e.k, *pm, em, need < 0.0 ? 0.0 : (need < cap ? need : cap));
    std::pop_heap(s.heap.begin(), s.heap.end(), after);
    s.heap.pop_back();
    const int depth = e.depth + 1;
    if (depth > s.max_depth) s.max_depth = depth;
    if (!ok) {
      s.status = 0;
      s.witness.t = tm;
      s.witness.q = pm->q;
      s.witness.k = e.k;
      s.witness.margin = pairs_[(size_t)e.k].margin;
      return 0;
    }
    double nc = half - (e.ea + em - sk);
    if (nc < 0.0) {
      const double c = 0.5 * (e.ea + em - half);
      if (c < s.clearance) s.clearance = c;
    } else {
      s.heap.push_back(Entry{-nc, e.k, e.ta, tm, e.ea, em, e.pa, pm, depth});
      std::push_heap(s.heap.begin(), s.heap.end(), after);
    }
    nc = half - (em + e.eb - sk);
    if (nc < 0.0) {
      const double c = 0.5 * (em + e.eb - half);
      if (c < s.clearance) s.clearance = c;
    } else {
      s.heap.push_back(Entry{-nc, e.k, tm, e.tb, em, e.eb, pm, e.pb, depth});
      std::push_heap(s.heap.begin(), s.heap.end(), after);
    }
    if (s.heap.empty()) {
      s.status = 1;
      return 1;
    }
    return -1;
  }

  std::string bytes(const std::vector<double>& q) const {
    return std::string(reinterpret_cast<const char*>(q.data()), q.size() * sizeof(double));
  }
  // Canonical orientation: the smaller byte string first (Python bytes order = memcmp).
  std::string cache_key(const std::vector<double>& qa, const std::vector<double>& qb, bool& flip) const {
    std::string ka = bytes(qa), kb = bytes(qb);
    flip = kb < ka;
    // Both parts have the same length, so the concatenation orders as the (ka, kb) tuple.
    return flip ? kb + ka : ka + kb;
  }

  VertexPtr vertex(const std::vector<double>& q) {
    std::string key = bytes(q);
    VertexPtr* found = vert_cache_.get(key);
    if (found) return *found;
    auto v = std::make_shared<Vertex>();
    v->point = point(q.data());
    for (int k = 0; k < n_pairs(); ++k) {
      double e;
      if (!eta(k, *v->point, e)) {
        v->hit = k;
        break;
      }
      v->etas.push_back(e);
    }
    if (cache_size_ > 0) {
      vert_cache_.set(key, v);
      vert_cache_.trim((size_t)(2 * cache_size_));
    }
    return v;
  }

  void store(const std::string& key, SegmentPtr seg) {
    if (cache_size_ > 0) {
      seg_cache_.set(key, std::move(seg));
      seg_cache_.trim((size_t)cache_size_);
    }
  }

  void remember_collision(const std::vector<double>& qa, const std::vector<double>& qb, double t,
                          const std::vector<double>& q, int k) {
    bool flip;
    std::string key = cache_key(qa, qb, flip);
    auto seg = std::make_shared<Segment>();
    seg->qa = flip ? qb : qa;
    seg->qb = flip ? qa : qb;
    seg->dq = diff(seg->qa, seg->qb);
    seg->status = 0;
    seg->witness.t = flip ? 1.0 - t : t;
    seg->witness.q = q;
    seg->witness.k = k;
    seg->witness.margin = pairs_[(size_t)k].margin;
    seg->started = true;
    store(key, seg);
  }

  SegmentPtr new_segment(const std::vector<double>& qa_, const std::vector<double>& qb_, const VertexPtr& va_,
                         const VertexPtr& vb_, const std::unordered_map<double, PointPtr>& probed_,
                         const double* lam_in, bool& flip) {
    std::string key = cache_key(qa_, qb_, flip);
    const std::vector<double>& qa = flip ? qb_ : qa_;
    const std::vector<double>& qb = flip ? qa_ : qb_;
    const VertexPtr& va = flip ? vb_ : va_;
    const VertexPtr& vb = flip ? va_ : vb_;
    auto seg = std::make_shared<Segment>();
    if (flip) {
      std::unordered_map<double, PointPtr> probed;
      for (const auto& kv : probed_) probed[1.0 - kv.first] = kv.second;
      init_segment(*seg, qa, qb, va->point, vb->point, probed, lam_in);  // |Δq| is symmetric
    } else {
      init_segment(*seg, qa, qb, va->point, vb->point, probed_, lam_in);
    }
    start_segment(*seg, va->etas, vb->etas);
    store(key, seg);
    return seg;
  }

  void path_collision(oe_result& r, double* q_out, const Counters& start, int64_t i,
                      const std::vector<SegmentPtr>& segs, const std::vector<char>& flipped,
                      std::vector<int8_t>& status, int reused) const {
    status[(size_t)i] = 0;
    const Segment& seg = *segs[(size_t)i];
    int depth = 0;
    for (const SegmentPtr& s : segs)
      if (s) depth = std::max(depth, s->max_depth);
    fill(r, start, depth);
    r.free_ = 0;
    r.segment = (int32_t)i;
    r.t = flipped[(size_t)i] ? 1.0 - seg.witness.t : seg.witness.t;
    r.pair = seg.witness.k;
    r.distance_bound = seg.witness.margin;
    std::copy(seg.witness.q.begin(), seg.witness.q.end(), q_out);
    r.has_q = 1;
    r.reused = reused;
  }

  int nq_;
  std::vector<Joint> joints_;
  std::vector<Geom> geoms_;
  std::vector<Pair> pairs_;
  std::vector<double> W_;
  std::vector<double> probe_ts_;
  double probe_spacing_ = 0.0;

  // Probe levels of a segment of c-space length len: as the Python _Engine.probe_levels
  // (the same loop and products, so both take the same decision).
  int probe_levels(double len) const {
    const int depth = (int)levels_.size();
    if (probe_spacing_ <= 0.0) return depth;
    int levels = 0;
    while (levels < depth && len > probe_spacing_ * std::ldexp(1.0, levels)) ++levels;
    return levels;
  }
  std::vector<std::vector<double>> levels_;
  int64_t cache_size_ = 0;
  int n_moving_ = 0;
  std::vector<Transform3s> statics_;
  std::vector<SE3> oMi_;
  Counters cnt_;
  int64_t fault_countdown_ = 0;

 public:
  void inject_fault(int64_t n) { fault_countdown_ = n; }

 private:
  LRU<SegmentPtr> seg_cache_;
  LRU<VertexPtr> vert_cache_;
  int64_t cache_hits_ = 0;
};

struct Handle {
  std::unique_ptr<Engine> engine;
  std::string error;
};

}  // namespace oe

// ---------------------------------------------------------------------- C ABI
// Every function returns 0 on success and -1 on error (message: oe_last_error), except
// where noted. Arrays are C-contiguous float64 / int64 buffers owned by the caller.

#define OE_TRY(h, body)                         \
  do {                                          \
    try {                                       \
      body;                                     \
      return 0;                                 \
    } catch (const std::exception& e) {         \
      (h)->error = e.what();                    \
    } catch (...) {                             \
      (h)->error = "unknown C++ exception";     \
    }                                           \
    return -1;                                  \
  } while (0)

OE_API int oe_abi_version() { return 2; }

OE_API int oe_result_size() { return (int)sizeof(oe_result); }

OE_API int oe_request_slots() { return oe::kRequestSlots; }

OE_API const char* oe_coal_version() { return COAL_VERSION; }

OE_API void* oe_new(int nq, int njoints, int ngeoms, int npairs) {
  try {
    auto* h = new oe::Handle();
    h->engine.reset(new oe::Engine(nq, njoints, ngeoms, npairs));
    return h;
  } catch (...) {
    return nullptr;
  }
}

OE_API void oe_free(void* hp) { delete static_cast<oe::Handle*>(hp); }

OE_API const char* oe_last_error(void* hp) { return static_cast<oe::Handle*>(hp)->error.c_str(); }

OE_API int oe_set_joint(void* hp, int j, int parent, int type, const double* axis, const double* R, const double* t,
                        int idx_q) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->set_joint(j, parent, type, axis, R, t, idx_q));
}

OE_API int oe_set_geom_placement(void* hp, int g, int joint, const double* R, const double* t) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->set_geom_placement(g, joint, R, t));
}

OE_API int oe_set_mesh(void* hp, int g, const double* V, int64_t nv, const int64_t* F, int64_t nt) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->set_mesh(g, V, nv, F, nt));
}

OE_API int oe_set_shape(void* hp, int g, int kind, const double* params, double swept_radius) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->set_shape(g, kind, params, swept_radius));
}

OE_API int oe_set_pair(void* hp, int k, int a, int b, double margin, double tol, double s2, const double* req,
                       const double* probe_req) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->set_pair(k, a, b, margin, tol, s2, req, probe_req));
}

OE_API int oe_set_config(void* hp, const double* W, const double* probe_ts, int n_probe, int64_t cache_size,
                         double probe_spacing) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->set_config(W, probe_ts, n_probe, cache_size, probe_spacing));
}

OE_API int oe_finalize(void* hp) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->finalize());
}

OE_API int oe_eta_all(void* hp, const double* q, double* out) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->eta_all(q, out));
}

// Returns the first pair within its margin, -1 when none, -2 on error.
OE_API int oe_probe(void* hp, const double* q) {
  auto* h = static_cast<oe::Handle*>(hp);
  try {
    return h->engine->probe_q(q);
  } catch (const std::exception& e) {
    h->error = e.what();
  } catch (...) {
    h->error = "unknown C++ exception";
  }
  return -2;
}

OE_API int oe_placements(void* hp, const double* q, double* out) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->placements(q, out));
}

OE_API int oe_check_segment(void* hp, const double* qa, const double* qb, const double* lam, int64_t n_probe,
                            oe_result* r, double* q_out) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->check_segment(qa, qb, lam, n_probe, *r, q_out));
}

OE_API int oe_last_free(void* hp, const double* qa, const double* qb, double tol, const double* lam, oe_result* r,
                        double* q_out) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->last_free(qa, qb, tol, lam, *r, q_out));
}

OE_API int oe_check_path(void* hp, const double* qs, int64_t nverts, const double* lams, const double* lengths,
                         oe_result* r, int8_t* status_out, double* q_out) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->check_path(qs, nverts, lams, lengths, *r, status_out, q_out));
}

OE_API int oe_clear_cache(void* hp) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->clear_cache());
}

OE_API int oe_inject_fault(void* hp, int64_t n) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, h->engine->inject_fault(n));
}

// counters: pair_queries, fk_evaluations, points, probes, cache_hits, cached segments, cached vertices
OE_API int oe_counters(void* hp, int64_t* out) {
  auto* h = static_cast<oe::Handle*>(hp);
  OE_TRY(h, {
    const oe::Counters& c = h->engine->counters();
    out[0] = c.pair_queries;
    out[1] = c.fk_evaluations;
    out[2] = c.points;
    out[3] = c.probes;
    out[4] = h->engine->cache_hits();
    out[5] = h->engine->cached_segments();
    out[6] = h->engine->cached_vertices();
  });
}
