#pragma once
// Restarted GMRES(m) with right preconditioning, for the non-symmetric systems
// of the fidelity checks (heat with advection, Oseen):
//
//   A M^-1 y = b,  x = M^-1 y
//
// Right preconditioning keeps the minimised residual the true one, ||b - A x||,
// so the stopping test ||b - A x|| <= tol ||b|| needs no extra product.
// Modified Gram-Schmidt Arnoldi with Givens rotations (Saad, Iterative Methods
// for Sparse Linear Systems, 2nd ed., Alg. 6.9/9.5). A and M^-1 are actions
// (std::function), so any factorisation can serve as the preconditioner.
#include <Eigen/Core>

#include <functional>

namespace aqueous::la {

using LinearOperator = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

struct GmresOptions {
  double relative_tolerance = 1e-10;  ///< on ||b - A x|| / ||b||
  int restart = 50;                   ///< Krylov dimension m before a restart
  int max_iterations = 500;           ///< total inner iterations (A applications)
};

struct GmresResult {
  Eigen::VectorXd x;
  int iterations = 0;              ///< inner iterations used
  double relative_residual = 0.0;  ///< ||b - A x|| / ||b|| (recomputed at the end)
};

/// Solves A x = b from the initial guess x0 (empty: zero).
/// @param[in] apply_A             y = A x
/// @param[in] apply_preconditioner z = M^-1 r (identity if empty)
/// @throws SolverError naming the residual reached if the tolerance is not met
///         within options.max_iterations
GmresResult gmres(const LinearOperator& apply_A, const LinearOperator& apply_preconditioner, const Eigen::VectorXd& b,
                  const Eigen::VectorXd& x0 = {}, const GmresOptions& options = {});

}  // namespace aqueous::la
