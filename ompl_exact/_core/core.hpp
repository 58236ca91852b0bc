// ompl-exact compiled core: the exact segment and path certifier of Schwarzer, Saha & Latombe,
// "Exact Collision Checking of Robot Paths" (WAFR 2002), on Pinocchio's and coal's C++ libraries.
//
// Reading order: certificate.hpp (★) → motion.cpp (λ) → distance.cpp (η) → engine.cpp (the
// queues, the path checker, caches, static checks) → bindings.cpp (the Python face, which does
// argument checking and typed errors in ompl_exact/checker.py and path.py).
//
// Ownership and threads. A World is immutable once built and shared (std::shared_ptr<const>)
// by any number of Engines; an Engine owns every mutable thing a check touches (kinematics
// workspace, coal solver, requests and results, queues, caches, counters) and is used by one
// thread at a time (the Python face enforces it). coal geometries are only read by queries.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <list>
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <coal/BV/OBBRSS.h>
#include <coal/collision_data.h>
#include <coal/collision_object.h>
#include <coal/narrowphase/narrowphase.h>
#include <coal/shape/convex.h>
#include <coal/shape/geometric_shapes.h>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include "certificate.hpp"

namespace oe {

using coal::Matrix3s;
using coal::Transform3s;
using coal::Vec3s;

// ---------------------------------------------------------------------- numeric constants
// Every numeric constant of the core, stated here once with why it is sound or what it buys.
// The bindings export each under its Python name (kMinMargin → MIN_MARGIN, ...); those the
// Python side states too live in ompl_exact/constants.py, and tests/test_constants.py compares
// the two sets, name for name and value for value.

constexpr double kInf = std::numeric_limits<double>::infinity();

// Smallest security margin ever used [m]: closer than 10 µm counts as contact. Any margin above
// GJK's tolerance turns coal's "collision with 0 < |v| < tol" residual into a collision (a 3 cm
// penetration reported free otherwise, see ompl_exact/distance.py).
constexpr double kMinMargin = 1e-5;

// Absolute slack [m] subtracted from every lower bound for floating-point rounding: kinematics,
// relative transforms and sums round at ~1e-16 relative, below 1e-12 m for coordinates under
// 100 m and chains of a few hundred joints — three orders under this.
constexpr double kRoundingSlack = 1e-9;

// coal's distance_lower_bound starts at +max: a value of at least this [m] was never set by the
// traversal, so it is no bound.
constexpr double kUnsetBound = 1e12;

// GJK's relative convergence tolerance τ (coal's default, set explicitly): η's slack τ·(1 + D)
// is derived for exactly this stopping rule (distance.cpp).
constexpr double kGjkTolerance = 1e-6;

// GJK iterations per query (coal's default; Config::gjk_max_iterations, tests lower it).
constexpr int kGjkMaxIterations = 128;

// A query that gave no bound is tried once more with this many times the GJK iterations.
constexpr int kGjkRetryFactor = 16;

// Queries coal may fail to bound (GJK out of iterations even after the retry, NaN) within one
// check before the check gives up with CertificationFailure. Each such query is answered with
// η = 0, which is sound but covers nothing: a pair coal cannot bound anywhere would otherwise make
// the bisection double its queue at every level.
constexpr int kMaxUnboundedPerCheck = 64;

// (★) is taken to hold only with this much to spare [m]: a certificate then verifies under any
// other correct evaluation of the same bounds (the verifier's sums round differently, ~1e-15 m).
constexpr double kCoverSlack = 1e-12;

// A bisection deeper than this has halved λ 60 times (a 1e-18 fraction of the segment): only a
// pair whose η is never positive (coal giving no bound, again and again) gets there. The check
// then raises instead of looping (CertificationError in Python).
constexpr int kMaxDepth = 60;

// |a × b| below this: two unit axes are parallel (rounding of exactly parallel URDF axes; λ keeps
// tracking the distance to an axis through parallel rotations, motion.cpp).
constexpr double kParallelTolerance = 1e-12;

// An unaligned joint's axis must be a unit vector to within this: Pinocchio moves the joint by
// the axis as given, while λ (motion.cpp) measures distances to a unit axis.
constexpr double kAxisNormTolerance = 1e-12;

// Defaults of Config (the Python face always sets both; ompl_exact/constants.py explains them).
constexpr double kDefaultBreakDistance = 0.02;  // coal traversal break distance cap [m]
constexpr int kDefaultProbeDepth = 3;           // levels of static probes before the bisection

// Worlds with at least this many pairs use the broad phases (boxes, sweep-and-prune: broad.cpp;
// worth it from a few dozen pairs on: car-body 1,125 pairs, lattice-9 16,299).
constexpr size_t kSweepMinPairs = 64;

// Worlds of up to this many bodies keep a dense pair table (World::pair_table: 4 bytes per body
// pair, 144 kB for lattice-9's 190 bodies), larger ones a hash.
constexpr size_t kDensePairBodies = 2048;

// Static meshes with more triangles than kFrontMinTriangles get a front of kFrontNodes BVH nodes
// (distance.cpp, "fronts"). Measured by instruction counts (callgrind) over 30-40 random
// segments, front nodes 32 / 64 / 128 vs none: UR5 in the 3 mm cage 276 / 182 / 288 vs 294 M,
// workshop 112 / 142 / 315 vs 149 M, machine-tool 468 / 483 / 501 vs 493 M (results/levers.md
// has the wall-clock figures).
constexpr unsigned kFrontMinTriangles = 256;
constexpr size_t kFrontNodes = 64;

// Bytes of configurations the path checker's two caches may hold together (Engine::Engine).
constexpr double kCacheBudget = 256.0 * 1024 * 1024;

// Raised when no bound can be had (coal failing again and again, a bisection past kMaxDepth):
// Python's CertificationError. Never a verdict.
struct CertificationFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------- geometry
enum class Shape : int32_t { Mesh = 0, Box, Sphere, Capsule, Cylinder, Cone, Ellipsoid, Convex, Triangle };

// The coal class of each primitive kind, stated once: visit_primitive(s, f, none) returns
// f(ShapeType<S>{}) with S the coal class of kind s, and `none` for a mesh. Used by the query
// dispatch (distance.cpp) and the shapes' bounding volumes (world.cpp).
template <typename S>
struct ShapeType {
  using type = S;
};
template <typename F, typename R>
R visit_primitive(Shape s, F&& f, R none) {
  switch (s) {
    case Shape::Box: return f(ShapeType<coal::Box>{});
    case Shape::Sphere: return f(ShapeType<coal::Sphere>{});
    case Shape::Capsule: return f(ShapeType<coal::Capsule>{});
    case Shape::Cylinder: return f(ShapeType<coal::Cylinder>{});
    case Shape::Cone: return f(ShapeType<coal::Cone>{});
    case Shape::Ellipsoid: return f(ShapeType<coal::Ellipsoid>{});
    case Shape::Convex: return f(ShapeType<coal::ConvexBase>{});
    case Shape::Triangle: return f(ShapeType<coal::TriangleP>{});
    case Shape::Mesh: break;
  }
  return none;
}

// A body's container used for cheap lower bounds: every point of the body lies within `radius`
// of the segment [a, b] (in the body's joint frame).
struct Capsule {
  Vec3s a = Vec3s::Zero(), b = Vec3s::Zero();
  double radius = 0.0;
};

struct Body {
  std::string name;
  int joint = 0;                    // Pinocchio joint it moves with (0: static)
  Transform3s placement;            // in the joint frame
  Shape shape = Shape::Mesh;
  std::shared_ptr<coal::CollisionGeometry> geometry;
  // Primitives and convexes: the OBBRSS coal would fit to the shape, fitted once in the
  // geometry's own frame (world.cpp). A mesh–shape query places it by the shape's transform
  // instead of refitting it (coal's generic fit: a PCA of the transformed points at every
  // query, 5 % of lattice-9 smoothing with convex links). Null for meshes.
  std::shared_ptr<const coal::OBBRSS> shape_bv;
  Capsule capsule;                  // in the joint frame
  std::vector<Vec3s> hull;          // points P with body ⊆ conv(P) ⊕ ball(hull_radius), joint frame
  double hull_radius = 0.0;
  int slot = -1;                    // index among moving bodies (-1: static)
  struct Link {                     // a joint of the body's chain, deepest first
    int joint, idx_v;
    bool revolute;
    double weight;                  // the global bound w_j (motion.cpp) [m/rad or 1]
  };
  std::vector<Link> chain;
  // Large static meshes: a front of their BVH (node index, world bounding sphere of the node's
  // triangles). A query against such a mesh starts coal's traversal at the front nodes that a
  // capsule-vs-sphere test does not settle, instead of at the root (distance.cpp, "fronts").
  struct FrontNode {
    int bv;
    Vec3s center;
    double radius;
  };
  std::vector<FrontNode> front;
};

struct Pair {
  int a = 0, b = 0;                 // body indices (a < b)
  int w_begin = 0, w_end = 0;       // λ weights: World::w_dof / w_val [w_begin, w_end)
  int below_a = 0, below_b = 0;     // joints of each body's chain below the common ancestor
};

struct JointInfo {                  // what λ needs of each Pinocchio joint (index = joint id)
  bool revolute = true;
  Vec3s axis = Vec3s::UnitZ();      // unit axis in the joint frame
  double max_abs_q = 0.0;           // prismatic: max |q| over the (tolerance-widened) limits
};

// Everything a check reads and nothing it writes.
struct World {
  pinocchio::Model model;
  std::vector<JointInfo> joints;    // per Pinocchio joint (0 = universe)
  std::vector<Body> bodies;
  std::vector<Pair> pairs;
  std::vector<int> moving;          // indices of moving bodies (slot order)
  std::vector<Transform3s> static_tf;  // world placement of every body (meaningful if static)
  std::vector<Vec3s> static_cap;       // world capsule end points a, b of every body (if static)
  // Broad phase (broad.cpp, "sweep"): pair index by body pair, static bodies' world boxes. The
  // sweeps look a pair up for every overlapping box pair (lattice-9: ~10^3 per segment), so
  // worlds of up to kDensePairBodies bodies keep a dense table, larger ones the hash.
  std::unordered_map<uint64_t, int> pair_of;
  std::vector<int32_t> pair_table;  // [i · nb + j], both orders; −1: not a pair (empty: use pair_of)
  // Pair index of bodies i and j, or −1.
  int pair_index(int i, int j) const {
    if (!pair_table.empty()) return pair_table[(size_t)i * bodies.size() + (size_t)j];
    auto it = pair_of.find(((uint64_t)std::min(i, j) << 32) | (uint64_t)std::max(i, j));
    return it == pair_of.end() ? -1 : it->second;
  }
  std::vector<Vec3s> box_lo, box_hi;   // per body: world AABB of its hull (static bodies only)
  // Per moving body (slot order): where its chain's entries start in Point::axis_e; their total.
  std::vector<int> axis_e_begin;
  int axis_e_size = 0;
  std::vector<int32_t> w_dof;       // λ weights, CSR: velocity index ...
  std::vector<double> w_val;        // ... and weight [m per rad or m per m]
  int nq = 0;

