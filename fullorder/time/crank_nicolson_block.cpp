// Block Crank-Nicolson with a shared LU (see crank_nicolson_block.hpp).
#include "aqueous/time/crank_nicolson_block.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/SparseLU>

#include <string>

namespace aqueous::time {

struct BlockCrankNicolson::Impl {
  BlockCrankNicolson::Sparse mass;
  BlockCrankNicolson::Sparse explicit_part;  // M - h/2 A
  Eigen::SparseLU<BlockCrankNicolson::Sparse, Eigen::COLAMDOrdering<int>> lu;
};

BlockCrankNicolson::~BlockCrankNicolson() = default;
BlockCrankNicolson::BlockCrankNicolson(BlockCrankNicolson&&) noexcept = default;
BlockCrankNicolson& BlockCrankNicolson::operator=(BlockCrankNicolson&&) noexcept = default;

BlockCrankNicolson::BlockCrankNicolson(const Sparse& M, const Sparse& A, double step)
    : step_(step), impl_(std::make_unique<Impl>()) {
  if (!(step > 0.0)) throw InputError("Crank-Nicolson: step must be > 0, got " + std::to_string(step));
  if (M.rows() != M.cols() || A.rows() != M.rows() || A.cols() != M.cols())
    throw InputError("Crank-Nicolson: M and A must be square and of one size");
  impl_->mass = M;
  impl_->explicit_part = M - 0.5 * step * A;
  // Eigen's supernodal SparseLU: its solve with many right-hand sides is 5x faster than
  // UMFPACK's column by column (la::LuSolver) on the coarse eye (200 columns: 0.58 vs 2.9 s)
  impl_->lu.compute(Sparse(M + 0.5 * step * A));
  if (impl_->lu.info() != Eigen::Success) throw SolverError("Crank-Nicolson: M + h/2 A is singular");
}

void BlockCrankNicolson::step(Eigen::MatrixXd& X) const {
  const Eigen::MatrixXd b = impl_->explicit_part * X;  // evaluated first: SparseLU would redo the product per column
  X = impl_->lu.solve(b);
}

void BlockCrankNicolson::implicit_euler_half_step(Eigen::MatrixXd& X) const {
  const Eigen::MatrixXd b = impl_->mass * X;
  X = impl_->lu.solve(b);
}

}  // namespace aqueous::time
