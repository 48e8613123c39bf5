// Saddle-point solvers: bordered UMFPACK LU and Schur-complement PCG (see saddle_point.hpp).
#include "aqueous/la/saddle_point.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>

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

namespace {

SchurComplementSolver::BlockOperators column_by_column(SchurComplementSolver::InverseOperator A_inverse,
                                                       SchurComplementSolver::InverseOperator preconditioner) {
  auto wrap = [](SchurComplementSolver::InverseOperator op) {
    return [op = std::move(op)](const Eigen::MatrixXd& B) {
      Eigen::MatrixXd X(B.rows(), B.cols());
      for (Eigen::Index j = 0; j < B.cols(); ++j) X.col(j) = op(B.col(j));
      return X;
    };
  };
  return {wrap(std::move(A_inverse)), wrap(std::move(preconditioner))};
}

}  // namespace

SchurComplementSolver::SchurComplementSolver(InverseOperator apply_A_inverse, Matrix B,
                                             InverseOperator apply_preconditioner, Eigen::VectorXd kernel_weights,
                                             SchurOptions options)
    : SchurComplementSolver(column_by_column(std::move(apply_A_inverse), std::move(apply_preconditioner)),
                            std::move(B), std::move(kernel_weights), options) {}

SchurComplementSolver::SchurComplementSolver(BlockOperators operators, Matrix B, Eigen::VectorXd kernel_weights,
                                             SchurOptions options)
    : apply_A_inverse_(std::move(operators.apply_A_inverse)),
      B_(std::move(B)),
      Bt_(B_.transpose()),
      apply_preconditioner_(std::move(operators.apply_preconditioner)),
      kernel_weights_(std::move(kernel_weights)),
      options_(options) {
  check_shapes(B_, B_.cols(), kernel_weights_, "SchurComplementSolver");
}

void SchurComplementSolver::project(Eigen::Ref<Eigen::VectorXd> r) const {
  // The kernel of B^T is the constant vector 1: a consistent residual has 1^T r = 0.
  if (kernel_weights_.size() == 0) return;
  r -= (r.sum() / kernel_weights_.sum()) * kernel_weights_;
}

void SchurComplementSolver::normalise(Eigen::Ref<Eigen::VectorXd> p) const {
  if (kernel_weights_.size() == 0) return;
  p.array() -= kernel_weights_.dot(p) / kernel_weights_.sum();
}

SaddlePointResult SchurComplementSolver::solve(const Eigen::VectorXd& f, const Eigen::VectorXd& g) const {
  check_rhs(f, g, B_.cols(), B_.rows(), "SchurComplementSolver");
  return std::move(solve_many(f, g).front());
}