  double pair_lambda(int k, const double* dq_abs) const {
    const Pair& p = pairs[(size_t)k];
    double s = 0.0;
    for (int i = p.w_begin; i < p.w_end; ++i) s += w_val[(size_t)i] * dq_abs[w_dof[(size_t)i]];
    return s;
  }
};

// Builds the World: the model from joint arrays, coal geometries from arrays, hulls, capsules
// and the λ weights of every pair (world.cpp, motion.cpp).
struct JointSpec {
  int parent;
  int type;                         // 0..7: RX RY RZ RU PX PY PZ PU
  Vec3s axis;
  Matrix3s R;
  Vec3s t;
  double lower, upper;
  std::string name;
};

// A geometry as the Python face hands it over (ompl_exact/geometry.py, SHAPES); coal's
// swept-sphere inflation is refused there, so there is none to carry.
struct GeometrySpec {
  Shape shape;
  std::vector<double> params;       // shape parameters (see world.cpp, make_geometry)
  std::vector<double> vertices;     // mesh / convex: 3·n
  std::vector<int64_t> triangles;   // mesh: 3·m
};

struct BodySpec {
  std::string name;
  int joint;
  Matrix3s R;
  Vec3s t;
  int geometry;                     // index into the geometry list (shared geometries)
};

std::shared_ptr<const World> build_world(const std::vector<JointSpec>& joints,
                                         const std::vector<GeometrySpec>& geometries,
                                         const std::vector<BodySpec>& bodies,
                                         const std::vector<std::pair<int, int>>& pairs,
                                         double limit_tolerance);

// motion.cpp: the λ weights of body points on a joint chain (paper §3.3) and of pairs.
void compute_lambda_weights(World& w);

struct Point;
// λ of pair k on a sub-segment of c-space length factor `len` (Δq = len·dq) that has the
// placed configuration `ref` as one of its points, from the bodies' actual distances to the
// joint axes at `ref` (motion.cpp, "λ per sub-segment"); never more than the global bound.
// Fills ref's cache of axis distances (Point::axis_e) as it reads them.
double local_lambda(const World& w, int k, Point& ref, double len, const double* dq_abs);
// The same bound for one body on a segment (len 1) that has the placed `ref` as an end, for
// every prefix of its chain: prefix[x] = the body's share of local_lambda for a pair with
// below = x (bit for bit: the same operations), x = 0..chain size. Returns the whole chain's,
// how far [m] any point of the body moves in the world frame on the segment; every term is at
// most the global weight's, so it never exceeds the chain's global sum.
double body_local_prefix(const World& w, int body, Point& ref, const double* dq_abs, double* prefix);

// ---------------------------------------------------------------------- checker settings
struct Config {
  std::vector<double> margin;       // per pair security margin [m] (>= kMinMargin)
  std::vector<double> strict2;      // per pair 2·s [m] (0 unless strict)
  double break_distance = kDefaultBreakDistance;  // coal traversal break distance cap [m]
  int probe_depth = kDefaultProbeDepth;           // levels of static probes before bisection (0..8)
  double probe_spacing = 0.0;       // no probe level whose spacing is below this [c-space length]
  int64_t cache_size = 0;           // path checker: segment states kept (vertices: 2×)
  int gjk_max_iterations = kGjkMaxIterations;  // tests lower it to make GJK fail
  bool use_capsules = true;         // levers, measured in scripts/bench_levers.py
  bool segment_lambda = true;       // λ re-derived per sub-segment (local_lambda)
  bool use_fronts = true;           // start traversals of large static meshes at a BVH front
  bool use_sweep = true;            // static tests of many pairs: sweep-and-prune on body boxes
  bool record = false;              // keep every covered entry (certificates, ompl_exact.certify)
  // Work budget of one check_path / check_segment call (0: none). Looked at between units of
  // work; see Engine::check_path ("work budget") for what a call may overshoot by.
  int64_t max_pair_queries = 0;     // coal pair queries (Stats::pair_queries)
  double max_seconds = 0.0;         // wall time [s]
};

struct Stats {
  int64_t pair_queries = 0;         // coal traversals for η (and static tests)
  int64_t capsule_bounds = 0;       // queries answered by the capsule bound, no coal
  int64_t fk_evaluations = 0;       // configurations placed (kinematics of all bodies)
  int64_t points = 0;               // configurations created
  int64_t probes = 0;               // static all-pair tests before the bisection
  int64_t unbounded = 0;            // queries where coal gave no bound (GJK did not converge)
  int64_t max_depth = 0;
  Stats& operator+=(const Stats& o);
};

// ---------------------------------------------------------------------- distance (η)
struct Point;

// The coal request settings every η and static query uses (distance.cpp: no warm start, the GJK
// variant, criterion and tolerance η's slack is derived for, contacts off), stated once; the
// Python reference's are ompl_exact/distance.py's make_request (tests/test_constants.py compares).
void configure_request(coal::CollisionRequest& request);

// One η or static query context per engine: coal solver, request and result, the traversal
// nodes' state. distance.cpp.
class Distance {
 public:
  explicit Distance(const World& w);
  // Lower bound [m] on the distance of pair k at p, or -1 when the pair is within its margin
  // (a collision or pseudo-collision, paper §3.1). `need` [m]: the traversal may stop refining
  // once it can prove η >= need (adaptive break distance); 0 gives the cheapest valid bound.
  // Never returns a value that is not a bound: where coal gives none (GJK out of iterations,
  // NaN) it returns 0 (distances are >= 0) and counts it in stats.unbounded.
  double eta(int k, Point& p, double margin, double need, double cap, Stats& stats);
  // The cheapest bound that decides whether pair k is within `margin` at p (a static test):
  // -1 when it is, else a lower bound (> margin unless coal gave none: then 0).
  double static_bound(int k, Point& p, double margin, Stats& stats, double brk = 0.0);
  // The capsule bound alone [m] (−inf when the capsule lever is off).
  double capsule_bound(int k, const Point& p) const;
  // Test hook: the n-th coal query from now throws (n <= 0 disarms).
  void inject_fault(int64_t n) { fault_countdown_ = n; }
  void begin_check() { unbounded_in_check_ = 0; }

