// Distance lower bounds η (paper §3.2, GREEDY-DIST) for the compiled core.
//
// Two sources, the cheaper first:
//
// 1. Capsules. Every body lies inside a capsule (world.cpp: the hull's principal axis, every
//    hull point within the radius, hull radius included). The
//    distance between two capsules, |closest points of their segments| − r_a − r_b, is a lower
//    bound on the distance between the bodies. When it already proves what a query needs, coal
//    is not called.
//
// 2. coal's collision traversal, as ompl_exact/distance.py explains: bounding-volume pairs are
//    pruned with separating-axis lower bounds (relative to the security margin m), leaves
//    contribute their distance minus m; lb = min of those, and
//        η = D − tol·(1 + D) − kRoundingSlack,   D = lb + m,
//    where tol·(1 + D) is exactly GJK's stopping rule (coal's GJK::checkConvergence, Default
//    criterion: rl − α ≤ tol·(1 + rl), rl returned, α ≤ true distance ≤ rl) and kRoundingSlack is
//    for rounding. A pair is within its margin when coal reports a collision.
//
//    The traversal is coal's, run by our own nodes so that every leaf is accounted for:
//    * mesh–mesh leaves use coal's closed-form triangle distance (TriangleDistance, exact up to
//      rounding: no GJK, nothing to converge);
//    * mesh–primitive leaves and primitive pairs use coal's GJK through a solver of ours, whose
//      status is read after every leaf: a leaf whose GJK ran out of iterations (coal only logs
//      it and returns a number that is not a bound) makes the query "no bound" — retried once
//      with 16× the iterations, then answered with η = 0 (a distance is never negative), counted
//      in Stats::unbounded. Where coal's value is NaN or was never set, the same.
//
// Settings: no GJK warm start (bounds depend on the configuration only), the default GJK variant
// and convergence criterion (the slack is derived for them), contacts off, one contact, OBBRSS
// meshes (kIOS ignores the margin), break distance per query (adaptive: refining stops at the
// bound the caller needs, any value >= 0 gives a valid bound).
#include <cmath>
#include <limits>

#include <coal/BVH/BVH_model.h>
#include <coal/internal/intersect.h>
#include <coal/internal/shape_shape_func.h>
#include <coal/internal/traversal_node_bvh_shape.h>
#include <coal/internal/traversal_node_bvhs.h>
#include <coal/internal/traversal_node_setup.h>
#include <coal/internal/traversal_recurse.h>
#include <coal/shape/convex.h>
#include <coal/shape/geometric_shapes.h>

#include "core.hpp"

namespace oe {

namespace {

using coal::CoalScalar;
using coal::OBBRSS;

// Distance between segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision Detection §5.1.9).
double segment_distance(const Vec3s& p1, const Vec3s& q1, const Vec3s& p2, const Vec3s& q2) {
  const Vec3s d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s, t;
  const double eps = 1e-300;
  if (a <= eps && e <= eps) return r.norm();
  if (a <= eps) {
    s = 0.0;
    t = std::min(1.0, std::max(0.0, f / e));
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      t = 0.0;
      s = std::min(1.0, std::max(0.0, -c / a));
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::min(1.0, std::max(0.0, (b * f - c * e) / denom)) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::min(1.0, std::max(0.0, -c / a));
      } else if (t > 1.0) {
        t = 1.0;
        s = std::min(1.0, std::max(0.0, (b - c) / a));
      }
    }
  }
  // Any pair of points of the two segments is at least the true minimum apart, so clamping
  // errors only make the value larger than the minimum — a lower bound must not be: the
  // endpoints and projections above are the exact minimisers up to rounding, covered by the
  // rounding slack the caller subtracts.
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

// ---------------------------------------------------------------------- traversal nodes
// Mesh–mesh: coal's OBBRSS node with the leaf computed by coal's closed-form triangle distance.
class MeshMeshNode : public coal::MeshCollisionTraversalNode<OBBRSS, 0> {
 public:
  explicit MeshMeshNode(const coal::CollisionRequest& r) : coal::MeshCollisionTraversalNode<OBBRSS, 0>(r) {}
  mutable bool failed = false;

