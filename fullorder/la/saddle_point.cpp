// Saddle-point solvers: bordered UMFPACK LU and Schur-complement PCG (see saddle_point.hpp).
#include "la/saddle_point.hpp"

#include "common/error.hpp"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace aqueous::la {
namespace {

using Matrix = Eigen::SparseMatrix<double>;

void check_shapes(const Matrix& B, Eigen::Index n_u, const Eigen::VectorXd& kernel_weights, const char* who) {
  if (B.cols() != n_u)
    throw SolverError(std::string(who) + ": B has " + std::to_string(B.cols()) + " columns, A has " +
                      std::to_string(n_u) + " rows");
  if (kernel_weights.size() != 0 && kernel_weights.size() != B.rows())
    throw SolverError(std::string(who) + ": kernel weights have size " + std::to_string(kernel_weights.size()) +
                      ", pressure block has " + std::to_string(B.rows()));
}

void check_rhs(const Eigen::VectorXd& f, const Eigen::VectorXd& g, Eigen::Index n_u, Eigen::Index n_p,
               const char* who) {
  if (f.size() != n_u || g.size() != n_p)
    throw SolverError(std::string(who) + ": right-hand side sizes " + std::to_string(f.size()) + " + " +
                      std::to_string(g.size()) + " do not match the system " + std::to_string(n_u) + " + " +
                      std::to_string(n_p));
}

}  // namespace

// ---- direct ---------------------------------------------------------------

DirectSaddlePointSolver::DirectSaddlePointSolver(const Matrix& A, const Matrix& B, Eigen::VectorXd kernel_weights)
    : n_u_(static_cast<int>(A.rows())), n_p_(static_cast<int>(B.rows())), bordered_(kernel_weights.size() != 0) {
  if (A.rows() != A.cols()) throw SolverError("DirectSaddlePointSolver: A is not square");
  check_shapes(B, A.rows(), kernel_weights, "DirectSaddlePointSolver");
  const int n = n_u_ + n_p_ + (bordered_ ? 1 : 0);
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(A.nonZeros() + 2 * B.nonZeros() + 2 * kernel_weights.size()));
  for (int k = 0; k < A.outerSize(); ++k)
    for (Matrix::InnerIterator it(A, k); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
  for (int k = 0; k < B.outerSize(); ++k)
    for (Matrix::InnerIterator it(B, k); it; ++it) {
      t.emplace_back(n_u_ + it.row(), it.col(), it.value());  // B
      t.emplace_back(it.col(), n_u_ + it.row(), it.value());  // B^T
    }
  if (bordered_)
    for (int k = 0; k < n_p_; ++k) {  // [0 m^T 0] row and column: m^T p = 0, B u + lambda m = g
      t.emplace_back(n - 1, n_u_ + k, kernel_weights(k));
      t.emplace_back(n_u_ + k, n - 1, kernel_weights(k));
    }
  Matrix K(n, n);
  K.setFromTriplets(t.begin(), t.end());
  lu_.factorize(K);
}

SaddlePointResult DirectSaddlePointSolver::solve(const Eigen::VectorXd& f, const Eigen::VectorXd& g) const {
  check_rhs(f, g, n_u_, n_p_, "DirectSaddlePointSolver");
  Eigen::VectorXd b = Eigen::VectorXd::Zero(lu_.size());
  b.head(n_u_) = f;
  b.segment(n_u_, n_p_) = g;
  const Eigen::VectorXd x = lu_.solve(b);
  SaddlePointResult r;
  r.u = x.head(n_u_);
  r.p = x.segment(n_u_, n_p_);
  return r;
}

// ---- Schur complement PCG ---------------------------------------------------

SchurComplementSolver::SchurComplementSolver(InverseOperator apply_A_inverse, Matrix B,
                                             InverseOperator apply_preconditioner, Eigen::VectorXd kernel_weights,
                                             SchurOptions options)
    : apply_A_inverse_(std::move(apply_A_inverse)),
      B_(std::move(B)),
      Bt_(B_.transpose()),
      apply_preconditioner_(std::move(apply_preconditioner)),
      kernel_weights_(std::move(kernel_weights)),
      options_(options) {
  check_shapes(B_, B_.cols(), kernel_weights_, "SchurComplementSolver");
}

