// Offline construction of a route's reduced model (see route_training.hpp).
#include "aqueous/rom/offline/route_training.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/la/sparse_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace aqueous::rom {
namespace {

double relative_difference(const SparseMatrix& A, const SparseMatrix& B) {
  if (A.rows() != B.rows() || A.cols() != B.cols()) return std::numeric_limits<double>::infinity();
  const double scale = A.norm();
  return scale > 0.0 ? (A - B).norm() / scale : (A - B).norm();
}

}  // namespace

RouteModel build_route_model(Route route, const Eigen::MatrixXd& basis, const FullOrderOperators& ops,
                             const RouteSources& sources, const BuildOptions& options) {
  ops.check();
  if (basis.rows() != ops.n_dofs() || basis.cols() == 0)
    throw InputError("reduced model: basis of " + std::to_string(basis.rows()) + " x " + std::to_string(basis.cols()) +
                     " for " + std::to_string(ops.n_dofs()) + " dofs");
  const double ortho = orthonormality_error(basis, ops.mass);
  if (ortho > 1e-8) throw InputError("reduced model: basis is not M-orthonormal (error " + std::to_string(ortho) + ")");
  if (options.reference.velocity_coefficients.size() != ops.n_velocity_terms())
    throw InputError("reduced model: reference flow has " +
                     std::to_string(options.reference.velocity_coefficients.size()) + " coefficients for " +
                     std::to_string(ops.n_velocity_terms()) + " flow terms");
  RouteModel m;
  m.route = route;
  m.basis = basis;
  m.reduced = project(ops, basis);
  m.reference = options.reference;
  m.cv_outputs = options.cv_outputs;
  for (const OutputFunctional& f : options.outputs) {
    if (f.weights.size() != ops.n_dofs()) throw InputError("output '" + f.name + "': weights of the wrong size");
    m.outputs.push_back({f.name, basis.transpose() * f.weights, f.volume_m3});
  }
  for (const std::string& name : m.cv_outputs) {
    const bool found = std::any_of(m.outputs.begin(), m.outputs.end(), [&](const ReducedOutput& o) { return o.name == name; });
    if (!found && !m.outputs.empty()) throw InputError("cv output '" + name + "' is not among the output functionals");
  }
  if (m.outputs.empty()) m.cv_outputs.clear();

  EstimatorInput est;
  est.ops = &ops;
  est.basis = &m.basis;
  est.reference = options.reference;
  est.outputs = options.outputs;
  est.inner_product_length_m = options.estimator_length_m;
  switch (route) {
    case Route::injection:
      if (!(sources.injection_radius_m > 0.0)) throw InputError("injection: radius must be positive");
      m.injection.emplace().radius_m = sources.injection_radius_m;
      m.source_reduced.resize(m.rank(), 0);
      break;
    case Route::lens:
      if (sources.lens_distribution.size() != ops.n_dofs()) throw InputError("lens: source distribution missing or of the wrong size");
      est.sources = sources.lens_distribution;
      m.source_reduced = basis.transpose() * sources.lens_distribution;
      break;
    case Route::implant: {
      const std::vector<double>& g = sources.implant_angles_deg;
      if (g.size() < 2 || !sources.implant_distribution)
        throw InputError("implant: the reduced model needs an angle grid (>= 2 points) and the source function");
      for (std::size_t k = 0; k + 1 < g.size(); ++k)
        if (!(g[k + 1] > g[k])) throw InputError("implant: angle grid must increase strictly");
      m.source_angles_deg = g;
      const bool cached = sources.implant_grid.cols() == static_cast<Eigen::Index>(g.size()) &&
                          sources.implant_grid.rows() == ops.n_dofs() &&
                          sources.implant_midpoints.cols() == static_cast<Eigen::Index>(g.size() - 1);
      if (cached) {
        est.sources = sources.implant_grid;
      } else {
        est.sources.resize(ops.n_dofs(), static_cast<Eigen::Index>(g.size()));
        for (std::size_t k = 0; k < g.size(); ++k)
          est.sources.col(static_cast<Eigen::Index>(k)) = sources.implant_distribution(g[k]);
      }
      est.source_grid = g;
      m.source_reduced = basis.transpose() * est.sources;
      if (options.estimator) {
        for (std::size_t k = 0; k + 1 < g.size(); ++k) est.midpoint_grid.push_back(0.5 * (g[k] + g[k + 1]));
        if (cached) {
          est.midpoint_sources = sources.implant_midpoints;
        } else {
          est.midpoint_sources.resize(ops.n_dofs(), static_cast<Eigen::Index>(g.size() - 1));
          for (std::size_t k = 0; k + 1 < g.size(); ++k)
            est.midpoint_sources.col(static_cast<Eigen::Index>(k)) = sources.implant_distribution(est.midpoint_grid[k]);
        }
      }
      break;
    }
  }
  if (options.estimator) m.estimator = build_estimator(est);
  return m;
}