  void leafCollides(unsigned int b1, unsigned int b2, CoalScalar& sqrDistLowerBound) const override {
    const int id1 = this->model1->getBV(b1).primitiveId(), id2 = this->model2->getBV(b2).primitiveId();
    const coal::Triangle& t1 = this->tri_indices1[id1];
    const coal::Triangle& t2 = this->tri_indices2[id2];
    const Vec3s S[3] = {this->vertices1[t1[0]], this->vertices1[t1[1]], this->vertices1[t1[2]]};
    const Vec3s T[3] = {this->vertices2[t2[0]], this->vertices2[t2[1]], this->vertices2[t2[2]]};
    Vec3s P, Q;
    // T is mapped into model 1's frame by RT (= tf1⁻¹ tf2), as in coal's distance traversal.
    const double d = std::sqrt(coal::TriangleDistance::sqrTriDistance(S, T, this->RT._R(), this->RT._T(), P, Q));
    if (!(d == d)) {  // NaN (a degenerate triangle): no bound from this leaf
      failed = true;
      sqrDistLowerBound = 0;
      return;
    }
    const double to_collision = d - this->request.security_margin;
    coal::internal::updateDistanceLowerBoundFromLeaf(this->request, *this->result, to_collision, P, Q, Vec3s::Zero());
    if (to_collision <= this->request.collision_distance_threshold) {
      sqrDistLowerBound = 0;
      if (this->result->numContacts() < this->request.num_max_contacts)
        this->result->addContact(coal::Contact(this->model1, this->model2, id1, id2, P, Q, Vec3s::Zero(), d));
    } else {
      sqrDistLowerBound = to_collision * to_collision;
    }
  }
};

// Mesh–primitive: coal's node with its leaf redone so that a leaf whose GJK did not converge
// contributes nothing — no bound, no contact — and marks the query failed.
template <typename S>
class MeshShapeNode : public coal::MeshShapeCollisionTraversalNode<OBBRSS, S, 0> {
 public:
  explicit MeshShapeNode(const coal::CollisionRequest& r) : coal::MeshShapeCollisionTraversalNode<OBBRSS, S, 0>(r) {}
  mutable bool failed = false;

