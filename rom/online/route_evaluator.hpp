#pragma once
// Online evaluation of a route's reduced model (rom/route_model.hpp).
//
// Online (RouteEvaluator). For the query's (a, D, form) — by default the reference
// flow the model was trained at — the reduced system M_r a' + A_r a = k m(t) b is
// solved exactly (lti_solver.hpp); the propagator, residual form and stability
// scaling are cached per flow, so a grid over timescale x location costs only the
// per-query part (a few hundred microseconds at r ~ 50-100, docs/rom.md).
// Outputs, with the full order's meaning:
//   fluid mass 1^T M c (retention = fluid / dose), cleared = int q . c (exact, lti_solver.hpp),
//   in source = dose e^{-k t} (release routes), created = int d . c (advective form),
//   each output functional y_j = w_j . c and its mean y_j / volume_j,
//   CV = population std / mean of the cv_outputs' means (the four AC quadrants).
// Error estimates: error_estimator.hpp (field, L2 over the output times, and per output).
#include "aqueous/rom/online/lti_solver.hpp"
#include "aqueous/rom/route_model.hpp"
#include "aqueous/rom/sources.hpp"

#include <Eigen/Core>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace aqueous::rom {

namespace detail {
struct EvaluatorFlow;  ///< the per-flow part of an evaluator (route_evaluator.cpp)
}

/// One online query.
struct Query {
  double timescale_s = 0.0;                      ///< 1/k (release routes)
  double location_deg = 0.0;                     ///< implant angle
  Eigen::Vector3d location_m = Eigen::Vector3d::Zero();  ///< injection point
  double dose = 1.0;                             ///< mol (any amount unit)
  std::optional<Eigen::VectorXd> velocity_coefficients;  ///< default: the reference flow
  std::optional<double> diffusivity_m2_s;
  std::optional<AdvectionForm> form;
  std::vector<double> times_s;                   ///< output times (>= 0, increasing)
  bool estimate = true;                          ///< compute the error estimate
  /// false: the outputs and their bounds only. The injection with an output adjoint (at the
  /// reference flow and trained times, conservative form) then skips the Galerkin trajectory
  /// and the field estimate (NaN); its outputs are those of the full query. Other routes
  /// compute the trajectory anyway (their outputs come from it) but skip the field norm, so
  /// their relative field estimate is NaN too.
  bool field = true;
  bool keep_states = false;                      ///< keep a(t_n) for reconstruct()
  /// injection: solve the field in span(Phi, c0) (injection_enrichment.hpp) if the model has the data.
  /// Off by default: on the coarse eye it cuts the field error ~4x (median) but costs ~1.6 ms, and its
  /// estimate needs its own calibration (estimator.enriched_calibration; uncalibrated 300-4000x
  /// pessimistic, docs/rom.md); the outputs do not change (adjoint).
  bool enrich_field = false;
  int enrichment_vectors = 1;                    ///< c0 and the next local Krylov vectors (injection_enrichment.hpp)
  /// injection: a(t_1) = Phi^T M c(t_1) supplied by the caller (leave_one_out: from the snapshot)
  /// instead of the model's handover adjoint; used as InjectionModel::handover is (QueryResult::handover)
  std::optional<Eigen::VectorXd> handover_coefficients;
};

struct OutputSeries {
  std::string name;
  std::vector<double> value;        ///< y = w . c [amount]
  std::vector<double> mean;         ///< y / volume [amount/m^3]
  std::vector<double> mean_error;   ///< estimate of |mean error|
};

/// A query whose mass balance (QueryResult::mass_balance_error) is worse than this warns.
inline constexpr double kMassBalanceWarning = 1e-6;