void precompute_implant_sources(RouteSources& s) {
  const std::vector<double>& g = s.implant_angles_deg;
  if (!s.implant_distribution || g.empty()) throw InputError("implant: no source function or angle grid to precompute");
  const Eigen::VectorXd first = s.implant_distribution(g[0]);
  s.implant_grid.resize(first.size(), static_cast<Eigen::Index>(g.size()));
  s.implant_grid.col(0) = first;
  for (std::size_t k = 1; k < g.size(); ++k) s.implant_grid.col(static_cast<Eigen::Index>(k)) = s.implant_distribution(g[k]);
  s.implant_midpoints.resize(first.size(), static_cast<Eigen::Index>(g.size()) - 1);
  for (std::size_t k = 0; k + 1 < g.size(); ++k)
    s.implant_midpoints.col(static_cast<Eigen::Index>(k)) = s.implant_distribution(0.5 * (g[k] + g[k + 1]));
}

namespace {
/// train_route on a subset of the route's runs (the store view leave_one_out needs).
RouteModel train_on_runs(const SnapshotStore& store, const std::vector<int>& runs, Route route,
                         const FullOrderOperators& ops, const RouteSources& sources, const TrainOptions& options);
}  // namespace

RouteModel train_route(const SnapshotStore& store, Route route, const FullOrderOperators& ops,
                       const RouteSources& sources, const TrainOptions& options) {
  const std::vector<int> runs = store.runs_of(route);
  if (runs.empty()) throw InputError(std::string("train: no snapshot run of route ") + std::string(to_string(route)));
  return train_on_runs(store, runs, route, ops, sources, options);
}

Calibration leave_one_out(const SnapshotStore& store, Route route, const FullOrderOperators& ops,
                          const RouteSources& sources_in, const TrainOptions& options, double target, int max_runs) {
  const std::vector<int> runs = store.runs_of(route);
  if (runs.size() < 2) throw InputError("leave_one_out: the route needs at least two runs");
  RouteSources sources = sources_in;
  if (route == Route::implant && sources.implant_grid.cols() == 0) precompute_implant_sources(sources);
  Calibration cal;
  const MeshData* mesh = store.has_mesh() ? &store.mesh() : nullptr;
  const int n = max_runs > 0 ? std::min<int>(max_runs, static_cast<int>(runs.size())) : static_cast<int>(runs.size());
  InjectionEnrichment enrichment;  // for the enriched query; assembled again only if the reference flow changes
  ReferenceFlow enrichment_flow;
  for (int k = 0; k < n; ++k) {
    std::vector<int> others = runs;
    others.erase(others.begin() + k);
    RouteModel m = train_on_runs(store, others, route, ops, sources, options);
    if (route == Route::injection) {
      const ReferenceFlow& f = m.reference;
      if (enrichment.empty() || !same_flow(f, enrichment_flow)) {
        enrichment = make_injection_enrichment(ops, f);
        enrichment_flow = f;
      }
      m.injection->enrichment = enrichment;
    }
    const SnapshotRun& run = store.run(runs[k]);
    RouteEvaluator ev(m, mesh, &store.mass());
    Query q;
    q.timescale_s = run.timescale_s;
    q.location_deg = run.location_deg;
    q.location_m = run.location_m;
    q.dose = run.dose;
    q.velocity_coefficients = run.velocity_coefficients;
    q.diffusivity_m2_s = run.diffusivity_m2_s;
    q.times_s = run.times_s;
    q.keep_states = true;
    if (route == Route::injection && options.injection_handover && run.concentration.cols() >= 2)
      q.handover_coefficients = m.basis.transpose() * (store.mass() * run.concentration.col(1));
    const QueryResult res = ev.evaluate(q);
    const TrueError te = true_error(m, res, run.concentration, store.mass(), run.dose);
    if (route == Route::injection) {  // the enriched field's estimator, on the same left-out run
      q.enrich_field = true;
      const QueryResult re = ev.evaluate(q);
      const TrueError tre = true_error(m, re, run.concentration, store.mass(), run.dose);
      cal.enriched_true_errors.push_back(tre.relative_field_error);
      cal.enriched_estimates.push_back(re.relative_field_error);
      cal.enriched_effectivities.push_back(tre.relative_field_error > 0.0 ? re.relative_field_error / tre.relative_field_error
                                                                          : std::numeric_limits<double>::infinity());
    }
    cal.runs.push_back(runs[k]);
    cal.true_errors.push_back(te.relative_field_error);
    cal.estimates.push_back(res.relative_field_error);
    cal.effectivities.push_back(te.relative_field_error > 0.0 ? res.relative_field_error / te.relative_field_error
                                                              : std::numeric_limits<double>::infinity());
  }
  const double min_eff = *std::min_element(cal.effectivities.begin(), cal.effectivities.end());
  cal.factor = std::isfinite(min_eff) && min_eff > 0.0 ? target / min_eff : 1.0;
  if (!cal.enriched_effectivities.empty()) {
    const double e = *std::min_element(cal.enriched_effectivities.begin(), cal.enriched_effectivities.end());
    cal.enriched_factor = std::isfinite(e) && e > 0.0 ? target / e : 1.0;
  }
  return cal;
}

