#pragma once
// Solvers for symmetric saddle-point systems (e.g. Stokes after Dirichlet
// elimination):
//
//   [ A  B^T ] [u]   [f]        A  n_u x n_u, symmetric positive definite
//   [ B  0   ] [p] = [g]        B  n_p x n_u
//
// Optionally the pressure is only defined up to a constant: the kernel of B^T
// is the all-ones vector 1 (Lagrange pressure, pure-Dirichlet Stokes). Then the caller passes kernel weights m (for P1 pressure
// m_k = int phi_k dx), the pressure is normalised by m^T p = 0, and the part of
// g incompatible with the kernel (1^T g != 0, e.g. interpolated boundary data
// whose discrete flux is not exactly zero) is spread as lambda m over the
// continuity rows: B u + lambda m = g, the least-squares consistent choice.
//
//   DirectSaddlePointSolver  UMFPACK LU of the whole matrix (bordered by the
//                            row/column [0 m^T; ...] with a kernel). Small meshes.
//   SchurComplementSolver    A factorised once (any A^-1 action, typically
//                            CHOLMOD), preconditioned CG on the pressure Schur
//                            complement
//                               S p = B A^-1 f - g,   S = B A^-1 B^T,
//                            then u = A^-1 (f - B^T p). Preconditioner: the
//                            action of an SPD P^-1 ~ S^-1 (for Stokes the inverse
//                            pressure mass matrix scaled by 1/mu; for Brinkman
//                            flow plus an inverse pressure Laplacian, see
//                            physics/stokes.hpp), typically factorised once.
//                            Each CG iteration costs one A^-1 and one P^-1 application.
//                            solve_many runs one CG per right-hand side in
//                            lockstep: every iteration applies A^-1 and P^-1 to
//                            the still active columns at once (one multi-column
//                            triangular solve, which reads the factor once: on
//                            the eye's `coarse` preset 4 columns cost ~1.6x one).
//                            Each column follows exactly its own single-RHS CG
//                            (own alpha, beta, stopping test), so the results
//                            equal those of solve() column by column up to
//                            round-off (no shared Krylov space as in block CG).
//                            With SchurOptions::block_krylov it runs one
//                            breakdown-free block PCG (Ji & Li 2017) instead:
//                            the columns share the Krylov space, which cuts
//                            the iterations (eye, coarse: 75 instead of up to
//                            133) and agrees with solve() to the tolerance.
// Both factorise once and solve any number of right-hand sides.
#include "aqueous/la/sparse_solver.hpp"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace aqueous::la {

/// Result of one saddle-point solve.
struct SaddlePointResult {
  Eigen::VectorXd u;               ///< primal block (velocity), size n_u
  Eigen::VectorXd p;               ///< multiplier block (pressure), size n_p
  int iterations = 0;              ///< CG iterations (0 for the direct solver)
  double relative_residual = 0.0;  ///< CG: final preconditioned residual / initial one; direct: 0
};

/// Full-matrix LU (UMFPACK).
class DirectSaddlePointSolver {
public:
  /// Builds and factorises [A B^T; B 0] (bordered by the kernel constraint if
  /// kernel_weights is non-empty).
  /// @param[in] A               n_u x n_u (only symmetric use is assumed, not checked)
  /// @param[in] B               n_p x n_u
  /// @param[in] kernel_weights  empty, or size n_p (see file comment)
  /// @throws SolverError if the factorisation fails (singular matrix)
  DirectSaddlePointSolver(const Eigen::SparseMatrix<double>& A, const Eigen::SparseMatrix<double>& B,
                          Eigen::VectorXd kernel_weights = {});
  /// Solution for the right-hand side (f, g).
  /// @throws SolverError on a size mismatch
  SaddlePointResult solve(const Eigen::VectorXd& f, const Eigen::VectorXd& g) const;
  int n_u() const { return n_u_; }
  int n_p() const { return n_p_; }

private:
  int n_u_, n_p_;
  bool bordered_;
  LuSolver lu_;
};

