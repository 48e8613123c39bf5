#pragma once
// A posteriori error estimate of a reduced solution c_r = Phi a against the full order.
//
// Residual. The full-order error e = c - Phi a solves
//   M_eff e' + A e = r(t),  e(0) = e0 = c0 - Phi a0,
//   r(t) = k m(t) s - M_eff Phi a'(t) - A Phi a(t),   a' = M_r^-1 (k m(t) b - A_r a),
// so r(t) = R E u(t) with u = [k m(t); a(t)], R = [s_1..s_Ns | A_q Phi (q < Q) | M_eff Phi]
// (A = sum_q theta_q A_q, reduced_operators.hpp) and E a small matrix of theta,
// M_r^-1 A_r, M_r^-1 b and the source weights. Its dual norm ||r||_{X^-1}^2 =
// u^T E^T G E u uses the Gram matrix G = R^T X^-1 R, computed once offline (one X
// solve per column: Riesz representers); online it costs (r+1)^2 per output time
// after a per-(a, D) contraction E^T G E (online/route_evaluator.cpp caches it).
//
// Inner product X = M + l^2 K (K the diffusion matrix). With l = 0 the dual norm is
// the M^-1 norm; a residual that oscillates on scales finer than l then weighs as
// much as a smooth one, although diffusion and outflow damp such error components
// long before the slowest mode's time gamma — the estimate overshoots by that rate
// ratio. l > 0 discounts fine-scale residual by ~(1 + l^2 k^2)^-1/2 while gamma (below,
// computed in the same X) still covers the smooth worst case. Automatic (default)
// l = min(sqrt(D_ref gamma_M), V^(1/3) / 4): the diffusion length over the slowest
// decay time gamma_M (the X = M constant), capped at a quarter of the domain size.
// Measured on the box (tests/rom, docs/rom.md): effectivities >= 1 for l <= 0.35 L,
// below 1 (0.9) for l = 0.6 L at large errors; l = 0 overshoots up to 150x.
// Round-off limits ||r|| to ~sqrt(eps) of its largest term (Gram-matrix cancellation).
//
// Stability. gamma = sup_r ||A^-1 r||_M / ||r||_{X^-1}, the steady (omega = 0) gain of
// the error system from X' to M, from Spectra (largest eigenvalue of
// X A^-T M A^-1 X y = lambda X y, Lanczos with X's Cholesky factor; two sparse LUs).
// The estimate models the error propagator by exp(-t / gamma):
//   Delta(t) = e^{-t/gamma} ||e0||_M + int_0^t e^{-(t-s)/gamma} (||r(s)||_{X^-1} + k m(s) eps_I) ds,
//   eps_I(angle) = ||s - s_I||_{X^-1} measured at the midpoint of the angle's grid interval and
//   scaled by the Lagrange remainder's nodal polynomial |prod_k (angle - angle_k)| (zero at the
//   grid angles; implant interpolation, sources.hpp; source_interpolation_error()),
// integrated exactly for ||r|| piecewise linear between the output times; the field
// estimate is ||Delta||_{L2(0,T)} (trapezoid, as the true error). For X = M this is a
// bound if M_eff = M and B = M^-1 A is M-normal with spectral abscissa 1/gamma; SUPG
// makes M_eff non-symmetric, advection makes B non-normal, and l > 0 replaces the
// pointwise kernel bound by a model of it, so it is an *estimate* whose effectivity is
// measured (tests/rom, docs/rom.md); a calibration factor (offline/route_training.hpp
// leave_one_out) can rescale it.
// Outputs: |w . e(t)| <= ||w||_{M^-1} ||e(t)||_M (Cauchy-Schwarz), ||w||_{M^-1} stored per output.
#include "aqueous/rom/full_order_data.hpp"
#include "aqueous/rom/reduced_operators.hpp"

#include <Eigen/Core>

#include <vector>