 private:
  // `skip`: front nodes at least this far are settled by their spheres (kInf: traverse all).
  double coal_eta(int k, Point& p, double margin, double brk, Stats& stats, bool& within, double skip);
  const World& w_;
  coal::GJKSolver solver_;
  coal::CollisionRequest request_;
  coal::CollisionResult result_;
  int64_t fault_countdown_ = 0;
  bool use_capsules_ = true;
  bool use_fronts_ = true;
  size_t gjk_iterations_ = 128;
  int unbounded_in_check_ = 0;
  friend class Engine;
};

// ---------------------------------------------------------------------- kinematics
// A configuration on a segment with the world placement of every moving body (and of its
// capsule), filled on first use. Forward kinematics is Pinocchio's: each joint's
// JointModel::calc and the composition of pinocchio::forwardKinematics' zero-order pass
// (ForwardKinematicZeroStep), on a per-engine workspace of JointData and placements — a full
// pinocchio::Data allocates nv³ tensors (≈ 280 MB for 180 joints) that FK never reads.
struct Point {
  std::vector<double> q;
  bool placed = false;
  std::vector<Vec3s> axis_o, axis_u;  // per joint: world origin and unit axis (local λ)
  std::vector<Transform3s> tf;      // per moving body (slot order)
  std::vector<Vec3s> cap;           // per moving body: capsule end points a, b (2 per slot)
  // Per moving body and joint of its chain (World::axis_e_begin): the bound e_j on the body's
  // distance to the joint's axis at this configuration [m] (motion.cpp, "λ per sub-segment"),
  // or −1 until local λ first needs it (the vector stays empty until then: probes and static
  // tests never need it). One body is in many pairs and a point is the end of several
  // sub-segments, so each distance is computed once per point instead of once per pair and
  // sub-segment (tori smoothing: local λ was the top item of the core's profile, 9 %).
  std::vector<double> axis_e;
};
using PointPtr = std::shared_ptr<Point>;

class Kinematics {
 public:
  explicit Kinematics(const World& w);
  void place(Point& p);             // fills p.tf and p.cap
 private:
  const World& w_;
  std::vector<pinocchio::Model::JointData> jdata_;
  std::vector<pinocchio::SE3> oMi_;
  Eigen::VectorXd q_;
};

// ---------------------------------------------------------------------- results
struct Witness {
  double t = 0.0;
  std::vector<double> q;
  int pair = -1;
  double distance_bound = 0.0;      // the pair's margin: it collides or is closer than this
};

struct SegmentOutcome {
  bool free = false;
  bool inconclusive = false;        // the work budget ran out first (no witness then)
  double t_free = 0.0;              // when inconclusive: [0, t_free] proven free for every pair
  Witness witness;                  // when !free && !inconclusive
  double clearance = 0.0;           // when free: lower bound on every pair's distance [m]
  Stats stats;
};

// One covered entry: (★) held for pair k on [ta, tb] with these numbers. λ = L·(tb − ta)/ref_len
// where L is the local bound (motion.cpp, local_lambda) at configuration ref_t for a sub-segment
// of length ref_len (every t of [ta, tb] within ref_len of ref_t), or the global bound when
// ref_t < 0 (then ref_len = 1: λ = W·|Δq|·(tb − ta)).
struct Cover {
  int k;
  double ta, tb, lam, ref_t, ref_len, eta_a, eta_b;
};

struct LastFreeOutcome {
  bool has_free = false;            // false when qa itself is within a margin
  double t_free = 0.0;
  bool has_collision = false;
  Witness witness;
  // The covered entries that prove [0, t_free] free for every pair (global λ: ref_t = −1,
  // ref_len = 1); with a witness only those starting before t_free, else all (they cover [0, 1]).
  std::vector<Cover> covers;
  Stats stats;
};

struct PathOutcome {
  bool free = false;
  // The work budget ran out before a proof or a witness: segments 0 .. segment−1 are proven
  // free, and [0, t_free] of `segment` (path orientation) is covered for every pair.
  bool inconclusive = false;
  double t_free = 0.0;
  double clearance = 0.0;           // when free: lower bound on every pair's distance [m]
  int segment = -1;                 // colliding (inconclusive: first undecided) segment; -1: a single configuration
  Witness witness;
  std::vector<int8_t> status;       // per segment: 1 free, 0 colliding, -1 undecided
  std::vector<std::vector<Cover>> covers;  // Config::record, free paths: per segment (path orientation)
  int reused = 0;
  Stats stats;
};

// The segment broad phase's answer (engine.cpp, "segment sweep").
struct Broad {
  bool used = false;                // false: every pair is to be treated
  std::vector<int> cand;            // pairs that may come within their margin on it, ascending
  std::vector<double> cand_lam;     // their global λ on the segment [m]
  double clearance = 0.0;           // lower bound [m] on every other pair's distance all along it
  std::vector<Cover> covers;        // Config::record: one entry per settled pair
  // Per body (Engine::chain_begin_ offsets), body_local_prefix about the segment's start: a
  // candidate's local λ there in O(1) (new_segment does the same about the other end).
  std::vector<double> lam_a;
};

// ---------------------------------------------------------------------- the engine
struct Segment;
struct Vertex;
using SegmentPtr = std::shared_ptr<Segment>;
using VertexPtr = std::shared_ptr<Vertex>;

template <typename V>
class LRU {  // bounded map keyed by bytes; most recently used at the back
 public:
  V* get(const std::string& key);
  void put(const std::string& key, V value, int64_t capacity);
  void erase(const std::string& key);
  void clear() { list_.clear(); index_.clear(); }
  size_t size() const { return list_.size(); }
 private:
  std::list<std::pair<std::string, V>> list_;
  std::unordered_map<std::string, typename std::list<std::pair<std::string, V>>::iterator> index_;
};

class Engine {
 public:
  Engine(std::shared_ptr<const World> world, std::shared_ptr<const Config> config);
  SegmentOutcome check_segment(const double* qa, const double* qb);
  LastFreeOutcome last_free(const double* qa, const double* qb, double tolerance);
  PathOutcome check_path(const double* qs, int n_vertices);
  int static_check(const double* q);          // first pair within its margin, or -1
  bool static_free(const double* q);          // the same question, yes/no (any pair order)
  std::vector<double> eta_all(const double* q, double need);  // tests: NaN = within margin
  std::vector<double> placements(const double* q);             // tests: 12 per body
  void clear_cache();
  void inject_fault(int64_t n) { dist_.inject_fault(n); }
  const Stats& totals() const { return totals_; }
  int64_t cached_segments() const { return (int64_t)segments_.size(); }
  int64_t cached_vertices() const { return (int64_t)vertices_.size(); }
  int64_t cache_hits() const { return cache_hits_; }

