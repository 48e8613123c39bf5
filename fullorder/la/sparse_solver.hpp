#pragma once
// Direct sparse solvers: factorise once, solve many right-hand sides.
//
//   SpdSolver  symmetric positive definite A = L L^T   (CHOLMOD, supernodal)
//   LuSolver   general square A = P L U Q              (UMFPACK)
// SuiteSparse stays behind a pimpl: including this header needs only Eigen.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <string>

namespace aqueous::la {

/// What the last SpdSolver::factorize did (CHOLMOD's own counts).
struct SpdFactorStats {
  double nonzeros = 0;     ///< entries of the factor L
  double flops = 0;        ///< floating-point operations of the numeric factorisation
  std::string ordering;    ///< fill-reducing ordering CHOLMOD selected ("amd", "metis", "nesdis", ...)
  double analyze_s = 0;    ///< wall time of ordering + symbolic factorisation [s]
  double factorize_s = 0;  ///< wall time of the numeric factorisation [s]
};

class SpdSolver {
public:
  /// Fill-reducing ordering of the factorisation.
  enum class Ordering {
    automatic,  ///< CHOLMOD's default: AMD, and METIS as well if AMD's fill is high (keeps the better)
    amd,        ///< approximate minimum degree only (cheap to compute; more fill on 3-D meshes)
    metis,      ///< METIS nested dissection only (skips the AMD trial: large 3-D FE matrices)
  };

  SpdSolver();
  /// Factorises A (see factorize).
  explicit SpdSolver(const Eigen::SparseMatrix<double>& A, Ordering ordering = Ordering::automatic);
  ~SpdSolver();
  SpdSolver(SpdSolver&&) noexcept;
  SpdSolver& operator=(SpdSolver&&) noexcept;
  SpdSolver(const SpdSolver&) = delete;
  SpdSolver& operator=(const SpdSolver&) = delete;

  /// Cholesky factorisation of A; only the lower triangle of A is read. The
  /// ordering sees the sparsity pattern, explicit zeros included.
  /// @throws SolverError if A is not square, not positive definite, or CHOLMOD fails
  void factorize(const Eigen::SparseMatrix<double>& A, Ordering ordering = Ordering::automatic);
  /// Solution of A x = b with the last factorisation.
  /// @throws SolverError if nothing is factorised or the size of b is wrong
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// Solutions for the columns of B.
  Eigen::MatrixXd solve_columns(const Eigen::MatrixXd& B) const;
  /// Size of the factorised matrix (0 before factorize).
  int size() const;
  /// Counts and times of the last factorisation.
  const SpdFactorStats& stats() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class LuSolver {
public:
  LuSolver();
  /// Factorises A (see factorize).
  explicit LuSolver(const Eigen::SparseMatrix<double>& A);
  ~LuSolver();
  LuSolver(LuSolver&&) noexcept;
  LuSolver& operator=(LuSolver&&) noexcept;
  LuSolver(const LuSolver&) = delete;
  LuSolver& operator=(const LuSolver&) = delete;

  /// LU factorisation of a general square A.
  /// @throws SolverError if A is not square, is singular, or UMFPACK fails
  void factorize(const Eigen::SparseMatrix<double>& A);
  /// Solution of A x = b with the last factorisation.
  /// @throws SolverError if nothing is factorised or the size of b is wrong
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// Solutions for the columns of B.
  Eigen::MatrixXd solve_columns(const Eigen::MatrixXd& B) const;
  int size() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aqueous::la
