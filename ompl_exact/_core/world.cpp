// The World: Pinocchio model, coal geometries, bodies, pairs — built once from the arrays the
// Python face hands over (ompl_exact/_compiled.py), immutable afterwards.
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <coal/BVH/BVH_model.h>
#include <coal/shape/convex.h>
#include <coal/shape/geometric_shapes.h>
#include <coal/shape/geometric_shapes_utility.h>
#include <pinocchio/multibody/joint/joint-prismatic-unaligned.hpp>
#include <pinocchio/multibody/joint/joint-prismatic.hpp>
#include <pinocchio/multibody/joint/joint-revolute-unaligned.hpp>
#include <pinocchio/multibody/joint/joint-revolute.hpp>

#include "core.hpp"

namespace oe {

namespace {

std::invalid_argument bad(const std::string& what) { return std::invalid_argument(what); }

// A geometry rebuilt from its spec, with the container λ and the capsules use.
struct Built {
  std::shared_ptr<coal::CollisionGeometry> geometry;
  std::vector<Vec3s> hull;                 // points P with geometry ⊆ conv(P) ⊕ ball(radius), own frame
  double radius = 0.0;
  std::shared_ptr<const coal::OBBRSS> bv;  // primitives: Body::shape_bv
};

// The OBBRSS coal's mesh–shape traversal would fit to a shape placed at the identity (Body::
// shape_bv): the same generic fit (coal::computeBV → fit of the shape's bound vertices), once.
template <typename S>
std::shared_ptr<const coal::OBBRSS> fit_shape_bv(const coal::CollisionGeometry& g) {
  auto bv = std::make_shared<coal::OBBRSS>();
  coal::computeBV<coal::OBBRSS, S>(static_cast<const S&>(g), Transform3s::Identity(), *bv);
  return bv;
}

// The shape switch, stated once for the core (ompl_exact/geometry.py's SHAPES is the Python
// one): per shape kind the coal geometry from its parameters and a container of it, exact where
// cheap — mesh vertices; box corners; sphere = centre ⊕ r; capsule = axis segment ⊕ r; cylinder
// and cone ⊆ axis segment ⊕ radius (a capsule around them); ellipsoid ⊆ its box; triangle and
// convex = their points. The maximum of a convex function over conv(P) ⊕ ball(r) is at most its
// maximum over P plus r, which is what λ (motion.cpp) and the capsules take.
Built make_geometry(const GeometrySpec& g, size_t index) {
  const std::vector<double>& p = g.params;
  auto need = [&](size_t n) {
    if (p.size() != n) {
      std::ostringstream os;
      os << "geometry " << index << ": expected " << n << " parameters, got " << p.size();
      throw bad(os.str());
    }
  };
  Built out;
  auto points = [&]() {
    for (size_t i = 0; i + 2 < g.vertices.size(); i += 3)
      out.hull.emplace_back(g.vertices[i], g.vertices[i + 1], g.vertices[i + 2]);
  };
  auto corners = [&](double x, double y, double z) {
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        for (int sz : {-1, 1}) out.hull.emplace_back(sx * x, sy * y, sz * z);
  };
  auto axis = [&](double length, double radius) {
    out.hull = {Vec3s(0, 0, -0.5 * length), Vec3s(0, 0, 0.5 * length)};
    out.radius = radius;
  };
  switch (g.shape) {
    case Shape::Mesh: {
      const size_t nv = g.vertices.size() / 3, nt = g.triangles.size() / 3;
      if (nv < 3 || nt < 1 || g.vertices.size() % 3 || g.triangles.size() % 3) throw bad("malformed mesh");
      auto m = std::make_shared<coal::BVHModel<coal::OBBRSS>>();
      std::vector<Vec3s> V(nv);
      std::vector<coal::Triangle> T(nt);
      for (size_t i = 0; i < nv; ++i) V[i] = Vec3s(g.vertices[3 * i], g.vertices[3 * i + 1], g.vertices[3 * i + 2]);
      for (size_t i = 0; i < nt; ++i) {
        for (int k = 0; k < 3; ++k) {
          const int64_t v = g.triangles[3 * i + (size_t)k];
          if (v < 0 || (size_t)v >= nv) throw bad("mesh triangle index out of range");
        }
        T[i] = coal::Triangle((coal::Triangle::index_type)g.triangles[3 * i], (coal::Triangle::index_type)g.triangles[3 * i + 1],
                              (coal::Triangle::index_type)g.triangles[3 * i + 2]);
      }
      m->beginModel((unsigned)nt, (unsigned)nv);
      m->addSubModel(V, T);
      m->endModel();
      out.geometry = m;
      points();
      break;
    }
    case Shape::Box:
      need(3);
      out.geometry = std::make_shared<coal::Box>(p[0], p[1], p[2]);
      corners(0.5 * p[0], 0.5 * p[1], 0.5 * p[2]);
      break;
    case Shape::Sphere:
      need(1);
      out.geometry = std::make_shared<coal::Sphere>(p[0]);
      out.hull = {Vec3s::Zero()};
      out.radius = p[0];
      break;
    case Shape::Capsule: need(2); out.geometry = std::make_shared<coal::Capsule>(p[0], p[1]); axis(p[1], p[0]); break;
    case Shape::Cylinder: need(2); out.geometry = std::make_shared<coal::Cylinder>(p[0], p[1]); axis(p[1], p[0]); break;
    case Shape::Cone: need(2); out.geometry = std::make_shared<coal::Cone>(p[0], p[1]); axis(p[1], p[0]); break;
    case Shape::Ellipsoid:
      need(3);
      out.geometry = std::make_shared<coal::Ellipsoid>(p[0], p[1], p[2]);
      corners(p[0], p[1], p[2]);
      break;
    case Shape::Triangle:
      need(9);
      out.hull = {Vec3s(p[0], p[1], p[2]), Vec3s(p[3], p[4], p[5]), Vec3s(p[6], p[7], p[8])};
      out.geometry = std::make_shared<coal::TriangleP>(out.hull[0], out.hull[1], out.hull[2]);
      break;
    case Shape::Convex: {
      const size_t n = g.vertices.size() / 3;
      if (n < 4) throw bad("a convex needs at least 4 points");
      auto pts = std::make_shared<std::vector<Vec3s>>(n);
      for (size_t i = 0; i < n; ++i) (*pts)[i] = Vec3s(g.vertices[3 * i], g.vertices[3 * i + 1], g.vertices[3 * i + 2]);
      out.geometry.reset(coal::ConvexBase::convexHull(pts, (unsigned)n, false, nullptr));
      points();
      break;
    }
  }
  if (!out.geometry) {
    std::ostringstream os;
    os << "geometry " << index << ": unknown shape code " << (int)g.shape;
    throw bad(os.str());
  }
  out.geometry->computeLocalAABB();
  out.bv = visit_primitive(g.shape, [&](auto t) { return fit_shape_bv<typename decltype(t)::type>(*out.geometry); },
                           std::shared_ptr<const coal::OBBRSS>());
  return out;
}

// A capsule containing conv(P) ⊕ ball(r): axis along the points' principal direction; every
// point projects inside [smin, smax] on the axis and lies within the radius of it.
Capsule fit_capsule(const std::vector<Vec3s>& P, double r) {
  Vec3s c = Vec3s::Zero();
  for (const Vec3s& x : P) c += x;
  c /= (double)P.size();
  Matrix3s C = Matrix3s::Zero();
  for (const Vec3s& x : P) C += (x - c) * (x - c).transpose();
  Vec3s u = Vec3s::UnitX();
  if (P.size() > 1 && C.norm() > 0.0) {
    Eigen::SelfAdjointEigenSolver<Matrix3s> es(C);
    u = es.eigenvectors().col(2).normalized();
  }
  double smin = 0.0, smax = 0.0, perp = 0.0;
  bool first = true;
  for (const Vec3s& x : P) {
    const double s = (x - c).dot(u);
    const double d = ((x - c) - s * u).norm();
    if (first || s < smin) smin = s;
    if (first || s > smax) smax = s;
    first = false;
    if (d > perp) perp = d;
  }
  Capsule cap;
  cap.a = c + smin * u;
  cap.b = c + smax * u;
  cap.radius = perp + r + kRoundingSlack;  // and round up: it must contain, not nearly
  return cap;
}

// A front of at most `max_nodes` BVH nodes covering every triangle: split the node of largest
// bounding sphere until the front is that large (or only leaves are left). Spheres in the mesh
// frame: an OBB's centre and half-diagonal (every triangle of a node's subtree lies in its OBB).
std::vector<Body::FrontNode> bvh_front(const coal::BVHModel<coal::OBBRSS>& m, size_t max_nodes) {
  auto sphere = [&](int i) {
    const coal::OBB& o = m.getBV(i).bv.obb;
    return Body::FrontNode{i, o.To, o.extent.norm() + kRoundingSlack};
  };
  std::vector<Body::FrontNode> front = {sphere(0)};
  while (front.size() < max_nodes) {
    size_t best = front.size();
    for (size_t i = 0; i < front.size(); ++i)
      if (!m.getBV(front[i].bv).isLeaf() && (best == front.size() || front[i].radius > front[best].radius)) best = i;
    if (best == front.size()) break;
    const int node = front[best].bv;
    front[best] = sphere(m.getBV(node).leftChild());
    front.push_back(sphere(m.getBV(node).rightChild()));
  }
  return front;
}

}  // namespace

std::shared_ptr<const World> build_world(const std::vector<JointSpec>& joints,
                                         const std::vector<GeometrySpec>& geometries,
                                         const std::vector<BodySpec>& bodies,
                                         const std::vector<std::pair<int, int>>& pairs,
                                         double limit_tolerance) {
  auto w = std::make_shared<World>();
  w->joints.resize(joints.size() + 1);
  for (size_t i = 0; i < joints.size(); ++i) {
    const JointSpec& j = joints[i];
    if (j.parent < 0 || (size_t)j.parent > i) throw bad("joint " + j.name + ": parent must precede it");
    const pinocchio::SE3 M(j.R, j.t);
    // Unaligned axes are used as given, the bits of the Python world's Pinocchio model, so both
    // move the joint the same way; the Python face refuses a non-unit axis (models.check_joints),
    // and λ (motion.cpp) measures distances to a unit axis.
    if ((j.type == 3 || j.type == 7) && !(std::fabs(j.axis.norm() - 1.0) <= kAxisNormTolerance))
      throw bad("joint " + j.name + ": the axis of an unaligned joint must be a unit vector");
    const Eigen::VectorXd big = Eigen::VectorXd::Constant(1, 1e3);
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(1, j.lower), hi = Eigen::VectorXd::Constant(1, j.upper);
    JointInfo& info = w->joints[i + 1];
    info.revolute = j.type < 4;
    switch (j.type) {
      case 0: w->model.addJoint(j.parent, pinocchio::JointModelRX(), M, j.name, big, big, lo, hi); info.axis = Vec3s::UnitX(); break;
      case 1: w->model.addJoint(j.parent, pinocchio::JointModelRY(), M, j.name, big, big, lo, hi); info.axis = Vec3s::UnitY(); break;
      case 2: w->model.addJoint(j.parent, pinocchio::JointModelRZ(), M, j.name, big, big, lo, hi); info.axis = Vec3s::UnitZ(); break;
      case 3: info.axis = j.axis; w->model.addJoint(j.parent, pinocchio::JointModelRevoluteUnaligned(info.axis), M, j.name, big, big, lo, hi); break;
      case 4: w->model.addJoint(j.parent, pinocchio::JointModelPX(), M, j.name, big, big, lo, hi); info.axis = Vec3s::UnitX(); break;
      case 5: w->model.addJoint(j.parent, pinocchio::JointModelPY(), M, j.name, big, big, lo, hi); info.axis = Vec3s::UnitY(); break;
      case 6: w->model.addJoint(j.parent, pinocchio::JointModelPZ(), M, j.name, big, big, lo, hi); info.axis = Vec3s::UnitZ(); break;
      case 7: info.axis = j.axis; w->model.addJoint(j.parent, pinocchio::JointModelPrismaticUnaligned(info.axis), M, j.name, big, big, lo, hi); break;
      default: throw bad("joint " + j.name + ": unknown joint type code");
    }
    if (!(j.lower <= j.upper) || !std::isfinite(j.lower) || !std::isfinite(j.upper)) throw bad("joint " + j.name + ": bad limits");
    info.max_abs_q = std::max(std::fabs(j.lower), std::fabs(j.upper)) + limit_tolerance;
  }
  w->nq = w->model.nq;
  if (w->model.nv != w->model.nq) throw bad("only 1-DOF joints are supported");

  std::vector<Built> built(geometries.size());
  for (size_t i = 0; i < geometries.size(); ++i) built[i] = make_geometry(geometries[i], i);
  w->bodies.resize(bodies.size());
  w->static_tf.resize(bodies.size());
  w->static_cap.resize(2 * bodies.size());
  for (size_t i = 0; i < bodies.size(); ++i) {
    const BodySpec& s = bodies[i];
    Body& b = w->bodies[i];
    if (s.geometry < 0 || (size_t)s.geometry >= geometries.size()) throw bad("body " + s.name + ": bad geometry index");
    if (s.joint < 0 || s.joint >= (int)w->model.njoints) throw bad("body " + s.name + ": bad joint index");
    b.name = s.name;
    b.joint = s.joint;
    b.placement = Transform3s(s.R, s.t);
    const Built& geom = built[(size_t)s.geometry];
    b.shape = geometries[(size_t)s.geometry].shape;
    b.geometry = geom.geometry;
    b.shape_bv = geom.bv;
    b.hull_radius = geom.radius;
    for (const Vec3s& x : geom.hull) b.hull.push_back(s.R * x + s.t);
    b.capsule = fit_capsule(b.hull, b.hull_radius);
    if (b.joint != 0) {
      b.slot = (int)w->moving.size();
      w->moving.push_back((int)i);
    } else {
      // Static bodies hang on the universe: their joint-frame placement is the world one.
      w->static_tf[i] = b.placement;
      w->static_cap[2 * i] = b.capsule.a;
      w->static_cap[2 * i + 1] = b.capsule.b;
      if (b.shape == Shape::Mesh) {
        const auto& m = static_cast<const coal::BVHModel<coal::OBBRSS>&>(*b.geometry);
        if (m.num_tris > kFrontMinTriangles) {
          b.front = bvh_front(m, kFrontNodes);
          for (Body::FrontNode& f : b.front) f.center = b.placement.transform(f.center);
        }
      }
    }
  }
  w->pairs.resize(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    if (a < 0 || b < 0 || (size_t)a >= bodies.size() || (size_t)b >= bodies.size() || a == b)
      throw bad("bad collision pair");
    w->pairs[k].a = a;
    w->pairs[k].b = b;
    w->pair_of[((uint64_t)std::min(a, b) << 32) | (uint64_t)std::max(a, b)] = (int)k;
  }
  if (bodies.size() <= kDensePairBodies) {
    const size_t nb = bodies.size();
    w->pair_table.assign(nb * nb, -1);
    for (size_t k = 0; k < pairs.size(); ++k) {
      const size_t a = (size_t)pairs[k].first, b = (size_t)pairs[k].second;
      w->pair_table[a * nb + b] = w->pair_table[b * nb + a] = (int32_t)k;
    }
  }
  w->box_lo.assign(bodies.size(), Vec3s::Zero());
  w->box_hi.assign(bodies.size(), Vec3s::Zero());
  // Static bodies' world boxes: their hull's (b.hull is in the joint frame, here the world's),
  // rounded out.
  for (size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = w->bodies[i];
    if (b.slot >= 0) continue;
    Vec3s lo = Vec3s::Constant(kInf), hi = Vec3s::Constant(-kInf);
    for (const Vec3s& x : b.hull) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    w->box_lo[i] = lo - Vec3s::Constant(b.hull_radius + kRoundingSlack);
    w->box_hi[i] = hi + Vec3s::Constant(b.hull_radius + kRoundingSlack);
  }
  compute_lambda_weights(*w);
  return w;
}

// ---------------------------------------------------------------------- kinematics
Kinematics::Kinematics(const World& w) : w_(w), oMi_((size_t)w.model.njoints), q_(w.nq) {
  jdata_.reserve((size_t)w.model.njoints);
  for (int i = 0; i < (int)w.model.njoints; ++i) jdata_.push_back(w.model.joints[(size_t)i].createData());
}

void Kinematics::place(Point& p) {
  const pinocchio::Model& m = w_.model;
  for (int i = 0; i < w_.nq; ++i) q_[i] = p.q[(size_t)i];
  // pinocchio::forwardKinematics' zero-order pass (ForwardKinematicZeroStep), joint by joint.
  for (pinocchio::JointIndex i = 1; i < (pinocchio::JointIndex)m.njoints; ++i) {
    m.joints[i].calc(jdata_[i], q_);
    const pinocchio::SE3 liMi = m.jointPlacements[i] * jdata_[i].M();
    const pinocchio::JointIndex parent = m.parents[i];
    oMi_[i] = parent > 0 ? oMi_[parent] * liMi : liMi;
  }
  p.axis_o.resize((size_t)m.njoints);
  p.axis_u.resize((size_t)m.njoints);
  for (size_t j = 1; j < (size_t)m.njoints; ++j) {
    p.axis_o[j] = oMi_[j].translation();
    p.axis_u[j] = oMi_[j].rotation() * w_.joints[j].axis;
  }
  const size_t n = w_.moving.size();
  p.tf.resize(n);
  p.cap.resize(2 * n);
  for (size_t s = 0; s < n; ++s) {
    const Body& b = w_.bodies[(size_t)w_.moving[s]];
    const pinocchio::SE3& J = oMi_[(size_t)b.joint];
    const Matrix3s R = J.rotation() * b.placement.getRotation();
    const Vec3s t = J.rotation() * b.placement.getTranslation() + J.translation();
    p.tf[s] = Transform3s(R, t);
    p.cap[2 * s] = J.rotation() * b.capsule.a + J.translation();
    p.cap[2 * s + 1] = J.rotation() * b.capsule.b + J.translation();
  }
  p.axis_e.clear();  // local λ fills it on first use (motion.cpp)
  p.placed = true;
}

}  // namespace oe
