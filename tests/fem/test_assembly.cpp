// Generic assembly building blocks: mixed spaces, block offsets, Dirichlet
// right-hand-side correction, determinism of the parallel loop.
#include "fem_test_utils.hpp"

#include "aqueous/common/error.hpp"

#include "aqueous/fem/norms.hpp"

#include <gtest/gtest.h>

namespace aqueous::fem {
namespace {

TEST(Assembly, MixedP1P2DivergenceLikeBlock) {
  // B(i, j) = int psi_i d(phi_j)/dx with psi in P1 (rows), phi in P2 (columns),
  // the shape of a Stokes pressure-velocity block.
  const mesh::Mesh m = test::perturbed_box_mesh(3, 0.2, 31);
  const FESpace p1(m, 1), p2(m, 2);
  const SparseMatrix B = assemble_cell_matrix(p1, p2, 2, [](const CellValues& row, const CellValues& col, Eigen::MatrixXd& local) {
    for (int q = 0; q < row.n_points(); ++q)
      local.noalias() += row.jxw(q) * row.shape_values(q) * col.gradients(q).col(0).transpose();
  });
  ASSERT_EQ(B.rows(), p1.n_dofs());
  ASSERT_EQ(B.cols(), p2.n_dofs());
  // u = x^2 y: int psi d/dx u summed over psi (partition of unity) = int 2 x y = 1/2.
  const Eigen::VectorXd u = interpolate(p2, [](const Eigen::Vector3d& x) { return x(0) * x(0) * x(1); });
  EXPECT_NEAR((B * u).sum(), 0.5, 1e-13);
  // P1 test function psi = z: int z * 2 x y = 1/4.
  const Eigen::VectorXd z = interpolate(p1, [](const Eigen::Vector3d& x) { return x(2); });
  EXPECT_NEAR(z.dot(B * u), 0.25, 1e-13);
}

TEST(Assembly, BlockOffsetsInOneSink) {
  const mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {1, 1, 1}, 3, 3, 3);
  const FESpace p2(m, 2);
  const int n = p2.n_dofs();
  const auto kernel = [](const CellValues& v, const CellValues&, Eigen::MatrixXd& local) {
    for (int q = 0; q < v.n_points(); ++q) local.noalias() += v.jxw(q) * v.gradients(q) * v.gradients(q).transpose();
  };
  TripletSink first(0, 0), second(n, n);
  assemble_cell_matrix(p2, p2, 2, kernel, first);
  assemble_cell_matrix(p2, p2, 2, kernel, second);
  first.append(std::move(second));
  const SparseMatrix block = first.to_matrix(2 * n, 2 * n);
  const SparseMatrix K = assemble_stiffness(p2, 1.0);
  EXPECT_NEAR((SparseMatrix(block.topLeftCorner(n, n)) - K).norm(), 0.0, 1e-13);
  EXPECT_NEAR((SparseMatrix(block.bottomRightCorner(n, n)) - K).norm(), 0.0, 1e-13);
  EXPECT_EQ(SparseMatrix(block.topRightCorner(n, n)).nonZeros(), 0);
}

TEST(Assembly, DirichletRhsCorrectionMatchesFullElimination) {
  const mesh::Mesh m = test::perturbed_box_mesh(3, 0.2, 32);
  const FESpace p2(m, 2);
  const SparseMatrix K = assemble_stiffness(p2, 1.0) + assemble_mass(p2, 1.0);
  const std::vector<int> fixed = dirichlet_dofs(p2, {1, 4});
  EXPECT_EQ(static_cast<int>(fixed.size()), 2 * 7 * 7 - 7);  // two P2 sides (7 x 7 nodes) sharing an edge
  Eigen::VectorXd g = Eigen::VectorXd::Zero(p2.n_dofs());
  interpolate_at(p2, fixed, [](const Eigen::Vector3d& x) { return 1.0 + x(1) * x(2); }, g);
  const Eigen::VectorXd b0 = assemble_load(p2, [](const Eigen::Vector3d& x) { return x(0); });
  SparseMatrix A = K;
  Eigen::VectorXd b1 = b0, b2 = b0;
  apply_dirichlet(A, b1, fixed, g);
  apply_dirichlet_rhs(K, b2, fixed, g);
  EXPECT_NEAR((b1 - b2).cwiseAbs().maxCoeff(), 0.0, 0.0);
  EXPECT_NEAR((SparseMatrix(A.transpose()) - A).norm(), 0.0, 1e-15);  // still symmetric
  const Eigen::VectorXd u = la::SpdSolver(A).solve(b1);
  for (int d : fixed) EXPECT_NEAR(u(d), g(d), 1e-14);
}

TEST(Assembly, ParallelAssemblyIsReproducible) {
  const mesh::Mesh m = test::perturbed_box_mesh(6, 0.2, 33);
  const FESpace p2(m, 2);
  const SparseMatrix a = assemble_mass(p2, 1.0), b = assemble_mass(p2, 1.0);
  EXPECT_EQ((a - b).norm(), 0.0);
  const auto f = [](const Eigen::Vector3d& x) { return std::sin(x(0)) + x(1); };
  EXPECT_EQ((assemble_load(p2, f) - assemble_load(p2, f)).norm(), 0.0);
}

TEST(Assembly, KernelExceptionsReachTheCaller) {
  const mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {1, 1, 1}, 3, 3, 3);
  const FESpace p1(m, 1);
  EXPECT_THROW(assemble_load(p1, [](const Eigen::Vector3d& x) -> double {
                 if (x(0) > 0.5) throw InputError("bad source");
                 return 1.0;
               }),
               InputError);
}

}  // namespace
}  // namespace aqueous::fem
