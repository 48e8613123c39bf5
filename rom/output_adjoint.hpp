#pragma once
// Dual (adjoint) representation of the outputs of the injection route: exact
// outputs for *any* injection point, at the cost of a few inner products.
//
// The injection is an initial-value problem (eq. (4) semi-discrete, no source):
//   M_eff c' + A c = 0,   c(0) = c0,   y_j(t) = w_j . c(t)        (fluid mass, AC, quadrants)
// so y_j(t) = w_j . exp(-t M_eff^-1 A) c0 = z_j(t) . c0 with the adjoint state
//   z_j(t) = exp(-t A^T M_eff^-T) w_j,   z_j = M_eff^T psi_j,
//   M_eff^T psi_j' + A^T psi_j = 0,      M_eff^T psi_j(0) = w_j.
// One backward-in-meaning (forward-in-time) full-order run per output, done once
// offline at the reference flow, gives y_j for every c0: this is the classic
// reciprocity of linear outputs (adjoint / Green's function of the output), and
// it sidesteps what a global POD basis cannot do — represent a bolus translated
// anywhere in the chamber (docs/rom.md). The POD model still gives the field.
//
// Storage: the adjoint states z_j(t_k)/volume_j at the training output times, for
// all j and k, compressed by one truncated SVD Z ~ U C (U orthonormal, Euclidean).
// Online, c0 is local (InjectionProjector: the vertices within 6 R), so
//   y_j(t_k) ~ volume_j * C_jk . (U^T c0),   U^T c0 = sum over the local vertices,
// and the truncation error is bounded rigorously by |dy_jk| <= volume_j rho_jk ||c0||_2,
// rho_jk = ||z_jk - U U^T z_jk||_2 (stored). The adjoint's own time-integration error
// (CVODE, rtol below the full order's) is not in the bound; it is of the size of the
// full order's own time error (measured in docs/rom.md).
// Valid only at the reference flow, diffusivity and form, and at the stored times.
#include "aqueous/rom/error_estimator.hpp"
#include "aqueous/rom/full_order_data.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace aqueous::rom {

struct OutputAdjoint {
  std::vector<std::string> names;   ///< outputs represented ("fluid" first, then the model's outputs)
  std::vector<double> volumes_m3;   ///< scale of each stored adjoint (its region volume)
  std::vector<double> times_s;      ///< the output times of the stored states
  ReferenceFlow flow;               ///< the flow, D and form the states hold for
  Eigen::MatrixXd basis_t;          ///< U^T (r_d x n): column i = row i of U (local access)
  Eigen::MatrixXd coefficients;     ///< C (r_d x n_out N_t), column j N_t + k
  Eigen::MatrixXd truncation;       ///< rho (n_out x N_t)
  double svd_tolerance = 0.0;       ///< relative energy tolerance of the truncation
  double integration_rtol = 0.0;    ///< CVODE rtol of the adjoint runs (integrator bdf)
  int crank_nicolson_substeps = 0;  ///< > 0: Crank-Nicolson steps per output interval instead of CVODE
  double offline_s = 0.0;           ///< wall time of compute_output_adjoint

  bool empty() const { return names.empty(); }
  int rank() const { return static_cast<int>(basis_t.rows()); }
  int n_times() const { return static_cast<int>(times_s.size()); }
  /// Index of an output name, -1 if absent.
  int index_of(const std::string& name) const;
  /// True if the stored states hold at these times (same count, each within 1e-9 relative).
  bool matches_times(const std::vector<double>& times_s) const;
};

struct AdjointOptions {
  /// bdf: CVODE on the stacked adjoints (variable order and step, error control: for the
  /// output adjoint, a few functionals over the whole horizon). crank_nicolson: fixed
  /// steps on all functionals as one block with one LU and a Rannacher start (for the
  /// handover: hundreds of functionals over one output interval, where CVODE's stacked
  /// system of n x hundreds costs 30x more). Its time error is not controlled: docs/rom.md
  /// measures it against bdf.
  enum class Integrator { bdf, crank_nicolson };
  Integrator integrator = Integrator::bdf;
  int substeps = 64;                 ///< crank_nicolson: steps per output interval
  int smoothing_half_steps = 4;      ///< crank_nicolson: implicit-Euler half steps first (even)
  double relative_tolerance = 1e-7;  ///< CVODE rtol (the full order's default is 1e-5)
  double absolute_tolerance = 1e-10; ///< relative to max |psi_j(0)|
  int max_order = 4;
  double svd_tolerance = 1e-12;      ///< discarded energy / total energy of Z
};

/// The adjoint runs and their compression (file comment). functionals[j].volume_m3 > 0.
/// @throws InputError for sizes, empty or non-increasing times, non-positive volumes
/// @throws SolverError if CVODE fails
OutputAdjoint compute_output_adjoint(const FullOrderOperators& ops, const ReferenceFlow& flow,
                                     const std::vector<OutputFunctional>& functionals,
                                     const std::vector<double>& times_s, const AdjointOptions& options = {});

/// Outputs of a local initial condition c0 (values at the given dofs, zero elsewhere).
struct AdjointOutputs {
  Eigen::MatrixXd value;  ///< y_j(t_k) (n_out x N_t), in the units of c0 times m^3
  Eigen::MatrixXd bound;  ///< truncation bound of |error| of each value
};
AdjointOutputs evaluate_output_adjoint(const OutputAdjoint& adjoint, const std::vector<int>& dofs,
                                       const Eigen::VectorXd& values);
/// The truncation bounds of every output at output time k for a c0 of Euclidean norm c0_norm,
/// vol_j rho_j(t_k) ||c0||_2: evaluate_output_adjoint's bound(:, k), without the local sum.
/// @throws InputError for k outside the adjoint's times
Eigen::VectorXd adjoint_truncation_bounds(const OutputAdjoint& adjoint, int k, double c0_norm);
/// U^T c0 of c0 given on some dofs: the local sum evaluate_output_adjoint starts from (a caller
/// that folds C into its own data). @throws InputError on dofs out of range or sizes that differ
Eigen::VectorXd adjoint_projection(const OutputAdjoint& adjoint, const std::vector<int>& dofs,
                                   const Eigen::VectorXd& values);

}  // namespace aqueous::rom