std::vector<SaddlePointResult> SchurComplementSolver::solve_many(const Eigen::MatrixXd& F,
                                                                 const Eigen::MatrixXd& G) const {
  const Eigen::Index n_u = B_.cols(), n_p = B_.rows(), k = F.cols();
  if (F.rows() != n_u || G.rows() != n_p || G.cols() != k || k == 0)
    throw SolverError("SchurComplementSolver: right-hand sides " + std::to_string(F.rows()) + "x" +
                      std::to_string(F.cols()) + " + " + std::to_string(G.rows()) + "x" + std::to_string(G.cols()) +
                      " do not match the system " + std::to_string(n_u) + " + " + std::to_string(n_p));
  if (options_.block_krylov && k > 1) return solve_block(F, G);
  // One CG per column j, all advanced together: the columns still iterating ("active")
  // are gathered so that A^-1 and P^-1 act on all of them in one call.
  const Eigen::MatrixXd Ainv_F = apply_A_inverse_(F);
  Eigen::MatrixXd R = B_ * Ainv_F - G;  // residuals of S p = B A^-1 f - g at p = 0
  for (Eigen::Index j = 0; j < k; ++j) project(R.col(j));
  Eigen::MatrixXd Z = apply_preconditioner_(R);
  for (Eigen::Index j = 0; j < k; ++j) normalise(Z.col(j));
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n_p, k);
  Eigen::MatrixXd D = Z;
  std::vector<double> rz(k), rz0(k), target(k);
  std::vector<int> iterations(k, 0);
  std::vector<Eigen::Index> active;
  for (Eigen::Index j = 0; j < k; ++j) {
    rz[j] = rz0[j] = R.col(j).dot(Z.col(j));
    target[j] = options_.relative_tolerance * options_.relative_tolerance * rz0[j];
    // rz0 <= 0: zero right-hand side (or no pressure coupling): p = 0
    if (rz0[j] > 0.0 && rz[j] > target[j]) active.push_back(j);
  }
  auto column_note = [k](Eigen::Index j) { return k > 1 ? " (right-hand side " + std::to_string(j) + ")" : std::string(); };
  for (int it = 0; !active.empty(); ++it) {
    const auto m = static_cast<Eigen::Index>(active.size());
    if (it == options_.max_iterations) {
      const Eigen::Index j = active.front();
      std::ostringstream os;
      os << "Schur-complement CG did not converge in " << it << " iterations: relative residual "
         << std::sqrt(rz[j] / rz0[j]) << " reached, " << options_.relative_tolerance << " requested"
         << column_note(j);
      throw SolverError(os.str());
    }
    Eigen::MatrixXd Da(n_p, m);
    for (Eigen::Index a = 0; a < m; ++a) Da.col(a) = D.col(active[a]);
    const Eigen::MatrixXd SD = B_ * apply_A_inverse_(Bt_ * Da);  // S d for every active column
    Eigen::MatrixXd Ra(n_p, m);
    for (Eigen::Index a = 0; a < m; ++a) {
      const Eigen::Index j = active[a];
      const double dSd = Da.col(a).dot(SD.col(a));
      if (!(dSd > 0.0)) {
        std::ostringstream os;
        os << "Schur-complement CG broke down (d^T S d = " << dSd << ") at iteration " << it
           << " with relative residual " << std::sqrt(rz[j] / rz0[j]) << column_note(j);
        throw SolverError(os.str());
      }
      const double alpha = rz[j] / dSd;
      P.col(j) += alpha * Da.col(a);
      R.col(j) -= alpha * SD.col(a);
      project(R.col(j));
      Ra.col(a) = R.col(j);
    }
    Eigen::MatrixXd Za = apply_preconditioner_(Ra);
    std::vector<Eigen::Index> still;
    for (Eigen::Index a = 0; a < m; ++a) {
      const Eigen::Index j = active[a];
      normalise(Za.col(a));
      const double rz_new = Ra.col(a).dot(Za.col(a));
      D.col(j) = Za.col(a) + (rz_new / rz[j]) * D.col(j);
      rz[j] = rz_new;
      iterations[j] = it + 1;
      if (rz[j] > target[j]) still.push_back(j);
    }
    active = std::move(still);
  }
  for (Eigen::Index j = 0; j < k; ++j) normalise(P.col(j));
  const Eigen::MatrixXd U = apply_A_inverse_(F - Bt_ * P);
  std::vector<SaddlePointResult> results(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    auto& r = results[j];
    r.p = P.col(j);
    r.iterations = iterations[j];
    r.relative_residual = rz0[j] > 0.0 ? std::sqrt(std::max(rz[j], 0.0) / rz0[j]) : 0.0;
    // A zero right-hand side needs no correction: u = A^-1 f exactly as before the CG.
    r.u = rz0[j] > 0.0 ? Eigen::VectorXd(U.col(j)) : Eigen::VectorXd(Ainv_F.col(j));
  }
  return results;
}

