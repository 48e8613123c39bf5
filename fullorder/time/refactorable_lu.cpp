// UMFPACK LU with a reused symbolic analysis (see refactorable_lu.hpp).
#include "aqueous/time/refactorable_lu.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/UmfPackSupport>

#include <string>
#include <vector>

namespace aqueous::time {

using Matrix = Eigen::SparseMatrix<double>;

struct RefactorableLu::Impl {
  Eigen::UmfPackLU<Matrix> lu;
  Matrix A;                        ///< the factorised matrix (UMFPACK keeps pointers into it)
  std::vector<int> outer, inner;   ///< pattern of the last analysis
  int n = 0;
  int n_analyses = 0;
  bool factorised = false;
};

RefactorableLu::RefactorableLu() : impl_(std::make_unique<Impl>()) {
  impl_->lu.umfpackControl()(UMFPACK_IRSTEP) = 0;  // no iterative refinement
  impl_->lu.umfpackControl()(UMFPACK_ORDERING) = UMFPACK_ORDERING_METIS;
}
RefactorableLu::~RefactorableLu() = default;
RefactorableLu::RefactorableLu(RefactorableLu&&) noexcept = default;
RefactorableLu& RefactorableLu::operator=(RefactorableLu&&) noexcept = default;

void RefactorableLu::factorize(const Eigen::SparseMatrix<double>& A) {
  Impl& m = *impl_;
  if (A.rows() != A.cols() || A.rows() == 0)
    throw SolverError("RefactorableLu: matrix is " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) +
                      ", need a non-empty square matrix");
  m.factorised = false;
  m.A = A;
  m.A.makeCompressed();
  const std::vector<int> outer(m.A.outerIndexPtr(), m.A.outerIndexPtr() + m.A.outerSize() + 1);
  const std::vector<int> inner(m.A.innerIndexPtr(), m.A.innerIndexPtr() + m.A.nonZeros());
  if (m.n_analyses == 0 || outer != m.outer || inner != m.inner) {
    m.lu.analyzePattern(m.A);
    if (m.lu.info() != Eigen::Success) {  // METIS unavailable or failed: UMFPACK's default ordering
      m.lu.umfpackControl()(UMFPACK_ORDERING) = UMFPACK_ORDERING_AMD;
      m.lu.analyzePattern(m.A);
    }
    if (m.lu.info() != Eigen::Success) throw SolverError("RefactorableLu: UMFPACK symbolic analysis failed");
    m.outer = outer;
    m.inner = inner;
    ++m.n_analyses;
  }
  m.lu.factorize(m.A);
  if (m.lu.info() != Eigen::Success)
    throw SolverError("RefactorableLu: matrix singular or UMFPACK factorisation failed (" +
                      std::to_string(A.rows()) + " unknowns)");
  m.n = static_cast<int>(A.rows());
  m.factorised = true;
}

Eigen::VectorXd RefactorableLu::solve(const Eigen::VectorXd& b) const {
  const Impl& m = *impl_;
  if (!m.factorised) throw SolverError("RefactorableLu: solve called before a successful factorize");
  if (b.size() != m.n)
    throw SolverError("RefactorableLu: right-hand side has " + std::to_string(b.size()) + " rows, matrix has " +
                      std::to_string(m.n));
  Eigen::VectorXd x = m.lu.solve(b);
  if (m.lu.info() != Eigen::Success) throw SolverError("RefactorableLu: UMFPACK solve failed");
  return x;
}

int RefactorableLu::size() const { return impl_->n; }
int RefactorableLu::n_analyses() const { return impl_->n_analyses; }

}  // namespace aqueous::time
