// la::SpdSolver (CHOLMOD) and la::LuSolver (UMFPACK).
// (Lives in tests/fem: there is no tests/la executable.)
#include "aqueous/la/sparse_solver.hpp"

#include "aqueous/common/error.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace aqueous::la {
namespace {

/// 1-D Laplacian tridiag(-1, 2, -1) of size n (SPD).
Eigen::SparseMatrix<double> laplacian_1d(int n) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0);
    if (i > 0) t.emplace_back(i, i - 1, -1.0);
    if (i + 1 < n) t.emplace_back(i, i + 1, -1.0);
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

TEST(SpdSolver, SolvesKnownSystem) {
  const int n = 200;
  const auto A = laplacian_1d(n);
  Eigen::VectorXd x_exact(n);
  for (int i = 0; i < n; ++i) x_exact(i) = std::sin(0.1 * i) + 0.01 * i;
  const Eigen::VectorXd b = A * x_exact;
  const SpdSolver solver(A);
  EXPECT_EQ(solver.size(), n);
  const Eigen::VectorXd x = solver.solve(b);
  EXPECT_NEAR((x - x_exact).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  // Several right-hand sides at once.
  Eigen::MatrixXd B(n, 2);
  B << b, 2.0 * b;
  const Eigen::MatrixXd X = solver.solve_columns(B);
  EXPECT_NEAR((X.col(1) - 2.0 * x_exact).cwiseAbs().maxCoeff(), 0.0, 2e-12);
}

TEST(SpdSolver, SmallSystemToMachinePrecision) {
  Eigen::SparseMatrix<double> A(3, 3);
  std::vector<Eigen::Triplet<double>> t{{0, 0, 4}, {0, 1, 1}, {1, 0, 1}, {1, 1, 3}, {2, 2, 2}};
  A.setFromTriplets(t.begin(), t.end());
  const Eigen::VectorXd x = SpdSolver(A).solve(Eigen::Vector3d(1, 2, 3));
  // [4 1; 1 3] x = [1 2] -> x = (1/11, 7/11); 2 x3 = 3
  EXPECT_NEAR(x(0), 1.0 / 11, 1e-15);
  EXPECT_NEAR(x(1), 7.0 / 11, 1e-15);
  EXPECT_NEAR(x(2), 1.5, 1e-15);
}

TEST(SpdSolver, IndefiniteMatrixThrowsSolverError) {
  auto A = laplacian_1d(10);
  A.coeffRef(5, 5) = -3.0;
  try {
    SpdSolver solver(A);
    FAIL() << "no exception for an indefinite matrix";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("not positive definite"), std::string::npos) << e.what();
  }
}

TEST(SpdSolver, UnsymmetricMatrixThrowsSolverError) {
  auto A = laplacian_1d(10);
  A.coeffRef(2, 3) = -0.5;
  EXPECT_THROW(SpdSolver{A}, SolverError);
}

TEST(SpdSolver, SolveBeforeFactorizeThrows) {
  SpdSolver solver;
  EXPECT_THROW(solver.solve(Eigen::VectorXd::Ones(3)), SolverError);
}

TEST(LuSolver, SolvesNonSymmetricSystem) {
  const int n = 100;
  auto A = laplacian_1d(n);
  for (int i = 0; i + 1 < n; ++i) A.coeffRef(i, i + 1) = -0.3;  // convection-like asymmetry
  Eigen::VectorXd x_exact = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  const Eigen::VectorXd x = LuSolver(A).solve(A * x_exact);
  EXPECT_NEAR((x - x_exact).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(LuSolver, SingularMatrixThrowsSolverError) {
  Eigen::SparseMatrix<double> A(3, 3);
  std::vector<Eigen::Triplet<double>> t{{0, 0, 1}, {0, 1, 2}, {1, 0, 2}, {1, 1, 4}, {2, 2, 1}};
  A.setFromTriplets(t.begin(), t.end());
  EXPECT_THROW(LuSolver{A}, SolverError);
}

}  // namespace
}  // namespace aqueous::la