struct SchurOptions {
  double relative_tolerance = 1e-10;  ///< on the preconditioned residual norm (r^T P^-1 r)^1/2
  int max_iterations = 1000;
  /// solve_many: one block CG on a Krylov space shared by all columns (breakdown-free
  /// block CG, Ji & Li 2017) instead of lockstep CGs. Same stopping test per column, so
  /// the results agree with solve() to the tolerance, not to round-off.
  bool block_krylov = false;
};

/// Preconditioned CG on the pressure Schur complement.
class SchurComplementSolver {
public:
  /// x = A^-1 b; must be linear and exact to round-off (a direct factorisation).
  using InverseOperator = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;
  /// X = A^-1 B column by column (same contract), e.g. SpdSolver::solve_columns.
  using BlockInverseOperator = std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>;
  /// The two operators in their multi-column form.
  struct BlockOperators {
    BlockInverseOperator apply_A_inverse;       ///< A^-1 on the columns
    BlockInverseOperator apply_preconditioner;  ///< P^-1 on the columns
  };

  /// @param[in] apply_A_inverse       A^-1 action (copied; whatever it captures must outlive this object)
  /// @param[in] B                     n_p x n_u (copied)
  /// @param[in] apply_preconditioner  P^-1 action, SPD, P ~ S (same ownership rule)
  /// @param[in] kernel_weights        empty, or size n_p (see file comment)
  SchurComplementSolver(InverseOperator apply_A_inverse, Eigen::SparseMatrix<double> B,
                        InverseOperator apply_preconditioner, Eigen::VectorXd kernel_weights = {},
                        SchurOptions options = {});
  /// Same with multi-column operators, which solve_many uses for all active columns at once.
  SchurComplementSolver(BlockOperators operators, Eigen::SparseMatrix<double> B, Eigen::VectorXd kernel_weights = {},
                        SchurOptions options = {});
  /// Solution for the right-hand side (f, g).
  /// @throws SolverError naming the residual reached if CG does not converge
  ///         within options.max_iterations, or if S loses positivity
  SaddlePointResult solve(const Eigen::VectorXd& f, const Eigen::VectorXd& g) const;
  /// Solutions for the columns of (F, G) by lockstep CG (see file comment).
  /// @param[in] F  n_u x k,  G  n_p x k (same k >= 1)
  /// @return k results, each as solve() would return it up to round-off
  /// @throws SolverError as solve() (naming the column), or on a size mismatch
  std::vector<SaddlePointResult> solve_many(const Eigen::MatrixXd& F, const Eigen::MatrixXd& G) const;
  const SchurOptions& options() const { return options_; }

private:
  std::vector<SaddlePointResult> solve_block(const Eigen::MatrixXd& F, const Eigen::MatrixXd& G) const;
  void project(Eigen::Ref<Eigen::VectorXd> r) const;  ///< removes the kernel component of a residual
  void normalise(Eigen::Ref<Eigen::VectorXd> p) const;  ///< m^T p = 0 if there is a kernel

  BlockInverseOperator apply_A_inverse_;
  Eigen::SparseMatrix<double> B_;
  Eigen::SparseMatrix<double> Bt_;
  BlockInverseOperator apply_preconditioner_;
  Eigen::VectorXd kernel_weights_;
  SchurOptions options_;
};

/// A block-diagonal SPD matrix diag(L, L, ..., L) (n_blocks copies of one
/// scalar block, e.g. the vector Laplacian without grad-div coupling):
/// factorises L once and solves the blocks as columns. Memory and time of one
/// scalar factorisation instead of a n_blocks times larger one.
class RepeatedBlockSpdSolver {
public:
  /// @throws SolverError if L is not SPD
  RepeatedBlockSpdSolver(const Eigen::SparseMatrix<double>& L, int n_blocks);
  /// x = diag(L..L)^-1 b, b of size n_blocks * L.rows() (block after block).
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// The same for each column of B (one multi-column solve of n_blocks * B.cols() columns).
  Eigen::MatrixXd solve_columns(const Eigen::MatrixXd& B) const;
  int size() const { return n_blocks_ * block_size_; }
  /// Factorisation counts of the one scalar block L.
  const SpdFactorStats& block_stats() const { return block_.stats(); }

private:
  SpdSolver block_;
  int n_blocks_, block_size_;
};

}  // namespace aqueous::la