namespace aqueous::rom {

/// The flow and diffusivity a reduced model was trained at (its SUPG reference too).
struct ReferenceFlow {
  Eigen::VectorXd velocity_coefficients;
  double diffusivity_m2_s = 0.0;
  AdvectionForm form = AdvectionForm::conservative;
};

/// The flow (a, D, form) is the reference one (to 1e-12 relative): the estimator's
/// operators, stability constant and enrichment were built for it.
bool same_flow(const Eigen::VectorXd& a, double diffusivity_m2_s, AdvectionForm form, const ReferenceFlow& ref);
inline bool same_flow(const ReferenceFlow& f, const ReferenceFlow& ref) {
  return same_flow(f.velocity_coefficients, f.diffusivity_m2_s, f.form, ref);
}

/// Offline data of the estimator (stored in the ROM file).
struct EstimatorData {
  Eigen::MatrixXd gram;                        ///< G = R^T X^-1 R, R = [sources | A_q Phi | M_eff Phi]
  int n_sources = 0;                           ///< source columns of R
  int n_terms = 0;                             ///< Q affine terms of A
  int rank = 0;                                ///< r
  double stability_s = 0.0;                    ///< gamma (X' -> M) at the reference flow [s]
  double reduced_stability_s = 0.0;            ///< ||A_r^-1||_2 at the reference flow [s]
  double source_interpolation_error = 0.0;     ///< eps_I = max_mid ||s - s_I||_{X^-1} (unit-sum s)
  Eigen::VectorXd interval_interpolation_errors;  ///< ||s - s_I||_{X^-1} at each interval's midpoint
  double source_interpolation_relative = 0.0;  ///< eps_I / ||s_mid||_{X^-1} at the worst midpoint
  double reduced_source_interpolation_relative = 0.0;  ///< max_mid |Phi^T (s - s_I)| / |Phi^T s|
  double fluid_dual_norm = 0.0;                ///< ||M 1||_{M^-1} = sqrt(volume)
  double outflow_dual_norm = 0.0;              ///< ||q(a_ref)||_{M^-1}
  Eigen::VectorXd output_dual_norms;           ///< ||w_j||_{M^-1} per output functional
  double calibration = 1.0;                    ///< calibrated estimate = calibration * estimate
  double enriched_calibration = 1.0;           ///< the same for the enriched injection field (injection_enrichment.hpp)
  double inner_product_length_m = 0.0;         ///< l of the residual's norm X = M + l^2 K (0: X = M)
};

struct EstimatorInput {
  const FullOrderOperators* ops = nullptr;
  const Eigen::MatrixXd* basis = nullptr;
  Eigen::MatrixXd sources;                     ///< n x N_s full-order distributions s_g
  std::vector<double> source_grid;             ///< angles of the columns (implant), else empty
  Eigen::MatrixXd midpoint_sources;            ///< s at the interval midpoints (implant)
  std::vector<double> midpoint_grid;
  ReferenceFlow reference;
  std::vector<OutputFunctional> outputs;
  double inner_product_length_m = -1.0;        ///< l of X = M + l^2 K; 0: X = M; < 0: automatic
};

/// Offline: Gram matrix, stability constant, dual norms, interpolation error.
/// @throws SolverError if M is not SPD or A_ref is singular (no outlet)
EstimatorData build_estimator(const EstimatorInput& input);

/// gamma = sup_r ||A^-1 r||_M / ||r||_{X^-1} with Spectra (see file comment); X = M if null.
double stability_constant(const SparseMatrix& mass, const SparseMatrix& A, const SparseMatrix* X = nullptr);

/// Online: residual dual norms of one query (built per flow, evaluated per query).
class ResidualForm {
public:
  ResidualForm() = default;
  /// @param[in] theta          affine coefficients of A (reduced_operators.hpp)
  /// @param[in] rate_matrix    Y = M_r^-1 A_r
  /// @param[in] mass_inverse   M_r^-1
  /// @param[in] source_reduced Phi^T s_g (r x N_s)
  /// @param[in] map            coordinates: a = map zeta
  ResidualForm(const EstimatorData& data, const Eigen::VectorXd& theta, const Eigen::MatrixXd& rate_matrix,
               const Eigen::MatrixXd& mass_inverse, const Eigen::MatrixXd& source_reduced,
               const Eigen::MatrixXd& map);
  /// ||r(t_n)||_{X^-1} for zeta (r x N), k m(t_n) (N) and source weights l (N_s; empty without source).
  /// Coordinates whose share of a column is below `truncation` (relative) are skipped and
  /// their bound added (modal_truncation.hpp): the result stays an upper bound.
  Eigen::VectorXd norms(const Eigen::MatrixXd& zeta, const Eigen::VectorXd& release_rate, const Eigen::VectorXd& weights,
                        double truncation = kTruncation) const;
  static constexpr double kTruncation = 1e-8;  ///< default relative share of the skipped coordinates

  /// The same for a trajectory without release (k m = 0) given on the leading coordinates only,
  /// with the bound of the rest weighted by residual_weights() (LtiPropagator::free_decay_truncated).
  Eigen::VectorXd free_decay_norms(const Eigen::MatrixXd& zeta, const Eigen::VectorXi& prefix,
                                   const Eigen::VectorXd& tail) const;
  /// ||L^T e_i||: what a coordinate's size weighs in the residual (the truncation's weights).
  const Eigen::VectorXd& residual_weights() const { return Lt_column_norms_; }

private:
  Eigen::MatrixXd Lt_factor_;        ///< R of L^T = Q R (triangular_factor), E1^T G E1 in zeta coordinates = L L^T
  Eigen::VectorXd Lt_column_norms_;  ///< ||L^T e_i|| = ||R e_i||
  Eigen::MatrixXd F_;  ///< N_s x r
  Eigen::MatrixXd S_;  ///< N_s x N_s
};

/// eps_I(angle) of the file comment (0 without an angle grid).
double source_interpolation_error(const EstimatorData& data, const std::vector<double>& grid, double angle_deg);

/// Delta(t_n) of the file comment: exponential kernel with time constant gamma applied to
/// the piecewise-linear rho(t_n), plus e^{-t/gamma} initial_error.
/// @pre times increasing from t_0 >= 0 (rho is taken constant on [0, t_0])
Eigen::VectorXd propagate_error(const std::vector<double>& times_s, const Eigen::VectorXd& rho, double gamma_s,
                                double initial_error);

}  // namespace aqueous::rom
