#pragma once
// The reduced model of one delivery route: basis, reduced operators per affine
// term, reduced sources, estimator data, trained ranges (offline: build/train),
// and its online evaluation (RouteEvaluator::evaluate).
//
// Offline (train_route). Weighted snapshots of the route's runs (snapshot_store.hpp:
// trapezoid-in-time, unit L2(0,T;M) norm per run) -> POD in M (pod.hpp) with the
// constant field prescribed first (exact reduced mass balance, reduced_operators.hpp)
// and the source responses: the early-time M_eff^-1 s (the residual at t = 0 then
// vanishes) and the quasi-steady A_ref^-1 s (the near field of a slow release,
// c ~ k m(t) A^-1 s) of the lens source or of every implant grid angle, compressed by
// their own POD -> POD of the snapshots' remainder -> projection of every affine term
// -> sources (sources.hpp) -> estimator (error_estimator.hpp).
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
#include "aqueous/rom/error_estimator.hpp"
#include "aqueous/rom/full_order.hpp"
#include "aqueous/rom/injection_enrichment.hpp"
#include "aqueous/rom/lti_solver.hpp"
#include "aqueous/rom/output_adjoint.hpp"
#include "aqueous/rom/pod.hpp"
#include "aqueous/rom/reduced_operators.hpp"
#include "aqueous/rom/snapshot_store.hpp"
#include "aqueous/rom/sources.hpp"

#include <Eigen/Core>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace aqueous::rom {

/// An output functional projected on the basis.
struct ReducedOutput {
  std::string name;
  Eigen::VectorXd weights;  ///< Phi^T w
  double volume_m3 = 0.0;
};

/// Parameter ranges of the training runs (printed by `query --info`).
struct TrainedRange {
  int n_runs = 0;
  double timescale_min_s = 0.0, timescale_max_s = 0.0;   ///< release routes
  double location_min_deg = 0.0, location_max_deg = 0.0; ///< implant
  Eigen::Vector3d location_min_m = Eigen::Vector3d::Zero(), location_max_m = Eigen::Vector3d::Zero();  ///< injection (box)
  double dose_min = 0.0, dose_max = 0.0;
};

/// POD provenance of the basis.
struct PodSummary {
  double energy_tolerance = 0.0;
  int max_rank = 0;
  int n_prescribed = 0;
  int n_snapshots = 0;
  Eigen::VectorXd singular_values;
  double total_energy = 0.0;
  double discarded_energy = 0.0;
};

struct RouteModel {
  Route route = Route::injection;
  Eigen::MatrixXd basis;                  ///< Phi (n x r), M-orthonormal
  PodSummary pod;
  ReducedOperators reduced;
  ReferenceFlow reference;
  std::vector<ReducedOutput> outputs;
  std::vector<std::string> cv_outputs;    ///< names of the outputs whose means give the CV
  // sources
  double injection_radius_m = 0.0;        ///< injection bolus R
  std::vector<double> source_angles_deg;  ///< implant grid (empty otherwise)
  Eigen::MatrixXd source_reduced;         ///< Phi^T s_g (r x N_s): implant grid, lens (1), injection (0)
  EstimatorData estimator;
  OutputAdjoint dual;                     ///< injection: adjoint outputs (empty: outputs from the POD model)
  /// injection, optional: adjoint of the basis coefficients phi_i^T M c at times {0, t_1}
  /// (functionals "phi<i>", volume 1): the exact projection of c(t_1), from which the
  /// field is propagated (QueryResult::handover; docs/rom.md)
  OutputAdjoint handover;
  InjectionEnrichment enrichment;         ///< injection: M_eff, A_ref for the per-query c0 enrichment (empty: none)
  TrainedRange trained;
  std::vector<std::string> snapshot_files;

  int rank() const { return static_cast<int>(basis.cols()); }
  int n_dofs() const { return static_cast<int>(basis.rows()); }
};

/// Full-order space parts of the route's source (offline).
struct RouteSources {
  double injection_radius_m = 0.0;             ///< injection
  Eigen::VectorXd lens_distribution;           ///< lens s (sum 1)
  std::vector<double> implant_angles_deg;      ///< implant grid (strictly increasing; >= 4 points for cubic)
  /// implant: s(angle) (sum 1), e.g. transport_adapter.hpp implant_distribution()
  std::function<Eigen::VectorXd(double angle_deg)> implant_distribution;
  /// implant, optional: s at the grid angles and at the interval midpoints, precomputed
  /// (precompute_implant_sources) so repeated builds (leave_one_out) assemble nothing
  Eigen::MatrixXd implant_grid;
  Eigen::MatrixXd implant_midpoints;
  /// injection, optional: POD modes of bolus transients (bolus_transients.hpp), prescribed
  /// to the basis after the constant (so the runs' POD adds what they lack)
  Eigen::MatrixXd injection_transient_modes;
};

/// Fills implant_grid and implant_midpoints from implant_distribution.
void precompute_implant_sources(RouteSources& sources);

struct BuildOptions {
  ReferenceFlow reference;                     ///< empty coefficients: from the first training run
  std::vector<OutputFunctional> outputs;       ///< e.g. ac, q1..q4 (fluid mass is built in)
  std::vector<std::string> cv_outputs = {"q1", "q2", "q3", "q4"};
  bool estimator = true;                       ///< build the estimator data (Gram matrix: the main offline cost)
  double estimator_length_m = -1.0;            ///< l of the residual norm X = M + l^2 K; < 0 automatic (error_estimator.hpp)
};

