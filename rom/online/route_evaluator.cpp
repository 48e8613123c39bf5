// Online evaluation of a route's reduced model (see route_evaluator.hpp).
#include "aqueous/rom/online/route_evaluator.hpp"

#include "aqueous/la/dense_kernels.hpp"
#include "aqueous/rom/online/modal_truncation.hpp"
#include "aqueous/rom/storage/snapshot_store.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>

namespace aqueous::rom {
namespace {

/// Relative share of a column below which decayed modes are left out of the field shown
/// (modal_truncation.hpp); far below any error the estimates report.
constexpr double kFieldTruncation = 1e-12;

/// The online bolus: the Gaussian on the vertices within 4.5 R (sources.hpp), where it falls to
/// e^-20 ~ 2e-9. Its tail beyond holds ~3e-9 of the dose (coarse eye), and its M-norm bound
/// goes into the estimates (they change in the third digit at most); the local sums of a query
/// then read 2-3 times fewer rows than over the 6 R support. At 4 R the tail's bound would
/// already raise the CV bound fourfold.
constexpr double kBolusCoreRadii = 4.5;

/// a0 where it serves the estimate of [t_0, t_1] only (InjectionPlan): the bolus on 3 R, whose
/// distance to the full bolus (~6e-4 of its norm, coarse eye) adds to a projection error of
/// 10-20 %, from a sum over 5-10 times fewer vertices.
constexpr double kInitialProjectionCoreRadii = 3.0;

/// The hand-over's sum a(t_1) = Phi^T M S c0 on the bolus within 3.5 R: its distance to the full
/// bolus (~3e-5 of its norm, coarse eye) joins a(t_1)'s bound, which then starts a propagated
/// error of ~10 % of the norm; the field it gives moves by less than that distance. The
/// output adjoint keeps the 4.5 R core, whose error bounds are 4-5 orders tighter.
constexpr double kHandoverCoreRadii = 3.5;

std::vector<double> trapezoid(const std::vector<double>& t) { return trapezoid_weights(t); }

/// The step of a uniform grid (relative 1e-12), 0 if the grid is not uniform or has fewer than 2 times.
double uniform_step(const std::vector<double>& s) {
  if (s.size() < 2 || !(s[1] > s[0])) return 0.0;
  const double h = s[1] - s[0];
  for (std::size_t n = 1; n < s.size(); ++n)
    if (std::abs((s[n] - s[n - 1]) - h) > 1e-12 * std::max(h, std::abs(s[n]))) return 0.0;
  return h;
}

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

/// The per-flow part: the reduced modes, output functionals and residual form at one (a, D, form).
struct detail::EvaluatorFlow {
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
  /// the free decay's sum of V_R^T V_R over a uniform grid (LtiPropagator::free_decay_sum), for
  /// the hand-over trajectory's field norm: built with the flow for the trained output times
  /// (a few ms, so the queries on them do not pay it), rebuilt for a query on another grid
  struct FieldDecaySum {
    double h = 0.0;
    int steps = 0;
    Eigen::MatrixXd S;
    void build(const LtiPropagator& p, double step, int n_steps) {
      const Eigen::MatrixXd& V = p.coordinate_map();
      S = p.free_decay_sum(V.transpose() * V, step, n_steps);
      h = step;
      steps = n_steps;
    }
  };
  mutable FieldDecaySum field_decay_sum;
  /// The hand-over's a(t_1) = diag(vol) C_1^T U^T c0 (output_adjoint.hpp, C_1 the columns of
  /// t_1), taken to modal coordinates with it: z(t_1) = V^-1 a(t_1) = H_z (U^T c0), H_z r x r_d.
  /// One product per query instead of two; at the reference flow on the modal path only.
  Eigen::MatrixXd handover_to_modal;
};

RouteEvaluator::RouteEvaluator(const RouteModel& model, const MeshData* mesh, const SparseMatrix* mass)
    : model_(&model) {
  if (model.route == Route::injection) {
    if (!model.injection) throw InputError("injection reduced model: the model has no injection data (bolus radius)");
    if (!mesh || !mass) throw InputError("injection reduced model: needs the mesh and mass matrix of the ROM file");
    injection_ =
        std::make_unique<InjectionProjector>(*mesh, *mass, model.basis, model.injection->radius_m, kBolusCoreRadii);
    if (!model.injection->enrichment.empty()) {
      enrichment_ = &model.injection->enrichment;
      if (!model.injection->enrichment.prepared) {
        own_enrichment_ = std::make_unique<InjectionEnrichment>(model.injection->enrichment);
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

const detail::EvaluatorFlow& RouteEvaluator::flow(const Query& q) {
  const RouteModel& m = *model_;
  const Eigen::VectorXd a = q.velocity_coefficients.value_or(m.reference.velocity_coefficients);
  const double D = q.diffusivity_m2_s.value_or(m.reference.diffusivity_m2_s);
  const AdvectionForm form = q.form.value_or(m.reference.form);
  if (cache_ && cache_->form == form && cache_->D == D && cache_->a.size() == a.size() && cache_->a == a) return *cache_;
  auto c = std::make_unique<detail::EvaluatorFlow>();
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
  // the hand-over trajectory runs on the trained output times from t_1 on (t_n - t_1)
  if (m.injection && !m.injection->handover.empty() && m.injection->dual.times_s.size() >= 4 &&
      c->propagator->modal()) {
    const std::vector<double>& t = m.injection->dual.times_s;
    std::vector<double> from_1(t.begin() + 1, t.end());
    for (double& s : from_1) s -= t[1];
    const double h = uniform_step(from_1);
    if (h > 0.0) c->field_decay_sum.build(*c->propagator, h, static_cast<int>(from_1.size()));
  }
  if (m.injection && !m.injection->handover.empty() && c->reference && c->propagator->modal()) {
    const OutputAdjoint& ho = m.injection->handover;
    const Eigen::Index n_out = static_cast<Eigen::Index>(ho.names.size()), n_t = ho.n_times();
    if (n_out == m.rank()) {
      Eigen::MatrixXd C1(ho.rank(), n_out);  // diag(vol) C_1^T, transposed
      for (Eigen::Index j = 0; j < n_out; ++j)
        C1.col(j) = ho.volumes_m3[static_cast<std::size_t>(j)] * ho.coefficients.col(j * n_t + n_t - 1);
      c->handover_to_modal = c->propagator->to_modal() * C1.transpose();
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

/// The adjoint's truncation bounds in place of the Cauchy-Schwarz bounds of the outputs, plus
/// what the bolus' tail beyond its core can change: |int_j S d| <= sqrt(vol_j) ||d||_M with
/// ||d||_M <= bolus_tail_norm (sources.hpp), S contractive in the M-norm as the field estimate assumes.
void take_adjoint_bounds(QueryResult& res, const OutputAdjoint& adjoint, const AdjointOutputs& dual, double dose,
                         double bolus_tail_norm) {
  const std::size_t N = res.times_s.size();
  res.retention_error.resize(N), res.cleared_error.resize(N);
  const int jf = adjoint.index_of("fluid");
  for (std::size_t n = 0; n < N && jf >= 0; ++n) {
    res.retention_error[n] =
        (dual.bound(jf, static_cast<Eigen::Index>(n)) + std::sqrt(adjoint.volumes_m3[jf]) * bolus_tail_norm) / dose;
    res.cleared_error[n] = res.retention_error[n];
  }
  for (OutputSeries& s : res.outputs) {
    const int j = adjoint.index_of(s.name);
    s.mean_error.resize(N);
    for (std::size_t n = 0; n < N && j >= 0; ++n)
      s.mean_error[n] = (dual.bound(j, static_cast<Eigen::Index>(n)) + std::sqrt(adjoint.volumes_m3[j]) * bolus_tail_norm) /
                        adjoint.volumes_m3[j];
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
  const AdjointOutputs dual = evaluate_output_adjoint(m.injection->dual, ic.dofs, ic.values);
  take_adjoint_outputs(res, m.injection->dual, dual, q.dose);
  const std::vector<int> cv_index = cv_indices(m);
  set_cv(res, cv_index);
  res.mass_balance_error = 0.0;  // fluid + cleared = dose by construction
  res.initial_error = nan;       // no a0: the field is not computed
  if (q.estimate) {
    res.estimated = true;
    take_adjoint_bounds(res, m.injection->dual, dual, q.dose, ic.tail_norm);
    set_cv_bounds(res, cv_index);
    res.field_l2_norm = res.field_l2_error = res.relative_field_error = nan;
  }
  res.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

namespace {
using Flow = detail::EvaluatorFlow;

/// The reduced model conserves mass to round-off (the constant is in span Phi; the released and
/// cleared amounts are exact functionals of the trajectory), so a balance error above
/// kMassBalanceWarning of the dose means the model's operators and sources disagree, e.g. a
/// rom.h5 edited by hand or written by a different build: the numbers are then not to be trusted.
void warn_if_unbalanced(QueryResult& res) {
  if (!(res.mass_balance_error > kMassBalanceWarning)) return;
  char msg[200];
  std::snprintf(msg, sizeof msg,
                "mass balance off by %.3g of the dose (more than %.0e): the model's operators and sources "
                "disagree (a damaged or edited model file?); do not trust these outputs",
                res.mass_balance_error, kMassBalanceWarning);
  res.warnings.push_back(msg);
}

/// Sizes, signs and ordering of a query's numbers.
void check_query(const RouteModel& m, const Query& q) {
  if (!(q.dose > 0.0) || !std::isfinite(q.dose)) throw InputError("dose must be positive, got " + number(q.dose));
  if (q.times_s.empty()) throw InputError("query: no output times");
  for (std::size_t n = 0; n < q.times_s.size(); ++n)
    if (!(q.times_s[n] >= 0.0) || !std::isfinite(q.times_s[n]) || (n > 0 && !(q.times_s[n] > q.times_s[n - 1])))
      throw InputError("query: output times must be >= 0 and increase strictly");
  if (q.velocity_coefficients && q.velocity_coefficients->size() != m.reduced.n_velocity_terms())
    throw InputError("query: " + std::to_string(q.velocity_coefficients->size()) + " velocity coefficients for " +
                     std::to_string(m.reduced.n_velocity_terms()) + " flow terms");
  if (q.diffusivity_m2_s && !(*q.diffusivity_m2_s > 0.0)) throw InputError("query: diffusivity must be positive");
  if (q.handover_coefficients && q.handover_coefficients->size() != m.rank())
    throw InputError("query: handover coefficients of size " + std::to_string(q.handover_coefficients->size()) +
                     " for rank " + std::to_string(m.rank()));
}

/// The query's source in reduced form: the injection's initial state a0, or the first-order
/// release of the lens / implant (eqs. (5)-(7)) with its load b and source weights l.
struct ReducedSource {
  Eigen::VectorXd a0;
  std::vector<ReducedRelease> releases;
  Eigen::VectorXd weights;          ///< source weights l (N_s), for the residual
  double rate = 0.0;                ///< k = 1 / timescale [1/s]
  InjectionProjector::Result bolus; ///< injection: c0 on its support, a0 = Phi^T M c0
};

/// Injection: the bolus c0 at the query's point, projected (sources.hpp); a0 on a core of
/// a0_core_radii (0: the bolus' own core).
ReducedSource injection_source(const RouteModel& m, const InjectionProjector& projector, const Query& q,
                               double a0_core_radii, const std::vector<double>& inner_radii, QueryResult& res) {
  ReducedSource src;
  src.bolus = projector.project(q.location_m, q.dose, true, a0_core_radii, inner_radii);
  src.a0 = src.bolus.reduced;
  res.initial_error = src.bolus.projection_error;  // ||c0 - Phi a0||_M
  if (outside_injection_box(m.trained, q.location_m))
    res.warnings.push_back("injection location outside the box of the training locations");
  return src;
}

/// Lens and implant: k m(t) b with b the lens source or the implant's cubic interpolation
/// between the grid angles' sources.
ReducedSource release_source(const RouteModel& m, const Query& q, QueryResult& res) {
  if (!(q.timescale_s > 0.0) || !std::isfinite(q.timescale_s))
    throw InputError("timescale_s must be positive, got " + number(q.timescale_s));
  const TrainedRange& tr = m.trained;
  ReducedSource src;
  src.a0 = Eigen::VectorXd::Zero(m.rank());
  src.rate = 1.0 / q.timescale_s;
  ReducedRelease rel;
  rel.rate_1_s = src.rate;
  rel.initial_mass = q.dose;
  if (m.route == Route::lens) {
    rel.load = m.source_reduced.col(0);
    src.weights = Eigen::VectorXd::Ones(1);
  } else {
    const InterpolationStencil st = cubic_stencil(m.source_angles_deg, q.location_deg, "location (implant angle, deg)");
    rel.load = Eigen::VectorXd::Zero(m.rank());
    src.weights = Eigen::VectorXd::Zero(m.source_reduced.cols());
    for (int k = 0; k < st.n; ++k) {
      rel.load += st.weight[k] * m.source_reduced.col(st.index[k]);
      src.weights(st.index[k]) = st.weight[k];
    }
    if (tr.n_runs > 0 && (q.location_deg < tr.location_min_deg || q.location_deg > tr.location_max_deg))
      res.warnings.push_back("implant angle " + number(q.location_deg) + " deg outside the trained range [" +
                             number(tr.location_min_deg) + ", " + number(tr.location_max_deg) + "]");
  }
  src.releases.push_back(rel);
  if (tr.n_runs > 0 && (q.timescale_s < tr.timescale_min_s * (1 - 1e-12) || q.timescale_s > tr.timescale_max_s * (1 + 1e-12)))
    res.warnings.push_back("timescale " + number(q.timescale_s) + " s outside the trained range [" +
                           number(tr.timescale_min_s) + ", " + number(tr.timescale_max_s) + "]");
  return src;
}

/// Fluid, retention, cleared, created and in-source mass, the outputs and their means from the
/// trajectory's coordinates zeta; the mass-balance error. zeta may hold the leading output times
/// only (the adjoint's outputs fill the others, InjectionPlan): the series are sized for all.
void trajectory_outputs(const RouteModel& m, const Flow& fc, const ReducedSource& src, const Query& q,
                        const Eigen::MatrixXd& zeta, QueryResult& res) {
  const std::vector<double>& t = q.times_s;
  const Eigen::Index N_all = static_cast<Eigen::Index>(t.size()), N = zeta.cols();
  res.times_s = t;
  Eigen::MatrixXd Y(fc.functionals.rows(), zeta.cols());  // fluid and outputs
  la::dense_product(fc.functionals, zeta, Y);
  res.fluid.resize(N_all);
  res.retention.resize(N_all);
  res.cleared.resize(N_all);
  res.in_source.assign(N_all, 0.0);
  res.created.assign(N_all, 0.0);
  const bool release = !src.releases.empty();
  const double cleared_b = release ? fc.cleared_p.dot(src.releases[0].load) : 0.0;
  const double created_b = release ? fc.created_p.dot(src.releases[0].load) : 0.0;
  const double cleared_a0 = fc.cleared_mass_p.dot(src.a0), created_a0 = fc.created_mass_p.dot(src.a0);
  for (Eigen::Index n = 0; n < N; ++n) {
    const double released = release ? q.dose * -std::expm1(-src.rate * t[n]) : 0.0;
    res.fluid[n] = Y(0, n);
    res.retention[n] = Y(0, n) / q.dose;
    res.cleared[n] = cleared_b * released - (fc.cleared_zeta.dot(zeta.col(n)) - cleared_a0);
    res.created[n] = created_b * released - (fc.created_zeta.dot(zeta.col(n)) - created_a0);
    if (release) res.in_source[n] = q.dose * std::exp(-src.rate * t[n]);
    res.mass_balance_error = std::max(
        res.mass_balance_error, std::abs(res.fluid[n] + res.cleared[n] + res.in_source[n] - res.created[n] - q.dose) / q.dose);
  }
  for (std::size_t j = 0; j < m.outputs.size(); ++j) {
    OutputSeries s;
    s.name = m.outputs[j].name;
    s.value.resize(N_all);
    s.mean.resize(N_all);
    const double vol = m.outputs[j].volume_m3;
    for (Eigen::Index n = 0; n < N; ++n) {
      s.value[n] = Y(1 + static_cast<Eigen::Index>(j), n);
      s.mean[n] = vol > 0.0 ? s.value[n] / vol : std::numeric_limits<double>::quiet_NaN();
    }
    res.outputs.push_back(std::move(s));
  }
}

/// Which of the injection's exact pieces a query uses, decided before its trajectory: the
/// outputs from the output adjoint, the enriched field, the exact c0 at t = 0, the hand-over to
/// the exact projection of c(t_1) (each where the model has its data and the query is at the
/// trained flow).
struct InjectionPlan {
  bool dual = false;           ///< fluid and outputs from the output adjoint (output_adjoint.hpp)
  bool enriched = false;       ///< the field in span(Phi, c0) (injection_enrichment.hpp)
  bool exact_initial = false;  ///< c(t_0) = c0 (QueryResult::exact_initial)
  bool handover = false;       ///< the trajectory from a(t_1) (QueryResult::handover)
  bool dual_has_all = false;   ///< the adjoint holds the fluid and every output
  /// With all outputs from the adjoint and the hand-over, Phi a0's trajectory is needed on
  /// [t_0, t_1] only (its residual there); conservative form, so the created mass is zero.
  bool a0_until_t1(const Flow& fc) const {
    return dual && dual_has_all && handover && fc.form == AdvectionForm::conservative;
  }
};

/// @param[in] src  the projected bolus; before it exists (nullptr), an enrichment the query asks for
///   and the model has counts as used (it is dropped where c0 turns out to lie in span(Phi))
InjectionPlan plan_injection(const RouteModel& m, const InjectionEnrichment* enrichment, const Flow& fc,
                             const ReducedSource* src, const Query& q, QueryResult& res) {
  const InjectionModel& inj = *m.injection;
  const std::vector<double>& t = q.times_s;
  const Eigen::Index N = static_cast<Eigen::Index>(t.size());
  InjectionPlan plan;
  plan.dual = !inj.dual.empty() && fc.reference && inj.dual.matches_times(t);
  plan.dual_has_all = plan.dual && inj.dual.index_of("fluid") >= 0;
  for (const auto& o : m.outputs) plan.dual_has_all = plan.dual_has_all && inj.dual.index_of(o.name) >= 0;
  if (src && q.enrich_field && !enrichment)
    res.warnings.push_back("field enrichment requested but the model has no enrichment data (retrain): plain field");
  else if (src && q.enrich_field && !fc.reference)
    res.warnings.push_back("field enrichment is available at the trained flow only: plain field");
  plan.enriched = q.enrich_field && enrichment && fc.reference &&
                  (!src || res.initial_error > src->bolus.tail_norm + 1e-10 * std::sqrt(src->bolus.norm_squared));
  // the state at t = 0 is the bolus itself, known exactly, so the field shows it rather than
  // its projection Phi a0 (the t = 0 term would otherwise dominate the field error of an
  // unseen point, docs/rom.md); the Galerkin trajectory for t > 0 is unchanged
  plan.exact_initial = !plan.enriched && t[0] == 0.0;
  // ... and from t_1 on the trajectory starts from the exact projection a(t_1) = Phi^T M c(t_1),
  // a local sum over c0's support with the adjoint of the basis coefficients (handover): the
  // bolus' passage in [0, t_1] is what the basis represents worst (docs/rom.md).
  // The handover time is the adjoint's last (older files also hold t_0 = 0).
  const bool adjoint_handover = !inj.handover.empty() && N >= 2 &&
                                std::abs(inj.handover.times_s.back() - t[1]) <= 1e-9 * t[1] &&
                                static_cast<int>(inj.handover.names.size()) == m.rank();
  // (only the field and its estimate use it: a query for the outputs alone skips it)
  plan.handover = plan.exact_initial && fc.reference && N >= 2 && (q.handover_coefficients || adjoint_handover) &&
                  (q.estimate || q.keep_states);
  return plan;
}

/// What the injection adds to the Galerkin trajectory of its initial state.
struct InjectionField {
  AdjointOutputs dual;            ///< exact outputs from the output adjoint (empty: from the POD model)
  EnrichedSolution enriched;      ///< the field in span(Phi, c0) (QueryResult::enriched)
  Eigen::MatrixXd zeta_handover;  ///< trajectory from the exact a(t_1) at t_1, t_2, ... (QueryResult::handover);
                                  ///< with `decay`, only where the states are kept
  /// the same trajectory on the coordinates the residual's truncation keeps (uniform grid, modal path)
  std::optional<LtiPropagator::TruncatedDecay> decay;
  std::vector<double> t_from_1;   ///< t_n - t_1, n >= 1
  double a1_bound = 0.0;          ///< ||a(t_1) error||_2 from the adjoint's truncation
};

/// Injection: the pieces of the plan (outputs from the output adjoint, the enriched field, the
/// hand-over trajectory from t_1).
InjectionField injection_field(const RouteModel& m, const InjectionEnrichment* enrichment, const Flow& fc,
                               const ReducedSource& src, const Query& q, const InjectionPlan& plan, QueryResult& res) {
  const InjectionModel& inj = *m.injection;
  const std::vector<double>& t = q.times_s;
  const InjectionProjector::Result& ic = src.bolus;
  InjectionField out;
  if (plan.dual) {
    out.dual = evaluate_output_adjoint(inj.dual, ic.dofs, ic.values);
    take_adjoint_outputs(res, inj.dual, out.dual, q.dose);
  }
  if (plan.enriched) {
    out.enriched = solve_enriched_injection(*enrichment, fc.Mr, fc.Ar, ic.dofs, ic.values, q.enrichment_vectors, t,
                                            q.estimate && fc.has_residual ? &fc.gram : nullptr);
    res.enriched = true;
    res.initial_error = ic.tail_norm;  // c0 on its core is in the enriched space
  }
  res.exact_initial = plan.exact_initial;
  if (plan.handover) {
    out.t_from_1.assign(t.begin() + 1, t.end());
    for (double& s : out.t_from_1) s -= t[1];
    // a free decay: on a uniform grid, only the coordinates the residual keeps are computed
    const double h = uniform_step(out.t_from_1);
    const bool truncated = fc.propagator->modal() && fc.has_residual && h > 0.0 && out.t_from_1.size() >= 3;
    // a(t_1), or straight its modal coordinates where nothing else needs it
    const bool to_modal = truncated && !q.keep_states && !q.handover_coefficients && fc.handover_to_modal.size() > 0;
    Eigen::VectorXd a1, z1;
    if (q.handover_coefficients) {
      a1 = *q.handover_coefficients;
    } else {
      // on the smaller core where the projection made one (kHandoverCoreRadii)
      const bool inner = !ic.inner.empty();
      const std::vector<int>& dofs = inner ? ic.inner[0].dofs : ic.dofs;
      const Eigen::VectorXd& values = inner ? ic.inner[0].values : ic.values;
      const double core_distance = inner ? ic.inner[0].tail_norm : ic.tail_norm;
      // |Phi^T M S d| <= ||d||_M
      if (to_modal) {
        z1 = fc.handover_to_modal * adjoint_projection(inj.handover, dofs, values);
        out.a1_bound = adjoint_truncation_bounds(inj.handover, inj.handover.n_times() - 1, values.norm()).norm() +
                       core_distance;
      } else {
        const AdjointOutputs ho = evaluate_output_adjoint(inj.handover, dofs, values);
        a1 = ho.value.rightCols(1);
        out.a1_bound = ho.bound.rightCols(1).norm() + core_distance;
      }
    }
    const int steps = static_cast<int>(out.t_from_1.size());
    if (to_modal)
      out.decay = fc.propagator->free_decay_truncated_modal(z1, h, steps, fc.residual.residual_weights(),
                                                            ResidualForm::kTruncation);
    else if (truncated)
      out.decay = fc.propagator->free_decay_truncated(a1, h, steps, fc.residual.residual_weights(),
                                                      ResidualForm::kTruncation);
    if (!out.decay || q.keep_states) out.zeta_handover = fc.propagator->coordinates(a1, {}, out.t_from_1);
    res.handover = true;
  }
  return out;
}

/// The basis coefficients a(t_n) (r x N) of the field shown: the enriched solution's, or the
/// Galerkin trajectory's (from the handover on, where there is one).
Eigen::MatrixXd field_states(const RouteModel& m, const Flow& fc, const Eigen::MatrixXd& zeta,
                             const InjectionField& inj, const QueryResult& res) {
  // a = V_R zeta, skipping the modes decayed below kFieldTruncation of a column (modal_truncation.hpp)
  const auto states = [&](const Eigen::MatrixXd& z) {
    return truncated_product(fc.propagator->coordinate_map(), fc.propagator->coordinate_map_column_norms(), z,
                             kFieldTruncation)
        .value;
  };
  if (res.enriched) return inj.enriched.phi_coefficients;
  if (!res.handover) return states(zeta);
  Eigen::MatrixXd A(m.rank(), inj.zeta_handover.cols() + 1);  // zeta may end at t_1 (InjectionPlan)
  A.col(0) = fc.propagator->coordinate_map() * zeta.col(0);
  A.rightCols(inj.zeta_handover.cols()) = states(inj.zeta_handover);
  return A;
}

/// ||c||^2 in L^2(0, T; M) of the field shown (the trapezoid over the output times, weights w),
/// for a query that keeps no states: ||a(t_n)||^2 of field_states without forming them, at t_0
/// the bolus' own norm where the field shows it. Not for an enriched field (its solution has
/// its own norms). The hand-over trajectory is a free decay, so on a uniform grid its sum is one
/// quadratic form in zeta(t_1), h zeta_1^T S zeta_1 with S = sum_j (T^j)^T V_R^T V_R T^j
/// (LtiPropagator::free_decay_sum), plus the end weights' corrections: exact, where the norms
/// at 201 times cost 201 triangular products. Elsewhere the norms at each time from the
/// triangular factor of V_R, with the truncation of the field (equal to round-off).
double field_l2_squared(const Flow& fc, const Eigen::MatrixXd& zeta, const InjectionField& inj,
                        const ReducedSource& src, const QueryResult& res, const std::vector<double>& w) {
  assert(!res.enriched);
  const LtiPropagator& p = *fc.propagator;
  const auto norms = [&](const Eigen::MatrixXd& z) {
    return truncated_norms(p.coordinate_map_factor(), p.coordinate_map_column_norms(), z, kFieldTruncation).squared_norm;
  };
  const auto weighted = [&](const Eigen::VectorXd& c2, std::size_t first) {
    double sum = 0.0;
    for (Eigen::Index n = 0; n < c2.size(); ++n) sum += w[first + static_cast<std::size_t>(n)] * c2(n);
    return sum;
  };
  if (!res.handover) {
    Eigen::VectorXd c2 = norms(zeta);
    if (res.exact_initial) c2(0) = src.bolus.norm_squared;
    return weighted(c2, 0);
  }
  const double first = res.exact_initial ? src.bolus.norm_squared : (p.coordinate_map() * zeta.col(0)).squaredNorm();
  const Eigen::Index Nh = static_cast<Eigen::Index>(inj.t_from_1.size());
  const double h = uniform_step(inj.t_from_1);
  if (!(p.modal() && Nh >= 3 && h > 0.0)) return w[0] * first + weighted(norms(inj.zeta_handover), 1);
  Flow::FieldDecaySum& cache = fc.field_decay_sum;
  if (cache.steps != Nh || std::abs(cache.h - h) > 1e-12 * h) cache.build(p, h, static_cast<int>(Nh));
  // sum_n w_n |a_n|^2 = h sum_n |a_n|^2 + sum_n (w_n - h) |a_n|^2: only the ends differ from h
  const Eigen::VectorXd z1 = inj.decay ? inj.decay->zeta.col(0) : inj.zeta_handover.col(0);
  double sum = h * z1.dot(cache.S.selfadjointView<Eigen::Upper>() * z1);
  Eigen::MatrixXd ends(z1.size(), 2);
  ends.col(0) = z1;
  ends.col(1) = inj.decay ? inj.decay->last : Eigen::VectorXd(inj.zeta_handover.col(Nh - 1));
  const Eigen::VectorXd c2_ends = norms(ends);
  sum += (w[1] - h) * c2_ends(0) + (w[static_cast<std::size_t>(Nh)] - h) * c2_ends(1);
  return w[0] * first + sum;
}

/// The error estimates of the field (error_estimator.hpp), of retention, cleared mass, each
/// output's mean and the CV.
void estimate_errors(const RouteModel& m, const Flow& fc, const ReducedSource& src, const InjectionField& inj,
                     const Query& q, const Eigen::MatrixXd& zeta, const std::vector<int>& cv_index, QueryResult& res) {
  const std::vector<double>& t = q.times_s;
  const Eigen::Index N = static_cast<Eigen::Index>(t.size());
  const std::vector<double> w = trapezoid(t);
  res.estimated = true;
  const EstimatorData& e = m.estimator;
  const bool release = !src.releases.empty();
  Eigen::VectorXd km = Eigen::VectorXd::Zero(N);
  for (Eigen::Index n = 0; n < N; ++n) km(n) = release ? src.rate * q.dose * std::exp(-src.rate * t[n]) : 0.0;
  // with a handover, Phi a0's trajectory holds for [t_0, t_1] only: its residual is needed there only
  const Eigen::Index n_a0 = res.handover ? 2 : N;
  const std::vector<double> t_a0(t.begin(), t.begin() + n_a0);
  Eigen::VectorXd rho = res.enriched ? inj.enriched.residual_bound
                                     : fc.residual.norms(zeta.leftCols(n_a0), km.head(n_a0), src.weights);
  res.residual_norm.assign(rho.data(), rho.data() + n_a0);
  if (m.route == Route::implant) rho += source_interpolation_error(e, m.source_angles_deg, q.location_deg) * km;
  // the uncalibrated Delta of the field shown; the calibration sharpens the field estimate
  // only, the output bounds below use Delta (a calibrated one fell below the lens CV error, docs/rom.md)
  Eigen::VectorXd delta = propagate_error(t_a0, rho, fc.gamma, res.initial_error);
  if (res.handover) {
    // e(t_1) = c(t_1) - Phi a(t_1): at most the error of Phi a0's trajectory at t_1 (the M-projection
    // is the best approximation) plus the adjoint's truncation; then propagated with the handover
    // trajectory's own residual
    const Eigen::VectorXd rho_h =
        inj.decay ? fc.residual.free_decay_norms(inj.decay->zeta, inj.decay->prefix, inj.decay->tail)
                  : fc.residual.norms(inj.zeta_handover, Eigen::VectorXd::Zero(N - 1), src.weights);
    const Eigen::VectorXd delta_h = propagate_error(inj.t_from_1, rho_h, fc.gamma, delta(1) + inj.a1_bound);
    rho = (Eigen::VectorXd(N) << rho(0), rho_h).finished();
    delta = (Eigen::VectorXd(N) << delta(0), delta_h).finished();
    res.residual_norm.assign(rho.data(), rho.data() + N);
  }
  // each estimator has its own leave-one-out calibration (offline/route_training.hpp leave_one_out)
  const double cal = res.enriched ? e.enriched_calibration : e.calibration;
  Eigen::VectorXd field_delta = cal * delta;
  if (res.exact_initial) field_delta(0) = src.bolus.tail_norm;  // c0 on its core, against the full bolus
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
  if (res.adjoint_outputs) take_adjoint_bounds(res, m.injection->dual, inj.dual, q.dose, src.bolus.tail_norm);
  set_cv_bounds(res, cv_index);
}
}  // namespace

QueryResult RouteEvaluator::evaluate(const Query& q) {
  const auto start = std::chrono::steady_clock::now();
  const RouteModel& m = *model_;
  check_query(m, q);
  const bool injection = m.route == Route::injection;
  if (injection && !q.field && !m.injection->dual.empty() && m.injection->dual.matches_times(q.times_s)) {
    const Flow& fc = flow(q);
    bool all = m.injection->dual.index_of("fluid") >= 0;
    for (const auto& o : m.outputs) all = all && m.injection->dual.index_of(o.name) >= 0;
    if (fc.reference && fc.form == AdvectionForm::conservative && all) return evaluate_adjoint_outputs(q, start);
  }
  QueryResult res;
  const Flow& fc = flow(q);
  InjectionPlan plan = injection ? plan_injection(m, enrichment_, fc, nullptr, q, res) : InjectionPlan{};
  // where Phi a0 serves the estimate on [t_0, t_1] only, a0 of the bolus on a smaller core will do
  const double a0_core = plan.a0_until_t1(fc) && !q.enrich_field ? kInitialProjectionCoreRadii : 0.0;
  const std::vector<double> inner_radii =
      plan.handover && !q.handover_coefficients ? std::vector<double>{kHandoverCoreRadii} : std::vector<double>{};
  const ReducedSource src =
      injection ? injection_source(m, *injection_, q, a0_core, inner_radii, res) : release_source(m, q, res);
  if (injection) plan = plan_injection(m, enrichment_, fc, &src, q, res);
  if (!fc.reference) res.warnings.push_back("flow or diffusivity differs from the reference the model was trained at");

  const std::vector<double>& t = q.times_s;
  const Eigen::Index N = static_cast<Eigen::Index>(t.size());
  const bool to_t1 = plan.a0_until_t1(fc);
  const std::vector<double> t_0_1 = to_t1 ? std::vector<double>(t.begin(), t.begin() + 2) : std::vector<double>{};
  const std::vector<double>& t_a0 = to_t1 ? t_0_1 : t;
  const Eigen::MatrixXd zeta = fc.propagator->coordinates(src.a0, src.releases, t_a0);
  trajectory_outputs(m, fc, src, q, zeta, res);
  warn_if_unbalanced(res);
  const InjectionField inj = injection ? injection_field(m, enrichment_, fc, src, q, plan, res) : InjectionField{};
  const std::vector<int> cv_index = cv_indices(m);
  set_cv(res, cv_index);

  Eigen::MatrixXd A;  // a(t_n), only when needed (r^2 per time)
  // (the field norm only scales the field estimate: an outputs-only query skips it)
  if ((q.field && q.estimate && fc.has_residual) || q.keep_states) {
    const std::vector<double> w = trapezoid(t);
    double norm2 = 0.0;
    if (q.keep_states) {
      A = field_states(m, fc, zeta, inj, res);
      Eigen::VectorXd c2 = A.colwise().squaredNorm().transpose();  // ||c(t_n)||_M^2 of the field shown
      if (res.exact_initial) c2(0) = src.bolus.norm_squared;
      for (Eigen::Index n = 0; n < N; ++n) norm2 += w[n] * (res.enriched ? inj.enriched.norm_squared(n) : c2(n));
    } else if (res.enriched) {
      for (Eigen::Index n = 0; n < N; ++n) norm2 += w[n] * inj.enriched.norm_squared(n);
    } else {
      norm2 = field_l2_squared(fc, zeta, inj, src, res, w);
    }
    res.field_l2_norm = std::sqrt(norm2);
  }
  if (q.estimate && fc.has_residual) estimate_errors(m, fc, src, inj, q, zeta, cv_index, res);
  if (q.keep_states) {
    res.states = A;
    if (res.exact_initial) {
      res.states.col(0).setZero();
      res.initial_dofs = src.bolus.dofs;
      res.initial_values = src.bolus.values;
    }
    if (res.enriched) {
      res.enrichment_dofs = inj.enriched.dofs;
      res.enrichment_values = inj.enriched.vectors;
    }
  }
  if (res.enriched) res.enrichment_coefficients = inj.enriched.coefficients;
  res.modal = res.enriched ? inj.enriched.modal : fc.propagator->modal();
  res.eigenvector_condition = res.enriched ? inj.enriched.eigenvector_condition : fc.propagator->eigenvector_condition();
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

}  // namespace aqueous::rom