 private:
  PointPtr new_point(const double* q, Stats& st);
  void place(Point& p, Stats& st);
  int probe(Point& p, Stats& st, const Broad* broad = nullptr);  // broad: only its moving candidates
  // Pairs whose bodies' boxes (inflated by the largest margin) overlap at p, ascending; the
  // others are farther apart than any margin (a separating axis of the boxes).
  void candidates(Point& p, std::vector<int>& out);
  // The segment broad phase (engine.cpp, "segment sweep"): from boxes that contain each body
  // all along the segment from `a` (placed) with |Δq| = dq_abs, the pairs that may come within
  // their margin somewhere on it; every other pair is settled. Leaves out.used false when the
  // world is too small for it to pay.
  void segment_candidates(Point& a, const double* dq_abs, Broad& out);
  void sort_pairs(std::vector<int>& v);
  // Calls on_overlap(i, j) for every pair of bodies whose boxes lo_/hi_ overlap on all axes
  // once each is grown by `pad` [m].
  template <typename F>
  void sweep(double pad, F&& on_overlap);
  // lo_/hi_: per body a world box containing it at p, moving bodies grown by grow[body] [m].
  void fill_boxes(const Point& p, const double* grow);
  VertexPtr vertex(const double* q, Stats& st);
  SegmentPtr new_segment(const double* qa, const double* qb, const VertexPtr& va, const VertexPtr& vb,
                         const Broad& broad, Stats& st);
  int step(Segment& s, Stats& st);
  PathOutcome collision(int i, const Segment& s, bool flip, std::vector<int8_t>& status,
                        const std::vector<SegmentPtr>& segs, int reused, Stats& st);
  // The work budget ran out (paths.cpp): the proven part of the path, nothing else changed.
  PathOutcome inconclusive(const std::vector<SegmentPtr>& segs, const std::vector<int>& alias,
                           const std::vector<bool>& flipped, std::vector<int8_t>& status, int reused, Stats& st);
  double endpoint_eta(Vertex& v, int k, double need, Stats& st, bool& within);
  void poll_signals();
  std::string key(const double* q) const;