namespace {
RouteModel train_on_runs(const SnapshotStore& store, const std::vector<int>& runs, Route route,
                         const FullOrderOperators& ops, const RouteSources& sources_in, const TrainOptions& options) {
  if (store.n_dofs() != ops.n_dofs() || relative_difference(store.mass(), ops.mass) > 1e-10)
    throw InputError("train: the full-order operators' mass matrix differs from the snapshots' (other mesh or degree?)");
  const Eigen::MatrixXd S = store.weighted_snapshots(runs, options.weighting, options.time_weights);
  BuildOptions build = options.build;
  const SnapshotRun& first = store.run(runs.front());
  if (build.reference.velocity_coefficients.size() == 0) {
    build.reference.velocity_coefficients = first.velocity_coefficients;
    build.reference.diffusivity_m2_s = first.diffusivity_m2_s;
    build.reference.form = first.form;
  }
  RouteSources sources = sources_in;
  if (route == Route::implant && sources.implant_grid.cols() == 0) precompute_implant_sources(sources);
  std::vector<Eigen::VectorXd> prescribed;
  if (options.prescribe_constant) prescribed.push_back(Eigen::VectorXd::Ones(ops.n_dofs()));
  // source responses: early M_eff^-1 s and quasi-steady A_ref^-1 s of every source vector
  Eigen::MatrixXd src;
  if (route == Route::lens && sources.lens_distribution.size() == ops.n_dofs()) src = sources.lens_distribution;
  if (route == Route::implant) src = sources.implant_grid;
  if (options.prescribe_source_response && src.cols() > 0) {
    const la::LuSolver lu_m(ops.effective_mass());
    const la::LuSolver lu_a(ops.system_matrix(build.reference.velocity_coefficients,
                                              build.reference.diffusivity_m2_s, build.reference.form));
    Eigen::MatrixXd R(ops.n_dofs(), 2 * src.cols());
    for (Eigen::Index g = 0; g < src.cols(); ++g) {
      R.col(2 * g) = lu_m.solve(src.col(g));
      R.col(2 * g + 1) = lu_a.solve(src.col(g));
    }
    for (Eigen::Index k = 0; k < R.cols(); ++k) {
      const double norm = std::sqrt(R.col(k).dot(ops.mass * R.col(k)));
      if (norm > 0.0) R.col(k) /= norm;
    }
    PodOptions compress;
    compress.energy_tolerance = options.pod.energy_tolerance;
    const PodResult responses = pod(R, ops.mass, compress);
    for (Eigen::Index k = 0; k < responses.basis.cols(); ++k) prescribed.push_back(responses.basis.col(k));
  }
  if (const Eigen::MatrixXd& T = sources.injection_transient_modes; route == Route::injection && T.cols() > 0) {
    if (T.rows() != ops.n_dofs())
      throw InputError("train: the injection transient modes do not match the mesh (" + std::to_string(T.rows()) +
                       " rows, " + std::to_string(ops.n_dofs()) + " dofs)");
    for (Eigen::Index k = 0; k < T.cols(); ++k) prescribed.push_back(T.col(k));
  }
  Eigen::MatrixXd P(ops.n_dofs(), static_cast<Eigen::Index>(prescribed.size()));
  for (std::size_t k = 0; k < prescribed.size(); ++k) P.col(static_cast<Eigen::Index>(k)) = prescribed[k];
  const PodResult pod_result = pod(S, ops.mass, options.pod, P);

  RouteModel m = build_route_model(route, pod_result.basis, ops, sources, build);
  m.pod.energy_tolerance = options.pod.energy_tolerance;
  m.pod.max_rank = options.pod.max_rank;
  m.pod.n_prescribed = pod_result.n_prescribed;
  m.pod.n_snapshots = static_cast<int>(S.cols());
  m.pod.singular_values = pod_result.singular_values;
  m.pod.total_energy = pod_result.total_energy;
  m.pod.discarded_energy = pod_result.discarded_energy;
  TrainedRange& tr = m.trained;
  tr.n_runs = static_cast<int>(runs.size());
  tr.timescale_min_s = tr.location_min_deg = tr.dose_min = std::numeric_limits<double>::infinity();
  tr.timescale_max_s = tr.location_max_deg = tr.dose_max = -std::numeric_limits<double>::infinity();
  tr.location_min_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  tr.location_max_m = -tr.location_min_m;
  for (int j : runs) {
    const SnapshotRun& r = store.run(j);
    m.snapshot_files.push_back(r.path.string());
    tr.dose_min = std::min(tr.dose_min, r.dose);
    tr.dose_max = std::max(tr.dose_max, r.dose);
    if (route != Route::injection) {
      tr.timescale_min_s = std::min(tr.timescale_min_s, r.timescale_s);
      tr.timescale_max_s = std::max(tr.timescale_max_s, r.timescale_s);
    }
    if (r.has_location_deg) {
      tr.location_min_deg = std::min(tr.location_min_deg, r.location_deg);
      tr.location_max_deg = std::max(tr.location_max_deg, r.location_deg);
    }
    if (r.has_location_m) {
      tr.location_min_m = tr.location_min_m.cwiseMin(r.location_m);
      tr.location_max_m = tr.location_max_m.cwiseMax(r.location_m);
    }
  }
  if (route == Route::injection) tr.timescale_min_s = tr.timescale_max_s = 0.0;
  if (route != Route::implant) tr.location_min_deg = tr.location_max_deg = 0.0;
  if (route != Route::injection) tr.location_min_m = tr.location_max_m = Eigen::Vector3d::Zero();
  return m;
}
}  // namespace

