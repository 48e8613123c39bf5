#pragma once
// Direct sparse solvers: factorise once, solve many right-hand sides.
//
//   SpdSolver  symmetric positive definite A = L L^T   (CHOLMOD, supernodal)
//   LuSolver   general square A = P L U Q              (UMFPACK)
// SuiteSparse stays behind a pimpl: including this header needs only Eigen.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>

namespace aqueous::la {

class SpdSolver {
public:
  SpdSolver();
  /// Factorises A (see factorize).
  explicit SpdSolver(const Eigen::SparseMatrix<double>& A);
  ~SpdSolver();
  SpdSolver(SpdSolver&&) noexcept;
  SpdSolver& operator=(SpdSolver&&) noexcept;
  SpdSolver(const SpdSolver&) = delete;
  SpdSolver& operator=(const SpdSolver&) = delete;

  /// Cholesky factorisation of A; only the lower triangle of A is read.
  /// @throws SolverError if A is not square, not positive definite, or CHOLMOD fails
  void factorize(const Eigen::SparseMatrix<double>& A);
  /// Solution of A x = b with the last factorisation.
  /// @throws SolverError if nothing is factorised or the size of b is wrong
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// Solutions for the columns of B.
  Eigen::MatrixXd solve_columns(const Eigen::MatrixXd& B) const;
  /// Size of the factorised matrix (0 before factorize).
  int size() const;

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
