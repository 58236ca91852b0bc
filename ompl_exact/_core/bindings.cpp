// The compiled core's Python face (module ompl_exact._core). Argument checking and typed errors
// live in Python (ompl_exact/checker.py, path.py, _compiled.py); here: conversion, the GIL
// released around every check, KeyboardInterrupt polled between steps, CertificationFailure.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include "core.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using Array1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Array2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Array3 = nb::ndarray<const double, nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using Index2 = nb::ndarray<const int64_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

void raise_pending_signal() {
  nb::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw nb::python_error();
}

const double* vec(const Array1& a, int n, const char* what) {
  if ((int)a.shape(0) != n) throw std::invalid_argument(std::string(what) + ": wrong length");
  return a.data();
}

Eigen::Matrix3d mat3(const std::vector<double>& r) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = r[(size_t)(3 * i + j)];
  return R;
}

std::shared_ptr<const oe::World> make_world(
    const std::vector<std::tuple<int, int, std::vector<double>, std::vector<double>, std::vector<double>, double,
                                 double, std::string>>& joints,
    const std::vector<std::tuple<int, std::vector<double>, nb::object, nb::object>>& geometries,
    const std::vector<std::tuple<std::string, int, std::vector<double>, std::vector<double>, int>>& bodies,
    const Index2& pairs, double limit_tolerance) {
  std::vector<oe::JointSpec> js;
  for (const auto& j : joints) {
    oe::JointSpec s;
    s.parent = std::get<0>(j);
    s.type = std::get<1>(j);
    const auto& ax = std::get<2>(j);
    s.axis = oe::Vec3s(ax[0], ax[1], ax[2]);
    s.R = mat3(std::get<3>(j));
    const auto& t = std::get<4>(j);
    s.t = oe::Vec3s(t[0], t[1], t[2]);
    s.lower = std::get<5>(j);
    s.upper = std::get<6>(j);
    s.name = std::get<7>(j);
    js.push_back(s);
  }
  std::vector<oe::GeometrySpec> gs;
  for (const auto& g : geometries) {
    oe::GeometrySpec s;
    s.shape = (oe::Shape)std::get<0>(g);
    s.params = std::get<1>(g);
    if (!std::get<2>(g).is_none()) {
      auto V = nb::cast<Array2>(std::get<2>(g));
      s.vertices.assign(V.data(), V.data() + V.size());
    }
    if (!std::get<3>(g).is_none()) {
      auto F = nb::cast<Index2>(std::get<3>(g));
      s.triangles.assign(F.data(), F.data() + F.size());
    }
    gs.push_back(std::move(s));
  }
  std::vector<oe::BodySpec> bs;
  for (const auto& b : bodies) {
    oe::BodySpec s;
    s.name = std::get<0>(b);
    s.joint = std::get<1>(b);
    s.R = mat3(std::get<2>(b));
    const auto& t = std::get<3>(b);
    s.t = oe::Vec3s(t[0], t[1], t[2]);
    s.geometry = std::get<4>(b);
    bs.push_back(s);
  }
  std::vector<std::pair<int, int>> ps;
  for (size_t k = 0; k < pairs.shape(0); ++k) ps.emplace_back((int)pairs(k, 0), (int)pairs(k, 1));
  nb::gil_scoped_release nogil;  // building BVHs of large meshes takes a while
  return oe::build_world(js, gs, bs, ps, limit_tolerance);
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "ompl-exact's compiled certifier (see ompl_exact/_core/core.hpp)";
  oe::signal_hook = &raise_pending_signal;
  nb::exception<oe::CertificationFailure>(m, "CertificationFailure", PyExc_RuntimeError);
  // Every numeric constant of core.hpp, under its Python name (tests/test_constants.py compares
  // them with ompl_exact/constants.py and lists those only the core has).
  m.attr("MIN_MARGIN") = oe::kMinMargin;
  m.attr("ROUNDING_SLACK") = oe::kRoundingSlack;
  m.attr("UNSET_BOUND") = oe::kUnsetBound;
  m.attr("GJK_TOLERANCE") = oe::kGjkTolerance;
  m.attr("GJK_MAX_ITERATIONS") = oe::kGjkMaxIterations;
  m.attr("GJK_RETRY_FACTOR") = oe::kGjkRetryFactor;
  m.attr("MAX_UNBOUNDED_PER_CHECK") = oe::kMaxUnboundedPerCheck;
  m.attr("COVER_SLACK") = oe::kCoverSlack;
  m.attr("MAX_DEPTH") = oe::kMaxDepth;
  m.attr("PARALLEL_TOLERANCE") = oe::kParallelTolerance;
  m.attr("AXIS_NORM_TOLERANCE") = oe::kAxisNormTolerance;
  m.attr("DEFAULT_BREAK_DISTANCE") = oe::kDefaultBreakDistance;
  m.attr("DEFAULT_PROBE_DEPTH") = oe::kDefaultProbeDepth;
  m.attr("SWEEP_MIN_PAIRS") = oe::kSweepMinPairs;
  m.attr("DENSE_PAIR_BODIES") = oe::kDensePairBodies;
  m.attr("FRONT_MIN_TRIANGLES") = oe::kFrontMinTriangles;
  m.attr("FRONT_NODES") = oe::kFrontNodes;
  m.attr("CACHE_BUDGET") = oe::kCacheBudget;
  m.def("request_settings", []() {
    coal::CollisionRequest r;
    oe::configure_request(r);
    nb::dict d;
    d["gjk_initial_guess"] = (int)r.gjk_initial_guess;
    d["gjk_variant"] = (int)r.gjk_variant;
    d["gjk_convergence_criterion"] = (int)r.gjk_convergence_criterion;
    d["gjk_convergence_criterion_type"] = (int)r.gjk_convergence_criterion_type;
    d["gjk_tolerance"] = (double)r.gjk_tolerance;
    d["gjk_max_iterations"] = (int)r.gjk_max_iterations;
    d["enable_contact"] = r.enable_contact;
    d["num_max_contacts"] = (int)r.num_max_contacts;
    return d;
  }, "the coal request settings of every η and static query (configure_request, distance.cpp)");

  nb::class_<oe::World>(m, "World")
      .def_prop_ro("nq", [](const oe::World& w) { return w.nq; })
      .def_prop_ro("n_pairs", [](const oe::World& w) { return (int)w.pairs.size(); })
      .def_prop_ro("n_bodies", [](const oe::World& w) { return (int)w.bodies.size(); })
      .def("pair_weights", [](const oe::World& w, int k) {
        if (k < 0 || (size_t)k >= w.pairs.size()) throw std::out_of_range("pair index");
        std::vector<double> out((size_t)w.model.nv, 0.0);
        const oe::Pair& p = w.pairs[(size_t)k];
        for (int i = p.w_begin; i < p.w_end; ++i) out[(size_t)w.w_dof[(size_t)i]] = w.w_val[(size_t)i];
        return out;
      }, "k"_a, "λ weights of pair k (nv,): λ = w·|Δq| [m]")
      .def("capsule", [](const oe::World& w, int g) {
        if (g < 0 || (size_t)g >= w.bodies.size()) throw std::out_of_range("body index");
        const oe::Capsule& c = w.bodies[(size_t)g].capsule;
        return std::make_tuple(std::vector<double>{c.a[0], c.a[1], c.a[2]}, std::vector<double>{c.b[0], c.b[1], c.b[2]}, c.radius);
      }, "g"_a, "body g's container in its joint frame: (a, b, radius) [m]");
  m.def("build_world", &make_world, "joints"_a, "geometries"_a, "bodies"_a, "pairs"_a, "limit_tolerance"_a);

  nb::class_<oe::Config>(m, "Config")
      .def(nb::init<>())
      .def_rw("margin", &oe::Config::margin)
      .def_rw("strict2", &oe::Config::strict2)
      .def_rw("break_distance", &oe::Config::break_distance)
      .def_rw("probe_depth", &oe::Config::probe_depth)
      .def_rw("probe_spacing", &oe::Config::probe_spacing)
      .def_rw("cache_size", &oe::Config::cache_size)
      .def_rw("gjk_max_iterations", &oe::Config::gjk_max_iterations)
      .def_rw("use_capsules", &oe::Config::use_capsules)
      .def_rw("use_fronts", &oe::Config::use_fronts)
      .def_rw("use_sweep", &oe::Config::use_sweep)
      .def_rw("record", &oe::Config::record)
      .def_rw("max_pair_queries", &oe::Config::max_pair_queries)
      .def_rw("max_seconds", &oe::Config::max_seconds)
      .def_rw("segment_lambda", &oe::Config::segment_lambda);

  nb::class_<oe::Stats>(m, "Stats")
      .def_ro("pair_queries", &oe::Stats::pair_queries)
      .def_ro("capsule_bounds", &oe::Stats::capsule_bounds)
      .def_ro("fk_evaluations", &oe::Stats::fk_evaluations)
      .def_ro("points", &oe::Stats::points)
      .def_ro("probes", &oe::Stats::probes)
      .def_ro("unbounded", &oe::Stats::unbounded)
      .def_ro("max_depth", &oe::Stats::max_depth);
  nb::class_<oe::Witness>(m, "Witness")
      .def_ro("t", &oe::Witness::t)
      .def_ro("q", &oe::Witness::q)
      .def_ro("pair", &oe::Witness::pair)
      .def_ro("distance_bound", &oe::Witness::distance_bound);
  nb::class_<oe::SegmentOutcome>(m, "SegmentOutcome")
      .def_ro("free", &oe::SegmentOutcome::free)
      .def_ro("inconclusive", &oe::SegmentOutcome::inconclusive)
      .def_ro("t_free", &oe::SegmentOutcome::t_free)
      .def_ro("witness", &oe::SegmentOutcome::witness)
      .def_ro("clearance", &oe::SegmentOutcome::clearance)
      .def_ro("stats", &oe::SegmentOutcome::stats);
  nb::class_<oe::LastFreeOutcome>(m, "LastFreeOutcome")
      .def_ro("has_free", &oe::LastFreeOutcome::has_free)
      .def_ro("t_free", &oe::LastFreeOutcome::t_free)
      .def_ro("has_collision", &oe::LastFreeOutcome::has_collision)
      .def_ro("witness", &oe::LastFreeOutcome::witness)
      .def_prop_ro("covers", [](const oe::LastFreeOutcome& o) {
        // (n, 8) float64 rows: pair, ta, tb, lam, ref_t, ref_len, eta_a, eta_b
        std::vector<std::array<double, 8>> rows;
        for (const oe::Cover& c : o.covers) rows.push_back({(double)c.k, c.ta, c.tb, c.lam, c.ref_t, c.ref_len, c.eta_a, c.eta_b});
        return rows;
      })
      .def_ro("stats", &oe::LastFreeOutcome::stats);
  nb::class_<oe::PathOutcome>(m, "PathOutcome")
      .def_ro("free", &oe::PathOutcome::free)
      .def_ro("inconclusive", &oe::PathOutcome::inconclusive)
      .def_ro("t_free", &oe::PathOutcome::t_free)
      .def_ro("clearance", &oe::PathOutcome::clearance)
      .def_ro("segment", &oe::PathOutcome::segment)
      .def_ro("witness", &oe::PathOutcome::witness)
      .def_ro("status", &oe::PathOutcome::status)
      .def_ro("reused", &oe::PathOutcome::reused)
      .def_prop_ro("covers", [](const oe::PathOutcome& o) {
        // per segment: (n, 8) float64: pair, ta, tb, lam, ref_t, ref_len, eta_a, eta_b
        std::vector<std::vector<std::array<double, 8>>> out;
        for (const auto& seg : o.covers) {
          std::vector<std::array<double, 8>> rows;
          for (const oe::Cover& c : seg) rows.push_back({(double)c.k, c.ta, c.tb, c.lam, c.ref_t, c.ref_len, c.eta_a, c.eta_b});
          out.push_back(std::move(rows));
        }
        return out;
      })
      .def_ro("stats", &oe::PathOutcome::stats);

  nb::class_<oe::Engine>(m, "Engine")
      .def(nb::init<std::shared_ptr<const oe::World>, std::shared_ptr<const oe::Config>>(), "world"_a, "config"_a)
      .def("check_segment", [](oe::Engine& e, const Array1& qa, const Array1& qb, int nq) {
        const double* a = vec(qa, nq, "qa");
        const double* b = vec(qb, nq, "qb");
        nb::gil_scoped_release nogil;
        return e.check_segment(a, b);
      }, "qa"_a, "qb"_a, "nq"_a)
      .def("last_free", [](oe::Engine& e, const Array1& qa, const Array1& qb, int nq, double tol) {
        const double* a = vec(qa, nq, "qa");
        const double* b = vec(qb, nq, "qb");
        nb::gil_scoped_release nogil;
        return e.last_free(a, b, tol);
      }, "qa"_a, "qb"_a, "nq"_a, "tolerance"_a)
      .def("check_path", [](oe::Engine& e, const Array2& qs) {
        const double* q = qs.data();
        const int n = (int)qs.shape(0);
        nb::gil_scoped_release nogil;
        return e.check_path(q, n);
      }, "qs"_a)
      .def("static_check", [](oe::Engine& e, const Array1& q, int nq) {
        const double* a = vec(q, nq, "q");
        nb::gil_scoped_release nogil;
        return e.static_check(a);
      }, "q"_a, "nq"_a)
      .def("static_free", [](oe::Engine& e, const Array1& q, int nq) {
        const double* a = vec(q, nq, "q");
        nb::gil_scoped_release nogil;
        return e.static_free(a);
      }, "q"_a, "nq"_a)
      .def("eta_all", [](oe::Engine& e, const Array1& q, int nq, double need) {
        return e.eta_all(vec(q, nq, "q"), need);
      }, "q"_a, "nq"_a, "need"_a)
      .def("placements", [](oe::Engine& e, const Array1& q, int nq) { return e.placements(vec(q, nq, "q")); },
           "q"_a, "nq"_a)
      .def("clear_cache", &oe::Engine::clear_cache)
      .def("inject_fault", &oe::Engine::inject_fault, "n"_a)
      .def_prop_ro("totals", [](const oe::Engine& e) { return e.totals(); })
      .def_prop_ro("cached_segments", &oe::Engine::cached_segments)
      .def_prop_ro("cached_vertices", &oe::Engine::cached_vertices)
      .def_prop_ro("cache_hits", &oe::Engine::cache_hits);

  // The Python layer's fast path for validating configurations (world.validate_path): true when
  // every entry of q (n × nq) is a number within [lower_j, upper_j] for its column j (NaN fails
  // both comparisons). ~1 µs where numpy's comparisons took ~13 µs on a 2 × 40 array. False on
  // any mismatch in shape too: the Python layer then checks entry by entry to name the bad value.
  m.def("within_limits", [](const Array2& q, const Array1& lower, const Array1& upper) {
    const size_t n = q.shape(1);
    if (lower.shape(0) != n || upper.shape(0) != n) return false;
    const double* p = q.data();
    const double* lo = lower.data();
    const double* hi = upper.data();
    for (size_t i = 0; i < q.shape(0); ++i, p += n)
      for (size_t j = 0; j < n; ++j)
        if (!(p[j] >= lo[j] && p[j] <= hi[j])) return false;
    return true;
  }, "q"_a, "lower"_a, "upper"_a);
  m.def("check_many", [](std::shared_ptr<const oe::World> w, std::shared_ptr<const oe::Config> c, const Array3& qs,
                         int threads) {
    if ((int)qs.shape(1) != 2 || (int)qs.shape(2) != w->nq) throw std::invalid_argument("segments must be (n, 2, nq)");
    std::vector<double> copy(qs.data(), qs.data() + qs.size());
    const int n = (int)qs.shape(0);
    nb::gil_scoped_release nogil;
    return oe::check_many(w, c, copy, n, threads);
  }, "world"_a, "config"_a, "segments"_a, "threads"_a);
  m.def("check_paths", [](std::shared_ptr<const oe::World> w, std::shared_ptr<const oe::Config> c, const Array2& qs,
                          const std::vector<int64_t>& offsets, int threads) {
    if ((int)qs.shape(1) != w->nq) throw std::invalid_argument("vertices must be (m, nq)");
    if (offsets.empty() || offsets.front() != 0 || offsets.back() != (int64_t)qs.shape(0))
      throw std::invalid_argument("offsets must run from 0 to the number of vertices");
    for (size_t i = 1; i < offsets.size(); ++i)
      if (offsets[i] <= offsets[i - 1]) throw std::invalid_argument("every path needs at least one vertex");
    std::vector<double> copy(qs.data(), qs.data() + qs.size());
    nb::gil_scoped_release nogil;
    return oe::check_paths(w, c, copy, offsets, threads);
  }, "world"_a, "config"_a, "vertices"_a, "offsets"_a, "threads"_a);
}