struct TrainOptions {
  BuildOptions build;
  PodOptions pod;
  RunWeighting weighting = RunWeighting::trajectory;
  bool time_weights = true;
  bool prescribe_constant = true;              ///< 1 in span(Phi): exact reduced mass balance
  /// source responses in span(Phi): early M_eff^-1 s and quasi-steady A_ref^-1 s of the lens
  /// source or of every implant grid angle (POD-compressed at the energy tolerance)
  bool prescribe_source_response = true;
  /// injection: the final model gets RouteModel::handover; leave_one_out then gives each
  /// left-out query its exact a(t_1) from the run's own snapshot (what the adjoint returns)
  bool injection_handover = false;
};

/// A route model on a given M-orthonormal basis (e.g. the identity for r = n tests).
/// @throws InputError for inconsistent sizes or missing source data for the route
RouteModel build_route_model(Route route, const Eigen::MatrixXd& basis, const FullOrderOperators& ops,
                             const RouteSources& sources, const BuildOptions& options);

/// POD of the route's runs in the store, then build_route_model; the trained ranges
/// and provenance are filled from the runs.
/// @throws InputError if the store has no run of the route or the operators' mass differs from the store's
RouteModel train_route(const SnapshotStore& store, Route route, const FullOrderOperators& ops,
                       const RouteSources& sources, const TrainOptions& options);

/// Leave-one-out check of the estimator: for each run j of the route (or the first
/// max_runs), a model trained without j is queried at j's parameters and compared with
/// j's snapshots, the closest the training data come to an unseen parameter. The
/// factor = target / min_j effectivity_j makes the smallest leave-one-out effectivity
/// equal to target; set RouteModel::estimator.calibration to it for a calibrated
/// estimate (docs/rom.md). Costs one POD and estimator build per run.
struct Calibration {
  std::vector<int> runs;                   ///< store indices left out
  std::vector<double> true_errors;         ///< relative L2 field errors
  std::vector<double> estimates;           ///< uncalibrated relative estimates
  std::vector<double> effectivities;       ///< estimate / true
  double factor = 1.0;
  /// injection: the same for the field enriched by c0 (Query::enrich_field), which has its own
  /// estimator (injection_enrichment.hpp); empty for the other routes
  std::vector<double> enriched_true_errors, enriched_estimates, enriched_effectivities;
  double enriched_factor = 1.0;
};
/// @throws InputError if the route has fewer than 2 runs
Calibration leave_one_out(const SnapshotStore& store, Route route, const FullOrderOperators& ops,
                          const RouteSources& sources, const TrainOptions& options, double target = 1.5,
                          int max_runs = 0);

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
  /// instead of the model's handover adjoint; used as RouteModel::handover is (QueryResult::handover)
  std::optional<Eigen::VectorXd> handover_coefficients;
};

struct OutputSeries {
  std::string name;
  std::vector<double> value;        ///< y = w . c [amount]
  std::vector<double> mean;         ///< y / volume [amount/m^3]
  std::vector<double> mean_error;   ///< estimate of |mean error|
};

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
  /// injection with RouteModel::handover: for t >= t_1 the Galerkin trajectory starts from the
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
  struct FlowCache;
  const FlowCache& flow(const Query& query);
  QueryResult evaluate_adjoint_outputs(const Query& query, std::chrono::steady_clock::time_point start);
  const RouteModel* model_;
  std::unique_ptr<InjectionProjector> injection_;
  std::unique_ptr<InjectionEnrichment> own_enrichment_;  ///< prepared copy if the model's is not prepared
  const InjectionEnrichment* enrichment_ = nullptr;
  std::unique_ptr<FlowCache> cache_;
};

/// c(t_n) (n x N) of a result computed with keep_states: Phi a(t_n), plus c0 g(t_n) if enriched.
Eigen::MatrixXd reconstruct_field(const RouteModel& model, const QueryResult& result);

/// True errors of a reduced result against full-order states at the same times
/// (verification; the full-order states on the model's mesh).
struct TrueError {
  double field_l2_error = 0.0;        ///< ||c - Phi a||_{L2(0,T;M)}
  double field_l2_norm = 0.0;         ///< ||c||_{L2(0,T;M)}
  double relative_field_error = 0.0;
  double max_retention_error = 0.0;   ///< max_t |retention_r - retention|
  double max_cv_error = 0.0;          ///< (needs the cv outputs' full-order weights)
  std::vector<double> field_error;    ///< ||e(t_n)||_M
};
/// @param[in] full  n x N full-order states at result.times_s
/// @param[in] outputs  full-order functionals of the model's cv_outputs (for the CV error; may be empty)
TrueError true_error(const RouteModel& model, const QueryResult& result, const Eigen::MatrixXd& full,
                     const SparseMatrix& mass, double dose, const std::vector<OutputFunctional>& cv_functionals = {});

/// CV = population std / mean of values (NaN for an empty list or zero mean).
double coefficient_of_variation(const std::vector<double>& means);

}  // namespace aqueous::rom