  void leafCollides(unsigned int b1, unsigned int, CoalScalar& sqrDistLowerBound) const override {
    const int id = this->model1->getBV(b1).primitiveId();
    const coal::Triangle& t = this->tri_indices[id];
    const coal::TriangleP tri(this->vertices[t[0]], this->vertices[t[1]], this->vertices[t[2]]);
    Vec3s c1, c2, normal;
    this->nsolver->gjk.status = coal::details::GJK::DidNotRun;  // closed-form leaves leave it so
    const double d = coal::internal::ShapeShapeDistance<coal::TriangleP, S>(&tri, this->tf1, this->model2, this->tf2,
                                                                          this->nsolver, false, c1, c2, normal);
    if (this->nsolver->gjk.status == coal::details::GJK::Failed || !(d == d)) {
      failed = true;
      sqrDistLowerBound = 0;
      return;
    }
    const double to_collision = d - this->request.security_margin;
    coal::internal::updateDistanceLowerBoundFromLeaf(this->request, *this->result, to_collision, c1, c2, normal);
    if (to_collision <= this->request.collision_distance_threshold) {
      sqrDistLowerBound = 0;
      if (this->result->numContacts() < this->request.num_max_contacts)
        this->result->addContact(coal::Contact(this->model1, this->model2, id, coal::Contact::NONE, c1, c2, normal, d));
    } else {
      sqrDistLowerBound = to_collision * to_collision;
    }
  }
};

// What a query leaves: the result (margin-relative lb, collision flag) and whether every leaf
// converged.
struct Outcome {
  bool within = false;
  bool failed = false;
  double lb = kInf;  // margin-relative (coal's distance_lower_bound)
};

// Fronts. A query against a large static mesh S (Body::front) starts coal's traversal at the
// front nodes instead of S's root: node j whose bounding sphere is at least `skip` [m] from the
// other body's capsule contributes that distance as its bound (every triangle of j is in the
// sphere, the body in its capsule) and is not traversed; the others are traversed by coal from
// (other body's root, j). The minimum over both kinds is the pair's bound. What it buys: a
// capsule-vs-sphere distance is often a better bound than the separating-axis bound of two boxes
// (an elongated link's box is loose), so fewer volume pairs are refined.
struct Front {
  const std::vector<Body::FrontNode>* nodes = nullptr;  // null: traverse from the root
  bool on_first = false;            // the front is on the traversal's first model
  Vec3s cap_a, cap_b;               // the other body's capsule, world frame
  double cap_r = 0.0;
  double skip = 0.0;                // a node at least this far is settled by its sphere [m]
};

// gbv: the second geometry's Body::shape_bv (null: coal fits one).
using QueryFn = void (*)(const coal::CollisionGeometry*, const Transform3s&, const coal::CollisionGeometry*,
                         const Transform3s&, const coal::OBBRSS* gbv, coal::GJKSolver&, const coal::CollisionRequest&,
                         coal::CollisionResult&, const Front&, Outcome&);

void run(coal::CollisionTraversalNodeBase& node, coal::CollisionResult& res, const Front& front, double margin,
         Outcome& out) {
  double settled = kInf;  // absolute distance bound of the nodes the spheres settle
  if (front.nodes == nullptr) {
    CoalScalar sq = 0;
    coal::collisionRecurse(&node, 0, 0, nullptr, sq);
  } else {
    // dist − R ≥ skip ⇔ dist² ≥ (skip + R)² (both sides ≥ 0); the square root only when the
    // node may lower the settled minimum.
    const Vec3s u = front.cap_b - front.cap_a;
    const double uu = u.squaredNorm();
    const double pad = front.cap_r + kRoundingSlack;
    for (const Body::FrontNode& f : *front.nodes) {
      const Vec3s v = f.center - front.cap_a;
      const double s = uu > 0.0 ? std::min(1.0, std::max(0.0, v.dot(u) / uu)) : 0.0;
      const double d2 = (v - s * u).squaredNorm();
      const double reach = front.skip + f.radius + pad;
      if (d2 >= reach * reach) {
        const double low = settled + f.radius + pad;  // this node matters only below the minimum
        if (d2 < low * low) settled = std::sqrt(d2) - f.radius - pad;
        continue;
      }      CoalScalar sq = 0;
      if (front.on_first) coal::collisionRecurse(&node, (unsigned)f.bv, 0, nullptr, sq);
      else coal::collisionRecurse(&node, 0, (unsigned)f.bv, nullptr, sq);
      if (res.isCollision()) break;
    }
  }
  out.within = res.isCollision();
  out.lb = std::min((double)res.distance_lower_bound, settled - margin);
}

void mesh_mesh(const coal::CollisionGeometry* a, const Transform3s& ta, const coal::CollisionGeometry* b,
               const Transform3s& tb, const coal::OBBRSS*, coal::GJKSolver&, const coal::CollisionRequest& req,
               coal::CollisionResult& res, const Front& front, Outcome& out) {
  MeshMeshNode node(req);
  coal::initialize(node, *static_cast<const coal::BVHModel<OBBRSS>*>(a), ta, *static_cast<const coal::BVHModel<OBBRSS>*>(b),
                   tb, res);
  run(node, res, front, req.security_margin, out);
  out.failed = node.failed;
}

// The shape's OBBRSS `local` (fitted in its own frame) placed by tf: axes rotated, centres moved;
// extents, lengths and radius unchanged (a rigid motion keeps the shape inside it, up to
// rounding far below kRoundingSlack). coal's PCA fit is rotation-equivariant, so this is the
// volume it would fit at tf, up to rounding.
OBBRSS placed_bv(const OBBRSS& local, const Transform3s& tf) {
  OBBRSS bv = local;
  bv.obb.axes.noalias() = tf.getRotation() * local.obb.axes;
  bv.obb.To = tf.transform(local.obb.To);
  bv.rss.axes.noalias() = tf.getRotation() * local.rss.axes;
  bv.rss.Tr = tf.transform(local.rss.Tr);
  return bv;
}

template <typename S>
void mesh_shape(const coal::CollisionGeometry* a, const Transform3s& ta, const coal::CollisionGeometry* b,
                const Transform3s& tb, const coal::OBBRSS* gbv, coal::GJKSolver& solver,
                const coal::CollisionRequest& req, coal::CollisionResult& res, const Front& front, Outcome& out) {
  MeshShapeNode<S> node(req);
  solver.set(req);
  const auto& mesh = *static_cast<const coal::BVHModel<OBBRSS>*>(a);
  if (gbv == nullptr) {
    coal::initialize(node, mesh, ta, *static_cast<const S*>(b), tb, &solver, res);
  } else {  // coal::initialize's assignments, with the shape's volume placed instead of refitted
    if (mesh.getModelType() != coal::BVH_MODEL_TRIANGLES) throw std::logic_error("mesh–shape query on a mesh without triangles");
    node.model1 = &mesh;
    node.tf1 = ta;
    node.model2 = static_cast<const S*>(b);
    node.tf2 = tb;
    node.nsolver = &solver;
    node.model2_bv = placed_bv(*gbv, tb);
    node.vertices = mesh.vertices.get() ? mesh.vertices->data() : nullptr;
    node.tri_indices = mesh.tri_indices.get() ? mesh.tri_indices->data() : nullptr;
    node.result = &res;
  }
  run(node, res, front, req.security_margin, out);
  out.failed = node.failed;
}

template <typename S1, typename S2>
void shape_shape(const coal::CollisionGeometry* a, const Transform3s& ta, const coal::CollisionGeometry* b,
                 const Transform3s& tb, const coal::OBBRSS*, coal::GJKSolver& solver, const coal::CollisionRequest& req,
                 coal::CollisionResult&, const Front&, Outcome& out) {
  solver.set(req);
  solver.gjk.status = coal::details::GJK::DidNotRun;  // closed-form specialisations leave it so
  Vec3s p1, p2, n;
  const double d = coal::internal::ShapeShapeDistance<S1, S2>(a, ta, b, tb, &solver, false, p1, p2, n);
  out.failed = solver.gjk.status == coal::details::GJK::Failed || !(d == d);
  out.lb = d - req.security_margin;
  out.within = !out.failed && out.lb <= req.collision_distance_threshold;
}

// Dispatch over the shape kinds; mesh–mesh and mesh–primitive put the mesh first (the caller
// swaps).
template <typename S1>
QueryFn shape_row(Shape s2) {
  return visit_primitive(s2, [](auto t) -> QueryFn { return &shape_shape<S1, typename decltype(t)::type>; },
                         QueryFn{nullptr});
}

QueryFn dispatch(Shape s1, Shape s2) {
  if (s1 == Shape::Mesh) {
    if (s2 == Shape::Mesh) return &mesh_mesh;
    return visit_primitive(s2, [](auto t) -> QueryFn { return &mesh_shape<typename decltype(t)::type>; },
                           QueryFn{nullptr});
  }
  return visit_primitive(s1, [s2](auto t) -> QueryFn { return shape_row<typename decltype(t)::type>(s2); },
                         QueryFn{nullptr});
}

}  // namespace