Eigen::VectorXd SchurComplementSolver::apply_schur(const Eigen::VectorXd& p) const {
  return B_ * apply_A_inverse_(Bt_ * p);
}

void SchurComplementSolver::project(Eigen::VectorXd& r) const {
  // The kernel of B^T is the constant vector 1: a consistent residual has 1^T r = 0.
  if (kernel_weights_.size() == 0) return;
  r -= (r.sum() / kernel_weights_.sum()) * kernel_weights_;
}

SaddlePointResult SchurComplementSolver::solve(const Eigen::VectorXd& f, const Eigen::VectorXd& g) const {
  check_rhs(f, g, B_.cols(), B_.rows(), "SchurComplementSolver");
  const bool kernel = kernel_weights_.size() != 0;
  const double m_sum = kernel ? kernel_weights_.sum() : 1.0;
  auto normalise = [&](Eigen::VectorXd& p) {  // m^T p = 0 (kernel direction is 1)
    if (kernel) p.array() -= kernel_weights_.dot(p) / m_sum;
  };

  const Eigen::VectorXd Ainv_f = apply_A_inverse_(f);
  Eigen::VectorXd r = B_ * Ainv_f - g;  // residual of S p = B A^-1 f - g at p = 0
  project(r);
  SaddlePointResult result;
  result.p = Eigen::VectorXd::Zero(B_.rows());
  Eigen::VectorXd z = apply_preconditioner_(r);
  normalise(z);
  double rz = r.dot(z);
  const double rz0 = rz;
  if (!(rz0 > 0.0)) {  // zero right-hand side (or no pressure coupling): p = 0
    result.u = Ainv_f;
    return result;
  }
  const double target = options_.relative_tolerance * options_.relative_tolerance * rz0;
  Eigen::VectorXd d = z;
  int it = 0;
  while (rz > target) {
    if (it == options_.max_iterations) {
      std::ostringstream os;
      os << "Schur-complement CG did not converge in " << it << " iterations: relative residual "
         << std::sqrt(rz / rz0) << " reached, " << options_.relative_tolerance << " requested";
      throw SolverError(os.str());
    }
    const Eigen::VectorXd Sd = apply_schur(d);
    const double dSd = d.dot(Sd);
    if (!(dSd > 0.0)) {
      std::ostringstream os;
      os << "Schur-complement CG broke down (d^T S d = " << dSd << ") at iteration " << it
         << " with relative residual " << std::sqrt(rz / rz0);
      throw SolverError(os.str());
    }
    const double alpha = rz / dSd;
    result.p += alpha * d;
    r -= alpha * Sd;
    project(r);
    z = apply_preconditioner_(r);
    normalise(z);
    const double rz_new = r.dot(z);
    d = z + (rz_new / rz) * d;
    rz = rz_new;
    ++it;
  }
  normalise(result.p);
  result.iterations = it;
  result.relative_residual = std::sqrt(std::max(rz, 0.0) / rz0);
  result.u = apply_A_inverse_(f - Bt_ * result.p);
  return result;
}

// ---- block-diagonal SPD ---------------------------------------------------------

RepeatedBlockSpdSolver::RepeatedBlockSpdSolver(const Matrix& L, int n_blocks)
    : block_(L), n_blocks_(n_blocks), block_size_(static_cast<int>(L.rows())) {
  if (n_blocks < 1) throw SolverError("RepeatedBlockSpdSolver: need at least one block");
}

Eigen::VectorXd RepeatedBlockSpdSolver::solve(const Eigen::VectorXd& b) const {
  if (b.size() != size())
    throw SolverError("RepeatedBlockSpdSolver: right-hand side has " + std::to_string(b.size()) + " rows, need " +
                      std::to_string(size()));
  const Eigen::Map<const Eigen::MatrixXd> columns(b.data(), block_size_, n_blocks_);
  const Eigen::MatrixXd x = block_.solve_columns(columns);
  return Eigen::Map<const Eigen::VectorXd>(x.data(), x.size());
}

}  // namespace aqueous::la