TrueError true_error(const RouteModel& model, const QueryResult& result, const Eigen::MatrixXd& full,
                     const SparseMatrix& mass, double dose, const std::vector<OutputFunctional>& cv_functionals) {
  const Eigen::Index N = static_cast<Eigen::Index>(result.times_s.size());
  if (full.cols() != N || full.rows() != model.n_dofs() || result.states.cols() != N)
    throw InputError("true_error: full-order states must match the query times, and the query must keep its states");
  TrueError te;
  const std::vector<double> w = trapezoid_weights(result.times_s);
  const Eigen::MatrixXd E = full - reconstruct_field(model, result);
  const Eigen::MatrixXd ME = mass * E, MC = mass * full;
  const Eigen::VectorXd Mone = mass * Eigen::VectorXd::Ones(mass.rows());
  double e2 = 0.0, c2 = 0.0;
  te.field_error.resize(N);
  for (Eigen::Index n = 0; n < N; ++n) {
    const double en = E.col(n).dot(ME.col(n)), cn = full.col(n).dot(MC.col(n));
    te.field_error[n] = std::sqrt(std::max(0.0, en));
    e2 += w[n] * en;
    c2 += w[n] * cn;
    te.max_retention_error = std::max(te.max_retention_error, std::abs(Mone.dot(full.col(n)) / dose - result.retention[n]));
    if (!cv_functionals.empty()) {
      std::vector<double> means;
      for (const OutputFunctional& f : cv_functionals) means.push_back(f.weights.dot(full.col(n)) / f.volume_m3);
      const double cv = coefficient_of_variation(means);
      if (std::isfinite(cv) && std::isfinite(result.cv[n])) te.max_cv_error = std::max(te.max_cv_error, std::abs(cv - result.cv[n]));
    }
  }
  te.field_l2_error = std::sqrt(e2);
  te.field_l2_norm = std::sqrt(c2);
  te.relative_field_error = c2 > 0.0 ? te.field_l2_error / te.field_l2_norm : 0.0;
  return te;
}

}  // namespace aqueous::rom