// ---------------------------------------------------------------------- Distance
void configure_request(coal::CollisionRequest& request) {
  request.gjk_initial_guess = coal::GJKInitialGuess::DefaultGuess;
  request.gjk_variant = coal::GJKVariant::DefaultGJK;
  request.gjk_convergence_criterion = coal::GJKConvergenceCriterion::Default;
  request.gjk_convergence_criterion_type = coal::GJKConvergenceCriterionType::Relative;
  request.gjk_tolerance = kGjkTolerance;
  request.gjk_max_iterations = kGjkMaxIterations;
  request.enable_contact = false;
  request.num_max_contacts = 1;
}

Distance::Distance(const World& w) : w_(w) {
  configure_request(request_);
  solver_.set(request_);
}

namespace {

struct Placed {
  const Transform3s* tf;
  const Vec3s* cap;  // a, b
};

inline Placed placed(const World& w, const Point& p, int body) {
  const Body& b = w.bodies[(size_t)body];
  if (b.slot < 0) return {&w.static_tf[(size_t)body], &w.static_cap[2 * (size_t)body]};
  return {&p.tf[(size_t)b.slot], &p.cap[2 * (size_t)b.slot]};
}

inline double capsule_lb(const World& w, const Pair& pr, const Placed& a, const Placed& b) {
  const double r = w.bodies[(size_t)pr.a].capsule.radius + w.bodies[(size_t)pr.b].capsule.radius;
  return segment_distance(a.cap[0], a.cap[1], b.cap[0], b.cap[1]) - r - kRoundingSlack;
}

}  // namespace