struct QueryResult {
  std::vector<double> times_s;
  std::vector<double> fluid;        ///< 1^T M c
  std::vector<double> retention;    ///< fluid / dose
  std::vector<double> cleared;      ///< int_0^t q . c
  std::vector<double> in_source;    ///< dose e^{-k t} (0 for injection)
  std::vector<double> created;      ///< int_0^t d . c (advective form)
  std::vector<OutputSeries> outputs;
  std::vector<double> cv;           ///< of the cv_outputs' means (NaN without them)
  double mass_balance_error = 0.0;  ///< max |fluid + cleared + in_source - created - dose| / dose
  // error estimate
  bool estimated = false;
  double initial_error = 0.0;               ///< ||c0 - Phi a0||_M
  std::vector<double> residual_norm;        ///< ||r(t_n)||_{X^-1}
  std::vector<double> field_error;          ///< Delta(t_n) ~ ||e(t_n)||_M
  double field_l2_norm = 0.0;               ///< ||Phi a||_{L2(0,T;M)} (trapezoid)
  double field_l2_error = 0.0;              ///< ||Delta||_{L2(0,T)}
  double relative_field_error = 0.0;        ///< field_l2_error / field_l2_norm (x calibration)
  double stability_s = 0.0;                 ///< gamma used
  std::vector<double> retention_error;      ///< sqrt(V) Delta / dose
  std::vector<double> cleared_error;        ///< ||q||_{M^-1} int Delta / dose
  std::vector<double> cv_error;             ///< linearised bound from the quadrant errors
  // states
  Eigen::MatrixXd states;                   ///< a(t_n) (r x N) if keep_states
  // injection with enrichment (injection_enrichment.hpp): c(t_n) = Phi states + E enrichment_coefficients.col(n)
  bool enriched = false;
  std::vector<int> enrichment_dofs;         ///< support of the enrichment vectors E (if keep_states)
  Eigen::MatrixXd enrichment_values;        ///< E there (|dofs| x k)
  Eigen::MatrixXd enrichment_coefficients;  ///< (k x N)
  // injection without enrichment, first output time 0: c(t_0) is the bolus c0 itself (known
  // exactly), not its projection Phi a0; the Galerkin trajectory for t > 0 is unchanged
  bool exact_initial = false;
  /// injection with InjectionModel::handover: for t >= t_1 the Galerkin trajectory starts from the
  /// exact projection of c(t_1) (adjoint) instead of from Phi a0
  bool handover = false;
  std::vector<int> initial_dofs;            ///< c0's support (if keep_states)
  Eigen::VectorXd initial_values;           ///< c0 there
  std::vector<std::string> warnings;        ///< outside the trained range, flow not the reference, ...
  double solve_s = 0.0;                     ///< wall time of evaluate()
  bool adjoint_outputs = false;             ///< fluid, outputs and CV from the output adjoint (output_adjoint.hpp)
  bool modal = true;                        ///< modal path (false: matrix-exponential fallback, lti_solver.hpp)
  double eigenvector_condition = 0.0;       ///< cond(V) of the reduced modes
};

/// Online evaluation of one route model (not thread-safe: caches per flow).
class RouteEvaluator {
public:
  /// @param[in] model  must outlive the evaluator
  /// @param[in] mesh, mass  needed for the injection route (local initial condition)
  /// Prepares the per-flow part (reduced modes, residual form) at the trained flow here.
  RouteEvaluator(const RouteModel& model, const MeshData* mesh = nullptr, const SparseMatrix* mass = nullptr);
  ~RouteEvaluator();
  RouteEvaluator(RouteEvaluator&&) noexcept;
  RouteEvaluator& operator=(RouteEvaluator&&) noexcept;

  /// @throws InputError for a non-positive dose or timescale, an implant angle outside the
  ///         source grid, an injection point outside the mesh, bad times or flow sizes
  QueryResult evaluate(const Query& query);
  /// c(t_n) = Phi a(t_n) (n x N) of a result computed with keep_states.
  Eigen::MatrixXd reconstruct(const QueryResult& result) const;
  const RouteModel& model() const { return *model_; }

private:
  const detail::EvaluatorFlow& flow(const Query& query);
  QueryResult evaluate_adjoint_outputs(const Query& query, std::chrono::steady_clock::time_point start);
  const RouteModel* model_;
  std::unique_ptr<InjectionProjector> injection_;
  std::unique_ptr<InjectionEnrichment> own_enrichment_;  ///< prepared copy if the model's is not prepared
  const InjectionEnrichment* enrichment_ = nullptr;
  std::unique_ptr<detail::EvaluatorFlow> cache_;
};

/// c(t_n) (n x N) of a result computed with keep_states: Phi a(t_n), plus c0 g(t_n) if enriched.
Eigen::MatrixXd reconstruct_field(const RouteModel& model, const QueryResult& result);

/// CV = population std / mean of values (NaN for an empty list or zero mean).
double coefficient_of_variation(const std::vector<double>& means);

}  // namespace aqueous::rom