std::vector<SaddlePointResult> SchurComplementSolver::solve_block(const Eigen::MatrixXd& F,
                                                                  const Eigen::MatrixXd& G) const {
  // Breakdown-free block PCG (Ji & Li 2017): the search block is re-orthonormalised
  // (rank-revealing QR) every iteration, so directions that became dependent (e.g.
  // a converged column) are dropped instead of breaking down.
  const Eigen::Index n_p = B_.rows(), k = F.cols();
  const Eigen::MatrixXd Ainv_F = apply_A_inverse_(F);
  Eigen::MatrixXd R = B_ * Ainv_F - G;
  for (Eigen::Index j = 0; j < k; ++j) project(R.col(j));
  Eigen::MatrixXd Z = apply_preconditioner_(R);
  for (Eigen::Index j = 0; j < k; ++j) normalise(Z.col(j));
  std::vector<double> rz0(k), rz(k);
  for (Eigen::Index j = 0; j < k; ++j) rz0[j] = rz[j] = R.col(j).dot(Z.col(j));
  auto converged = [&](Eigen::Index j) {
    return !(rz0[j] > 0.0) || rz[j] <= options_.relative_tolerance * options_.relative_tolerance * rz0[j];
  };
  // Columns scaled to unit initial residual, so the rank test compares like with like.
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(k);
  for (Eigen::Index j = 0; j < k; ++j)
    if (rz0[j] > 0.0) scale(j) = 1.0 / std::sqrt(rz0[j]);
  R = R * scale.asDiagonal();
  Z = Z * scale.asDiagonal();
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n_p, k);
  auto orth = [](const Eigen::MatrixXd& W) {
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W);
    const double r00 = qr.matrixR().rows() ? std::abs(qr.matrixR()(0, 0)) : 0.0;
    Eigen::Index rank = 0;
    for (Eigen::Index i = 0; i < W.cols(); ++i)
      if (std::abs(qr.matrixR()(i, i)) > 1e-12 * r00) ++rank;
    Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(W.rows(), rank);
    return Q;
  };
  Eigen::MatrixXd P = orth(Z);
  int it = 0;
  auto all_converged = [&]() {
    for (Eigen::Index j = 0; j < k; ++j)
      if (!converged(j)) return false;
    return true;
  };
  while (!all_converged() && P.cols() > 0) {
    if (it == options_.max_iterations) {
      Eigen::Index worst = 0;
      for (Eigen::Index j = 0; j < k; ++j)
        if (rz0[j] > 0 && rz[j] / rz0[j] > rz[worst] / std::max(rz0[worst], 1e-300)) worst = j;
      std::ostringstream os;
      os << "Schur-complement block CG did not converge in " << it << " iterations: relative residual "
         << std::sqrt(rz[worst] / rz0[worst]) << " reached, " << options_.relative_tolerance << " requested"
         << " (right-hand side " << worst << ")";
      throw SolverError(os.str());
    }
    const Eigen::MatrixXd Q = B_ * apply_A_inverse_(Bt_ * P);
    const Eigen::MatrixXd PtQ = P.transpose() * Q;
    const Eigen::LLT<Eigen::MatrixXd> llt(PtQ);
    if (llt.info() != Eigen::Success) {
      std::ostringstream os;
      os << "Schur-complement block CG broke down (P^T S P not positive definite) at iteration " << it;
      throw SolverError(os.str());
    }
    const Eigen::MatrixXd alpha = llt.solve(P.transpose() * R);
    X += P * alpha;
    R -= Q * alpha;
    for (Eigen::Index j = 0; j < k; ++j) project(R.col(j));
    Z = apply_preconditioner_(R);
    for (Eigen::Index j = 0; j < k; ++j) {
      normalise(Z.col(j));
      rz[j] = R.col(j).dot(Z.col(j)) * rz0[j];  // back to the unscaled residual
    }
    ++it;
    const Eigen::MatrixXd beta = -llt.solve(Q.transpose() * Z);
    P = orth(Z + P * beta);
  }
  if (!all_converged()) {
    Eigen::Index worst = 0;
    for (Eigen::Index j = 0; j < k; ++j)
      if (!converged(j)) worst = j;
    std::ostringstream os;
    os << "Schur-complement block CG lost all search directions at iteration " << it << " with relative residual "
       << std::sqrt(rz[worst] / rz0[worst]) << " (right-hand side " << worst << ")";
    throw SolverError(os.str());
  }
  X = X * scale.cwiseInverse().asDiagonal();
  for (Eigen::Index j = 0; j < k; ++j) normalise(X.col(j));
  const Eigen::MatrixXd U = apply_A_inverse_(F - Bt_ * X);
  std::vector<SaddlePointResult> results(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    results[j].p = X.col(j);
    results[j].u = U.col(j);
    results[j].iterations = rz0[j] > 0.0 ? it : 0;
    results[j].relative_residual = rz0[j] > 0.0 ? std::sqrt(std::max(rz[j], 0.0) / rz0[j]) : 0.0;
  }
  return results;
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

Eigen::MatrixXd RepeatedBlockSpdSolver::solve_columns(const Eigen::MatrixXd& B) const {
  if (B.rows() != size())
    throw SolverError("RepeatedBlockSpdSolver: right-hand sides have " + std::to_string(B.rows()) + " rows, need " +
                      std::to_string(size()));
  // Column-major storage: the blocks of all columns are the columns of a block_size x (n_blocks k) matrix.
  const Eigen::Map<const Eigen::MatrixXd> columns(B.data(), block_size_, n_blocks_ * B.cols());
  Eigen::MatrixXd X = block_.solve_columns(columns);
  X.resize(B.rows(), B.cols());
  return X;
}

}  // namespace aqueous::la