double Distance::coal_eta(int k, Point& p, double margin, double brk, Stats& st, bool& within, double skip) {
  if (fault_countdown_ > 0 && --fault_countdown_ == 0) throw std::runtime_error("injected fault (test hook)");
  const Pair& pr = w_.pairs[(size_t)k];
  const Body& A = w_.bodies[(size_t)pr.a];
  const Body& B = w_.bodies[(size_t)pr.b];
  const Placed pa = placed(w_, p, pr.a), pb = placed(w_, p, pr.b);
  const bool swap = A.shape != Shape::Mesh && B.shape == Shape::Mesh;
  const Body& F = swap ? B : A;
  const Body& G = swap ? A : B;
  const Transform3s& tf = swap ? *pb.tf : *pa.tf;
  const Transform3s& tg = swap ? *pa.tf : *pb.tf;
  const QueryFn fn = dispatch(F.shape, G.shape);
  if (fn == nullptr) throw std::logic_error("no coal query for this pair of shapes");
  request_.security_margin = margin;
  request_.break_distance = brk;
  request_.gjk_max_iterations = gjk_iterations_;
  Front front;
  if (use_fronts_) {  // a large static mesh on one side, a moving body (with a capsule) on the other
    const Body* S = !F.front.empty() ? &F : (!G.front.empty() ? &G : nullptr);
    if (S != nullptr) {
      const bool s_is_a = S == &A;
      const Placed& other = s_is_a ? pb : pa;
      const Body& O = s_is_a ? B : A;
      front.nodes = &S->front;
      front.on_first = S == &F;
      front.cap_a = other.cap[0];
      front.cap_b = other.cap[1];
      front.cap_r = O.capsule.radius;
      front.skip = std::max(skip, margin) + kRoundingSlack;
    }
  }
  for (int attempt = 0; attempt < 2; ++attempt) {
    result_.clear();  // a stale contact would make the query return at once
    Outcome out;
    fn(F.geometry.get(), tf, G.geometry.get(), tg, G.shape_bv.get(), solver_, request_, result_, front, out);
    st.pair_queries += 1;
    if (out.within) {  // only converged leaves report collisions: a real (pseudo-)collision
      within = true;
      return -1.0;
    }
    const double D = out.lb + margin;
    if (!out.failed && D >= 0.0 && D < kUnsetBound) {
      within = false;
      return std::max(0.0, D - request_.gjk_tolerance * (1.0 + D) - kRoundingSlack);
    }
    request_.gjk_max_iterations = kGjkRetryFactor * gjk_iterations_;  // no bound: try once more, then give up here
  }
  st.unbounded += 1;
  if (++unbounded_in_check_ > kMaxUnboundedPerCheck)
    throw CertificationFailure("no usable distance bound: coal's GJK did not converge for pair " + A.name + " / " +
                               B.name + " (and " + std::to_string(kMaxUnboundedPerCheck) +
                               " other queries of this check); nothing can be proven here");
  within = false;
  return 0.0;
}

double Distance::eta(int k, Point& p, double margin, double need, double cap, Stats& st) {
  const Pair& pr = w_.pairs[(size_t)k];
  if (use_capsules_) {
    const double lb = capsule_lb(w_, pr, placed(w_, p, pr.a), placed(w_, p, pr.b));
    // Enough when it proves both what the certificate needs and that the pair is farther than
    // its margin at this evaluated configuration (paper §3.1's pseudo-collision rule).
    if (lb >= need && lb > margin) {
      st.capsule_bounds += 1;
      return lb;
    }
  }
  bool within = false;
  const double brk = need <= 0.0 ? 0.0 : (need < cap ? need : cap);
  // Spheres settle only what proves the full need (not the capped break distance): a bound
  // short of it would cost the bisection more than the traversal it saves.
  const double e = coal_eta(k, p, margin, brk, st, within, need);
  return within ? -1.0 : e;
}

double Distance::capsule_bound(int k, const Point& p) const {
  if (!use_capsules_) return -kInf;
  const Pair& pr = w_.pairs[(size_t)k];
  return capsule_lb(w_, pr, placed(w_, p, pr.a), placed(w_, p, pr.b));
}

double Distance::static_bound(int k, Point& p, double margin, Stats& st, double brk) {
  const Pair& pr = w_.pairs[(size_t)k];
  double cap = -kInf;
  if (use_capsules_) {
    cap = capsule_lb(w_, pr, placed(w_, p, pr.a), placed(w_, p, pr.b));
    if (cap > margin && cap >= brk) {
      st.capsule_bounds += 1;
      return cap;
    }
  }
  bool within = false;
  const double e = coal_eta(k, p, margin, brk, st, within, std::max(margin, brk));
  return within ? -1.0 : std::max(e, cap);
}

}  // namespace oe
