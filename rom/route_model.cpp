// Offline construction and online evaluation of one route's reduced model (see route_model.hpp).
#include "aqueous/rom/route_model.hpp"

#include "aqueous/rom/modal_truncation.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/la/sparse_solver.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>

namespace aqueous::rom {
namespace {

double relative_difference(const SparseMatrix& A, const SparseMatrix& B) {
  if (A.rows() != B.rows() || A.cols() != B.cols()) return std::numeric_limits<double>::infinity();
  const double scale = A.norm();
  return scale > 0.0 ? (A - B).norm() / scale : (A - B).norm();
}

bool same_flow(const Eigen::VectorXd& a, double D, AdvectionForm form, const ReferenceFlow& ref) {
  return form == ref.form && a.size() == ref.velocity_coefficients.size() &&
         (a - ref.velocity_coefficients).norm() <= 1e-12 * std::max(1.0, ref.velocity_coefficients.norm()) &&
         std::abs(D - ref.diffusivity_m2_s) <= 1e-12 * std::abs(ref.diffusivity_m2_s);
}

std::vector<double> trapezoid(const std::vector<double>& t) { return trapezoid_weights(t); }

std::string number(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

}  // namespace

double coefficient_of_variation(const std::vector<double>& q) {
  if (q.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double mean = std::accumulate(q.begin(), q.end(), 0.0) / static_cast<double>(q.size());
  if (mean == 0.0) return std::numeric_limits<double>::quiet_NaN();
  double var = 0.0;
  for (double v : q) var += (v - mean) * (v - mean);
  return std::sqrt(var / static_cast<double>(q.size())) / mean;
}

RouteModel build_route_model(Route route, const Eigen::MatrixXd& basis, const FullOrderOperators& ops,
                             const RouteSources& sources, const BuildOptions& options) {
  ops.check();
  if (basis.rows() != ops.n_dofs() || basis.cols() == 0)
    throw InputError("reduced model: basis of " + std::to_string(basis.rows()) + " x " + std::to_string(basis.cols()) +
                     " for " + std::to_string(ops.n_dofs()) + " dofs");
  const double ortho = orthonormality_error(basis, ops.mass);
  if (ortho > 1e-8) throw InputError("reduced model: basis is not M-orthonormal (error " + number(ortho) + ")");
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
      m.injection_radius_m = sources.injection_radius_m;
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
      if (enrichment.empty() || !same_flow(f.velocity_coefficients, f.diffusivity_m2_s, f.form, enrichment_flow)) {
        enrichment = make_injection_enrichment(ops, f);
        enrichment_flow = f;
      }
      m.enrichment = enrichment;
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

// ---------------------------------------------------------------------------------------------
struct RouteEvaluator::FlowCache {
  Eigen::VectorXd a;
  double D = 0.0;
  AdvectionForm form = AdvectionForm::conservative;
  std::unique_ptr<LtiPropagator> propagator;
  Eigen::MatrixXd functionals;   ///< rows: fluid, outputs (in zeta coordinates)
  Eigen::VectorXd cleared_p;     ///< A_r^-T q_r
  Eigen::VectorXd created_p;     ///< A_r^-T d_r
  Eigen::VectorXd cleared_zeta, created_zeta;  ///< (M_r^T p) in zeta coordinates
  Eigen::VectorXd cleared_mass_p, created_mass_p;  ///< M_r^T p (acts on a0)
  ResidualForm residual;
  bool has_residual = false;
  Eigen::MatrixXd Mr, Ar;        ///< reduced M_eff, A at this flow (injection enrichment)
  GramContraction gram;          ///< (injection enrichment, with the residual)
  double gamma = 0.0;
  bool reference = true;
};

RouteEvaluator::RouteEvaluator(const RouteModel& model, const MeshData* mesh, const SparseMatrix* mass)
    : model_(&model) {
  if (model.route == Route::injection) {
    if (!mesh || !mass) throw InputError("injection reduced model: needs the mesh and mass matrix of the ROM file");
    injection_ = std::make_unique<InjectionProjector>(*mesh, *mass, model.basis, model.injection_radius_m);
    if (!model.enrichment.empty()) {
      enrichment_ = &model.enrichment;
      if (!model.enrichment.prepared) {
        own_enrichment_ = std::make_unique<InjectionEnrichment>(model.enrichment);
        own_enrichment_->prepare(model.basis, *mass);
        enrichment_ = own_enrichment_.get();
      }
    }
  }
  // the per-flow part at the trained flow now, so that the first query costs what every later one does
  if (model.rank() > 0 && model.reference.velocity_coefficients.size() > 0) flow(Query{});
}
RouteEvaluator::~RouteEvaluator() = default;
RouteEvaluator::RouteEvaluator(RouteEvaluator&&) noexcept = default;
RouteEvaluator& RouteEvaluator::operator=(RouteEvaluator&&) noexcept = default;

const RouteEvaluator::FlowCache& RouteEvaluator::flow(const Query& q) {
  const RouteModel& m = *model_;
  const Eigen::VectorXd a = q.velocity_coefficients.value_or(m.reference.velocity_coefficients);
  const double D = q.diffusivity_m2_s.value_or(m.reference.diffusivity_m2_s);
  const AdvectionForm form = q.form.value_or(m.reference.form);
  if (cache_ && cache_->form == form && cache_->D == D && cache_->a.size() == a.size() && cache_->a == a) return *cache_;
  auto c = std::make_unique<FlowCache>();
  c->a = a;
  c->D = D;
  c->form = form;
  const Eigen::MatrixXd Mr = m.reduced.effective_mass();
  const Eigen::MatrixXd Ar = m.reduced.system_matrix(a, D, form);
  c->propagator = std::make_unique<LtiPropagator>(Mr, Ar);
  if (enrichment_) c->Mr = Mr, c->Ar = Ar;
  const Eigen::MatrixXd& T = c->propagator->coordinate_map();
  c->functionals.resize(1 + static_cast<Eigen::Index>(m.outputs.size()), m.rank());
  c->functionals.row(0) = (T.transpose() * m.reduced.fluid).transpose();
  for (std::size_t j = 0; j < m.outputs.size(); ++j)
    c->functionals.row(1 + static_cast<Eigen::Index>(j)) = (T.transpose() * m.outputs[j].weights).transpose();
  const Eigen::VectorXd qr = m.reduced.outflow_functional(a), dr = m.reduced.created_functional(a, form);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Ar.transpose());
  const bool invertible = lu.rcond() > 1e-15;
  auto solve = [&](const Eigen::VectorXd& w) -> Eigen::VectorXd {
    if (w.norm() == 0.0) return Eigen::VectorXd::Zero(w.size());
    if (!invertible) throw SolverError("reduced stiffness matrix is singular: cleared mass needs an outlet");
    return lu.solve(w);
  };
  c->cleared_p = solve(qr);
  c->created_p = solve(dr);
  c->cleared_mass_p = Mr.transpose() * c->cleared_p;
  c->created_mass_p = Mr.transpose() * c->created_p;
  c->cleared_zeta = T.transpose() * c->cleared_mass_p;
  c->created_zeta = T.transpose() * c->created_mass_p;
  c->reference = same_flow(a, D, form, m.reference);
  const EstimatorData& e = m.estimator;
  if (e.gram.size() > 0) {
    const Eigen::MatrixXd Mr_inv = Mr.inverse();
    const Eigen::VectorXd theta = affine_coefficients(a, D, form);
    c->residual = ResidualForm(e, theta, c->propagator->rate_matrix(), Mr_inv, m.source_reduced, T);
    c->has_residual = true;
    if (enrichment_) c->gram = contract_gram(e, theta);
    c->gamma = e.stability_s;
    if (!c->reference && e.reduced_stability_s > 0.0) {
      // scale the full-order constant by the reduced one's change (heuristic, docs/rom.md)
      const Eigen::VectorXd sv = Ar.jacobiSvd().singularValues();
      const double gr = sv(sv.size() - 1) > 0.0 ? 1.0 / sv(sv.size() - 1) : std::numeric_limits<double>::infinity();
      c->gamma = e.stability_s * gr / e.reduced_stability_s;
    }
  }
  cache_ = std::move(c);
  return *cache_;
}

namespace {
/// An injection point outside the box of the training locations (no warning without training runs).
bool outside_injection_box(const TrainedRange& tr, const Eigen::Vector3d& x_m) {
  return tr.n_runs > 0 && ((x_m - tr.location_min_m).minCoeff() < 0.0 || (tr.location_max_m - x_m).minCoeff() < 0.0);
}

/// Indices into m.outputs of the CV outputs.
std::vector<int> cv_indices(const RouteModel& m) {
  std::vector<int> out;
  for (const std::string& name : m.cv_outputs)
    for (std::size_t j = 0; j < m.outputs.size(); ++j)
      if (m.outputs[j].name == name) out.push_back(static_cast<int>(j));
  return out;
}

/// Fluid, retention, cleared mass and the outputs from the output adjoint (output_adjoint.hpp),
/// in place of the POD model's.
void take_adjoint_outputs(QueryResult& res, const OutputAdjoint& adjoint, const AdjointOutputs& dual, double dose) {
  res.adjoint_outputs = true;
  const std::size_t N = res.times_s.size();
  const int jf = adjoint.index_of("fluid");
  if (jf >= 0)
    for (std::size_t n = 0; n < N; ++n) {
      res.fluid[n] = dual.value(jf, static_cast<Eigen::Index>(n));
      res.retention[n] = res.fluid[n] / dose;
      res.cleared[n] = dose - res.fluid[n] + res.created[n];  // mass balance (no source)
    }
  for (OutputSeries& s : res.outputs) {
    const int j = adjoint.index_of(s.name);
    if (j < 0) continue;
    const double vol = adjoint.volumes_m3[j];
    for (std::size_t n = 0; n < N; ++n) {
      s.value[n] = dual.value(j, static_cast<Eigen::Index>(n));
      s.mean[n] = s.value[n] / vol;
    }
  }
}

/// The adjoint's truncation bounds in place of the Cauchy-Schwarz bounds of the outputs.
void take_adjoint_bounds(QueryResult& res, const OutputAdjoint& adjoint, const AdjointOutputs& dual, double dose) {
  const std::size_t N = res.times_s.size();
  res.retention_error.resize(N), res.cleared_error.resize(N);
  const int jf = adjoint.index_of("fluid");
  for (std::size_t n = 0; n < N && jf >= 0; ++n) {
    res.retention_error[n] = dual.bound(jf, static_cast<Eigen::Index>(n)) / dose;
    res.cleared_error[n] = res.retention_error[n];
  }
  for (OutputSeries& s : res.outputs) {
    const int j = adjoint.index_of(s.name);
    s.mean_error.resize(N);
    for (std::size_t n = 0; n < N && j >= 0; ++n)
      s.mean_error[n] = dual.bound(j, static_cast<Eigen::Index>(n)) / adjoint.volumes_m3[j];
  }
}

/// CV of the cv outputs' means at each time.
void set_cv(QueryResult& res, const std::vector<int>& cv_index) {
  res.cv.resize(res.times_s.size());
  for (std::size_t n = 0; n < res.times_s.size(); ++n) {
    std::vector<double> means;
    for (int j : cv_index) means.push_back(res.outputs[j].mean[n]);
    res.cv[n] = coefficient_of_variation(means);
  }
}

/// |dCV| <= (|dsigma| + CV |dmu|) / (mu - |dmu|), |dsigma| <= |dQ|_2 / sqrt(nq), |dmu| <= sum dQ / nq
void set_cv_bounds(QueryResult& res, const std::vector<int>& cv_index) {
  const std::size_t N = res.times_s.size();
  res.cv_error.assign(N, std::numeric_limits<double>::quiet_NaN());
  if (cv_index.empty()) return;
  const double nq = static_cast<double>(cv_index.size());
  for (std::size_t n = 0; n < N; ++n) {
    double mu = 0.0, sum_d = 0.0, sum_d2 = 0.0;
    for (int j : cv_index) {
      mu += res.outputs[j].mean[n] / nq;
      sum_d += res.outputs[j].mean_error[n];
      sum_d2 += res.outputs[j].mean_error[n] * res.outputs[j].mean_error[n];
    }
    const double dmu = sum_d / nq, dsigma = std::sqrt(sum_d2 / nq);
    if (!std::isfinite(res.cv[n])) continue;  // CV undefined (no drug yet)
    res.cv_error[n] = mu - dmu > 0.0 ? (dsigma + std::abs(res.cv[n]) * dmu) / (mu - dmu)
                                     : std::numeric_limits<double>::infinity();
  }
}
}  // namespace

/// Outputs-only injection query (Query::field false): the outputs and their bounds from the
/// output adjoint alone, as the full query gives them; no trajectory, no field estimate.
QueryResult RouteEvaluator::evaluate_adjoint_outputs(const Query& q, std::chrono::steady_clock::time_point start) {
  const RouteModel& m = *model_;
  QueryResult res;
  const InjectionProjector::Result ic = injection_->project(q.location_m, q.dose, false);
  if (outside_injection_box(m.trained, q.location_m))
    res.warnings.push_back("injection location outside the box of the training locations");
  const std::size_t N = q.times_s.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  res.times_s = q.times_s;
  res.fluid.resize(N), res.retention.resize(N), res.cleared.resize(N);
  res.in_source.assign(N, 0.0);
  res.created.assign(N, 0.0);  // conservative form (checked by the caller)
  for (const auto& o : m.outputs) {
    OutputSeries s;
    s.name = o.name;
    s.value.resize(N), s.mean.resize(N);
    res.outputs.push_back(std::move(s));
  }
  const AdjointOutputs dual = evaluate_output_adjoint(m.dual, ic.dofs, ic.values);
  take_adjoint_outputs(res, m.dual, dual, q.dose);
  const std::vector<int> cv_index = cv_indices(m);
  set_cv(res, cv_index);
  res.mass_balance_error = 0.0;  // fluid + cleared = dose by construction
  res.initial_error = nan;       // no a0: the field is not computed
  if (q.estimate) {
    res.estimated = true;
    take_adjoint_bounds(res, m.dual, dual, q.dose);
    set_cv_bounds(res, cv_index);
    res.field_l2_norm = res.field_l2_error = res.relative_field_error = nan;
  }
  res.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

QueryResult RouteEvaluator::evaluate(const Query& q) {
  const auto start = std::chrono::steady_clock::now();
  const RouteModel& m = *model_;
  if (!(q.dose > 0.0) || !std::isfinite(q.dose)) throw InputError("dose must be positive, got " + number(q.dose));
  if (q.times_s.empty()) throw InputError("query: no output times");
  for (std::size_t n = 0; n < q.times_s.size(); ++n)
    if (!(q.times_s[n] >= 0.0) || !std::isfinite(q.times_s[n]) || (n > 0 && !(q.times_s[n] > q.times_s[n - 1])))
      throw InputError("query: output times must be >= 0 and increase strictly");
  if (q.velocity_coefficients && q.velocity_coefficients->size() != m.reduced.n_velocity_terms())
    throw InputError("query: " + std::to_string(q.velocity_coefficients->size()) + " velocity coefficients for " +
                     std::to_string(m.reduced.n_velocity_terms()) + " flow terms");
  if (q.diffusivity_m2_s && !(*q.diffusivity_m2_s > 0.0)) throw InputError("query: diffusivity must be positive");
  QueryResult res;
  const TrainedRange& tr = m.trained;
  // sources
  Eigen::VectorXd a0 = Eigen::VectorXd::Zero(m.rank());
  std::vector<ReducedRelease> releases;
  Eigen::VectorXd weights;  // source weights l (N_s)
  double rate = 0.0;
  InjectionProjector::Result ic;
  if (m.route == Route::injection && !q.field && !m.dual.empty() && m.dual.matches_times(q.times_s)) {
    const FlowCache& fc = flow(q);
    bool all = m.dual.index_of("fluid") >= 0;
    for (const auto& o : m.outputs) all = all && m.dual.index_of(o.name) >= 0;
    if (fc.reference && fc.form == AdvectionForm::conservative && all) return evaluate_adjoint_outputs(q, start);
  }
  if (m.route == Route::injection) {
    ic = injection_->project(q.location_m, q.dose);
    a0 = ic.reduced;
    res.initial_error = std::sqrt(std::max(0.0, ic.norm_squared - a0.squaredNorm()));
    if (outside_injection_box(tr, q.location_m))
      res.warnings.push_back("injection location outside the box of the training locations");
  } else {
    if (!(q.timescale_s > 0.0) || !std::isfinite(q.timescale_s))
      throw InputError("timescale_s must be positive, got " + number(q.timescale_s));
    rate = 1.0 / q.timescale_s;
    ReducedRelease rel;
    rel.rate_1_s = rate;
    rel.initial_mass = q.dose;
    if (m.route == Route::lens) {
      rel.load = m.source_reduced.col(0);
      weights = Eigen::VectorXd::Ones(1);
    } else {
      const InterpolationStencil st = cubic_stencil(m.source_angles_deg, q.location_deg, "location (implant angle, deg)");
      rel.load = Eigen::VectorXd::Zero(m.rank());
      weights = Eigen::VectorXd::Zero(m.source_reduced.cols());
      for (int k = 0; k < st.n; ++k) {
        rel.load += st.weight[k] * m.source_reduced.col(st.index[k]);
        weights(st.index[k]) = st.weight[k];
      }
      if (tr.n_runs > 0 && (q.location_deg < tr.location_min_deg || q.location_deg > tr.location_max_deg))
        res.warnings.push_back("implant angle " + number(q.location_deg) + " deg outside the trained range [" +
                               number(tr.location_min_deg) + ", " + number(tr.location_max_deg) + "]");
    }
    releases.push_back(rel);
    if (tr.n_runs > 0 && (q.timescale_s < tr.timescale_min_s * (1 - 1e-12) || q.timescale_s > tr.timescale_max_s * (1 + 1e-12)))
      res.warnings.push_back("timescale " + number(q.timescale_s) + " s outside the trained range [" +
                             number(tr.timescale_min_s) + ", " + number(tr.timescale_max_s) + "]");
  }
  const FlowCache& fc = flow(q);
  if (!fc.reference) res.warnings.push_back("flow or diffusivity differs from the reference the model was trained at");

  const std::vector<double>& t = q.times_s;
  const Eigen::Index N = static_cast<Eigen::Index>(t.size());
  res.times_s = t;
  const Eigen::MatrixXd zeta = fc.propagator->coordinates(a0, releases, t);
  const Eigen::MatrixXd Y = fc.functionals * zeta;  // fluid and outputs
  res.fluid.resize(N);
  res.retention.resize(N);
  res.cleared.resize(N);
  res.in_source.assign(N, 0.0);
  res.created.resize(N);
  const double cleared_b = releases.empty() ? 0.0 : fc.cleared_p.dot(releases[0].load);
  const double created_b = releases.empty() ? 0.0 : fc.created_p.dot(releases[0].load);
  const double cleared_a0 = fc.cleared_mass_p.dot(a0), created_a0 = fc.created_mass_p.dot(a0);
  for (Eigen::Index n = 0; n < N; ++n) {
    const double released = releases.empty() ? 0.0 : q.dose * -std::expm1(-rate * t[n]);
    res.fluid[n] = Y(0, n);
    res.retention[n] = Y(0, n) / q.dose;
    res.cleared[n] = cleared_b * released - (fc.cleared_zeta.dot(zeta.col(n)) - cleared_a0);
    res.created[n] = created_b * released - (fc.created_zeta.dot(zeta.col(n)) - created_a0);
    if (!releases.empty()) res.in_source[n] = q.dose * std::exp(-rate * t[n]);
    res.mass_balance_error = std::max(
        res.mass_balance_error, std::abs(res.fluid[n] + res.cleared[n] + res.in_source[n] - res.created[n] - q.dose) / q.dose);
  }
  std::vector<int> cv_index;
  for (std::size_t j = 0; j < m.outputs.size(); ++j) {
    OutputSeries s;
    s.name = m.outputs[j].name;
    s.value.resize(N);
    s.mean.resize(N);
    const double vol = m.outputs[j].volume_m3;
    for (Eigen::Index n = 0; n < N; ++n) {
      s.value[n] = Y(1 + static_cast<Eigen::Index>(j), n);
      s.mean[n] = vol > 0.0 ? s.value[n] / vol : std::numeric_limits<double>::quiet_NaN();
    }
    res.outputs.push_back(std::move(s));
  }
  for (const std::string& name : m.cv_outputs)
    for (std::size_t j = 0; j < m.outputs.size(); ++j)
      if (m.outputs[j].name == name) cv_index.push_back(static_cast<int>(j));
  // injection at the reference flow and the trained times: fluid and outputs exactly
  // from the output adjoint (output_adjoint.hpp) instead of the POD model
  AdjointOutputs dual;
  if (m.route == Route::injection && !m.dual.empty() && fc.reference && m.dual.matches_times(t)) {
    dual = evaluate_output_adjoint(m.dual, ic.dofs, ic.values);
    take_adjoint_outputs(res, m.dual, dual, q.dose);
  }
  // injection at the reference flow: the field in span(Phi, c0) (injection_enrichment.hpp)
  EnrichedSolution enr;
  if (q.enrich_field && m.route == Route::injection && !enrichment_)
    res.warnings.push_back("field enrichment requested but the model has no enrichment data (retrain): plain field");
  else if (q.enrich_field && m.route == Route::injection && !fc.reference)
    res.warnings.push_back("field enrichment is available at the trained flow only: plain field");
  if (q.enrich_field && m.route == Route::injection && enrichment_ && fc.reference && res.initial_error > 1e-10 * std::sqrt(ic.norm_squared)) {
    enr = solve_enriched_injection(*enrichment_, fc.Mr, fc.Ar, ic.dofs, ic.values, q.enrichment_vectors, t,
                                   q.estimate && fc.has_residual ? &fc.gram : nullptr);
    res.enriched = true;
    res.initial_error = 0.0;  // c0 is in the enriched space
  }
  set_cv(res, cv_index);

  // injection: the state at t = 0 is the bolus itself, known exactly, so the field shows it
  // rather than its projection Phi a0 (the t = 0 term would otherwise dominate the field
  // error of an unseen point, docs/rom.md); the Galerkin trajectory for t > 0 is unchanged
  res.exact_initial = m.route == Route::injection && !res.enriched && t[0] == 0.0;
  // ... and from t_1 on the trajectory starts from the exact projection a(t_1) = Phi^T M c(t_1),
  // a local sum over c0's support with the adjoint of the basis coefficients (handover): the
  // bolus' passage in [0, t_1] is what the basis represents worst (docs/rom.md)
  Eigen::MatrixXd zeta_h;       // handover trajectory at t_1, t_2, ... (propagator coordinates)
  std::vector<double> t_from_1;  // t_n - t_1, n >= 1
  double a1_bound = 0.0;         // ||a(t_1) error||_2 from the adjoint's truncation
  if (q.handover_coefficients && q.handover_coefficients->size() != m.rank())
    throw InputError("query: handover coefficients of size " + std::to_string(q.handover_coefficients->size()) +
                     " for rank " + std::to_string(m.rank()));
  // the handover time is the adjoint's last (files before 2026-12-18 also hold t_0 = 0)
  const bool adjoint_handover = !m.handover.empty() && N >= 2 &&
                                std::abs(m.handover.times_s.back() - t[1]) <= 1e-9 * t[1] &&
                                static_cast<int>(m.handover.names.size()) == m.rank();
  // (only the field and its estimate use it: a query for the outputs alone skips it)
  if (res.exact_initial && fc.reference && N >= 2 && (q.handover_coefficients || adjoint_handover) &&
      (q.estimate || q.keep_states)) {
    Eigen::VectorXd a1;
    if (q.handover_coefficients) {
      a1 = *q.handover_coefficients;
    } else {
      const AdjointOutputs h = evaluate_output_adjoint(m.handover, ic.dofs, ic.values);
      a1 = h.value.rightCols(1);
      a1_bound = h.bound.rightCols(1).norm();
    }
    t_from_1.assign(t.begin() + 1, t.end());
    for (double& s : t_from_1) s -= t[1];
    zeta_h = fc.propagator->coordinates(a1, {}, t_from_1);
    res.handover = true;
  }

  // error estimate
  const std::vector<double> w = trapezoid(t);
  Eigen::MatrixXd A;  // a(t_n), only when needed (r^2 per time)
  // (the field norm only scales the field estimate: an outputs-only query skips it)
  if ((q.field && q.estimate && fc.has_residual) || q.keep_states) {
    // a = V_R zeta, skipping the modes decayed below 1e-12 of a column (modal_truncation.hpp)
    const auto states = [&](const Eigen::MatrixXd& z) {
      return truncated_product(fc.propagator->coordinate_map(), fc.propagator->coordinate_map_column_norms(), z, 1e-12).value;
    };
    if (res.enriched) {
      A = enr.phi_coefficients;
    } else if (res.handover) {
      A.resize(m.rank(), N);
      A.col(0) = fc.propagator->coordinate_map() * zeta.col(0);
      A.rightCols(N - 1) = states(zeta_h);
    } else {
      A = states(zeta);
    }
    double norm2 = 0.0;
    for (Eigen::Index n = 0; n < N; ++n)
      norm2 += w[n] * (res.enriched ? enr.norm_squared(n)
                                    : (n == 0 && res.exact_initial ? ic.norm_squared : A.col(n).squaredNorm()));
    res.field_l2_norm = std::sqrt(norm2);
  }
  if (q.estimate && fc.has_residual) {
    res.estimated = true;
    const EstimatorData& e = m.estimator;
    Eigen::VectorXd km = Eigen::VectorXd::Zero(N);
    for (Eigen::Index n = 0; n < N; ++n) km(n) = releases.empty() ? 0.0 : rate * q.dose * std::exp(-rate * t[n]);
    // with a handover, Phi a0's trajectory holds for [t_0, t_1] only: its residual is needed there only
    const Eigen::Index n_a0 = res.handover ? 2 : N;
    const std::vector<double> t_a0(t.begin(), t.begin() + n_a0);
    Eigen::VectorXd rho = res.enriched ? enr.residual_bound
                                       : fc.residual.norms(zeta.leftCols(n_a0), km.head(n_a0), weights);
    res.residual_norm.assign(rho.data(), rho.data() + n_a0);
    if (m.route == Route::implant) rho += source_interpolation_error(e, m.source_angles_deg, q.location_deg) * km;
    // the uncalibrated Delta of the field shown; the calibration sharpens the field estimate
    // only, the output bounds below use Delta (a calibrated one fell below the lens CV error, docs/rom.md)
    Eigen::VectorXd delta = propagate_error(t_a0, rho, fc.gamma, res.initial_error);
    if (res.handover) {
      // e(t_1) = c(t_1) - Phi a(t_1): at most the error of Phi a0's trajectory at t_1 (the M-projection
      // is the best approximation) plus the adjoint's truncation; then propagated with the handover
      // trajectory's own residual
      const Eigen::VectorXd rho_h = fc.residual.norms(zeta_h, Eigen::VectorXd::Zero(N - 1), weights);
      const Eigen::VectorXd delta_h = propagate_error(t_from_1, rho_h, fc.gamma, delta(1) + a1_bound);
      rho = (Eigen::VectorXd(N) << rho(0), rho_h).finished();
      delta = (Eigen::VectorXd(N) << delta(0), delta_h).finished();
      res.residual_norm.assign(rho.data(), rho.data() + N);
    }
    // each estimator has its own leave-one-out calibration (route_model.hpp leave_one_out)
    const double cal = res.enriched ? e.enriched_calibration : e.calibration;
    Eigen::VectorXd field_delta = cal * delta;
    if (res.exact_initial) field_delta(0) = 0.0;
    res.stability_s = fc.gamma;
    res.field_error.assign(field_delta.data(), field_delta.data() + N);
    double err2 = 0.0;
    for (Eigen::Index n = 0; n < N; ++n) err2 += w[n] * field_delta(n) * field_delta(n);
    res.field_l2_error = std::sqrt(err2);
    res.relative_field_error = res.field_l2_norm > 0.0 ? res.field_l2_error / res.field_l2_norm : 0.0;
    if (!q.field && !q.keep_states) res.field_l2_norm = res.relative_field_error = std::numeric_limits<double>::quiet_NaN();
    res.retention_error.resize(N);
    res.cleared_error.resize(N);
    const bool balanced = fc.form == AdvectionForm::conservative && res.mass_balance_error < 1e-8 && fc.reference;
    double integral = 0.0;
    for (Eigen::Index n = 0; n < N; ++n) {
      if (n > 0) integral += 0.5 * (t[n] - t[n - 1]) * (delta(n) + delta(n - 1));
      else integral = t[0] * delta(0);
      // |w.e| <= ||w|| ||e||; with an exact reduced mass balance (conservative form, 1 in span Phi)
      // the fluid error is minus the cleared error, bounded by ||q|| int ||e|| as well
      res.retention_error[n] = e.fluid_dual_norm * delta(n) / q.dose;
      if (balanced) res.retention_error[n] = std::min(res.retention_error[n], e.outflow_dual_norm * integral / q.dose);
      res.cleared_error[n] = e.outflow_dual_norm * integral / q.dose;
    }
    for (std::size_t j = 0; j < m.outputs.size(); ++j) {
      const double vol = m.outputs[j].volume_m3;
      const double dn = j < static_cast<std::size_t>(e.output_dual_norms.size()) ? e.output_dual_norms(j) : 0.0;
      res.outputs[j].mean_error.resize(N);
      for (Eigen::Index n = 0; n < N; ++n)
        res.outputs[j].mean_error[n] = vol > 0.0 ? dn * delta(n) / vol : std::numeric_limits<double>::quiet_NaN();
    }
    if (res.adjoint_outputs) take_adjoint_bounds(res, m.dual, dual, q.dose);
    set_cv_bounds(res, cv_index);
  }
  if (q.keep_states) {
    res.states = A;
    if (res.exact_initial) {
      res.states.col(0).setZero();
      res.initial_dofs = ic.dofs;
      res.initial_values = ic.values;
    }
    if (res.enriched) {
      res.enrichment_dofs = enr.dofs;
      res.enrichment_values = enr.vectors;
    }
  }
  if (res.enriched) res.enrichment_coefficients = enr.coefficients;
  res.modal = res.enriched ? enr.modal : fc.propagator->modal();
  res.eigenvector_condition = res.enriched ? enr.eigenvector_condition : fc.propagator->eigenvector_condition();
  res.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

Eigen::MatrixXd RouteEvaluator::reconstruct(const QueryResult& result) const {
  if (result.states.cols() == 0) throw InputError("reconstruct: the query did not keep its states (keep_states)");
  return reconstruct_field(*model_, result);
}

Eigen::MatrixXd reconstruct_field(const RouteModel& model, const QueryResult& result) {
  Eigen::MatrixXd c = model.basis * result.states;
  if (result.enriched)
    for (std::size_t m = 0; m < result.enrichment_dofs.size(); ++m)
      c.row(result.enrichment_dofs[m]).noalias() +=
          result.enrichment_values.row(static_cast<Eigen::Index>(m)) * result.enrichment_coefficients;
  if (result.exact_initial)
    for (std::size_t m = 0; m < result.initial_dofs.size(); ++m)
      c(result.initial_dofs[m], 0) += result.initial_values(static_cast<Eigen::Index>(m));
  return c;
}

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