  std::shared_ptr<const World> wp_;
  const World& w_;
  std::shared_ptr<const Config> cp_;
  const Config& c_;
  Kinematics kin_;
  Distance dist_;
  LRU<SegmentPtr> segments_;
  LRU<VertexPtr> vertices_;
  // Per segment key (canonical), the probe levels a path check found free before it ended at
  // another segment's collision: the next check of that segment goes on from there. Probes only
  // look for collisions (the bisection proves what is free), so skipping done ones loses nothing.
  // Bounded like segments_; an entry is its key and an int.
  LRU<int> probed_levels_;
  int64_t cache_hits_ = 0;
  Stats totals_;
  int64_t steps_since_poll_ = 0;
  std::vector<int> static_order_;             // static_free tries the last colliding pair first
  std::vector<int> cand_;                     // scratch: candidate pairs of a static test
  std::vector<std::pair<double, int>> sweep_; // scratch: boxes sorted along x
  std::vector<double> soa_;                   // scratch: the sorted boxes' other bounds (sweep)
  std::vector<int> row_;                      // scratch: one row's overlaps (sweep)
  std::vector<Vec3s> lo_, hi_;                // scratch: body boxes at the point
  std::vector<double> body_lam_;              // scratch: per body, its λ in the world frame [m]
  std::vector<double> chain_sum_;             // scratch: per body, partial λ sums up its chain [m]
  std::vector<size_t> chain_begin_;           // offsets into chain_sum_ (chain length + 1 per body)
  std::vector<char> is_cand_;                 // scratch: per pair, a segment candidate
  std::vector<double> lam_b_;                 // scratch: Broad::lam_a about a segment's other end
  std::vector<char> mark_;                    // scratch: sort_pairs
  double max_margin_ = 0.0;
  int64_t vertex_capacity_ = 0, segment_capacity_ = 0;  // cache bounds (memory, engine.cpp)
};

// Set by the bindings: acquires the GIL and raises a pending KeyboardInterrupt (polled between
// steps, where the state is consistent).
extern void (*signal_hook)();

// Batches on K threads, each with its own Engine over the shared World (bindings.cpp calls these
// without the GIL).
std::vector<SegmentOutcome> check_many(std::shared_ptr<const World> world, std::shared_ptr<const Config> config,
                                       const std::vector<double>& qs, int n, int threads);
// Paths: path i has the vertices qs[offsets[i] .. offsets[i+1]) (rows of nq); each thread's Engine
// keeps its cache across the paths it takes (so shared segments are reused within a thread).
std::vector<PathOutcome> check_paths(std::shared_ptr<const World> world, std::shared_ptr<const Config> config,
                                     const std::vector<double>& qs, const std::vector<int64_t>& offsets, int threads);

}  // namespace oe
