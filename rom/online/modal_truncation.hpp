#pragma once
// Products P zeta(t_n) with a reduced trajectory that skip the modes which have decayed.
//
// The coordinates zeta of the modal path run from the slowest mode to the fastest
// (lti_solver.hpp), so after the first output times an injection's trajectory lives in a
// leading block of them: the bolus-transient modes decay within a few output intervals.
// Per column n the product uses the shortest prefix k_n with
//   tail_n = sum_{i >= k_n} |zeta_in| ||P e_i||_2 <= tolerance * sum_i |zeta_in| ||P e_i||_2,
// and tail_n bounds ||P zeta_n - P_{:,<k_n} zeta_{<k_n,n}||_2 (triangle inequality), so a
// caller that needs a bound adds it (ResidualForm::norms). Neighbouring columns share one
// matrix product with the largest prefix among them (a matrix-vector product per column
// would be slower than the full product), so a column may use more than its own k_n.
// Callers that need only the norms ||P zeta_n|| (the residual and the field norm) use the
// triangular factor R of P instead (R^T R = P^T P): the same prefixes and tails at half the flops.
#include <Eigen/Core>

namespace aqueous::rom {

struct TruncatedProduct {
  Eigen::MatrixXd value;   ///< P zeta with the tail of each column dropped (m x N)
  Eigen::VectorXd tail;    ///< bound of the dropped part's 2-norm, per column
  Eigen::VectorXi prefix;  ///< k_n, the coordinates used per column
};

/// @param[in] P             m x r
/// @param[in] column_norms  ||P e_i||_2 (r)
/// @param[in] zeta          r x N
/// @param[in] tolerance     relative tail (0: the full product, every column)
TruncatedProduct truncated_product(const Eigen::MatrixXd& P, const Eigen::VectorXd& column_norms,
                                   const Eigen::MatrixXd& zeta, double tolerance);

/// R with R^T R = P^T P, upper trapezoidal (min(m, r) x r), from the QR factorisation of P
/// without pivoting (the coordinates keep their order): ||P z|| = ||R z|| for every z, also
/// for every leading block of z, so the norms of a truncated product need only R, whose
/// leading blocks are triangular: about half the flops of the product with P.
Eigen::MatrixXd triangular_factor(const Eigen::MatrixXd& P);

struct TruncatedNorms {
  Eigen::VectorXd squared_norm;  ///< ||P_{:,<k_n} zeta_{<k_n,n}||^2 per column
  Eigen::VectorXd tail;          ///< as TruncatedProduct::tail
  Eigen::VectorXi prefix;        ///< as TruncatedProduct::prefix
};

/// The column norms of truncated_product(P, column_norms, zeta, tolerance) from
/// R = triangular_factor(P): the same prefixes and tails, the squared norms equal to round-off.
TruncatedNorms truncated_norms(const Eigen::MatrixXd& R, const Eigen::VectorXd& column_norms,
                               const Eigen::MatrixXd& zeta, double tolerance);

/// The column norms ||R_{:,<k_n} zeta_{<k_n,n}|| for prefixes k_n given with the trajectory (a
/// truncated free decay, LtiPropagator::free_decay_truncated, whose rows from k_n on are zero):
/// columns share products as in truncated_norms; the tails are the given bounds.
TruncatedNorms truncated_norms_given(const Eigen::MatrixXd& R, const Eigen::MatrixXd& zeta,
                                     const Eigen::VectorXi& prefix, const Eigen::VectorXd& tail);

}  // namespace aqueous::rom
