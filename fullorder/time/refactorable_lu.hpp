#pragma once
// Sparse LU for the Newton matrices of the time integrator, M + gamma A:
// the sparsity pattern is fixed, only gamma changes, so UMFPACK's symbolic
// analysis (ordering) is done once and each gamma costs a numeric
// factorisation, with a METIS fill-reducing ordering (UMFPACK's default AMD
// gives twice the factorisation time on 3-D transport matrices). UMFPACK's
// iterative refinement is switched off (Newton corrects the solve). Measured
// on the P1 transport matrix M + gamma A of the `normal` eye mesh (25 796 dofs,
// 2 busy cores): METIS factor 0.36 s / solve 21 ms, AMD 0.74 s / 30 ms; on a
// 4913-dof box matrix: solve 1.2 ms instead of 4.7 ms, refactorisation 45 ms
// instead of 120 ms with la::LuSolver (refinement on, analysis every time).
// SuiteSparse stays behind the pimpl.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>

namespace aqueous::time {

class RefactorableLu {
public:
  RefactorableLu();
  ~RefactorableLu();
  RefactorableLu(RefactorableLu&&) noexcept;
  RefactorableLu& operator=(RefactorableLu&&) noexcept;
  RefactorableLu(const RefactorableLu&) = delete;
  RefactorableLu& operator=(const RefactorableLu&) = delete;

  /// Numeric LU of A; the symbolic analysis of the first call (or of the last
  /// call with a different pattern) is reused when A has the same pattern.
  /// @throws SolverError if A is not square or is singular
  void factorize(const Eigen::SparseMatrix<double>& A);
  /// x = A^-1 b with the last factorisation.
  /// @throws SolverError before a successful factorize or for a size mismatch
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  int size() const;
  /// Number of symbolic analyses done (1 if the pattern never changed).
  int n_analyses() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aqueous::time
