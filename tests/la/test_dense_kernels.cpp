// The dense kernels of the reduced models (la/dense_kernels.hpp): the run-time choice agrees
// with the baseline build to round-off, on blocks with leading dimensions as the callers pass
// them, and the triangular product reads only the upper triangle.
#include "aqueous/common/error.hpp"
#include "aqueous/la/dense_kernels.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <random>

namespace aqueous::la {
namespace {

Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, std::mt19937& gen) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = g(gen);
  return m;
}

TEST(DenseKernels, ProductsAgreeWithTheBaselineOnBlocks) {
  std::printf("dense kernels run in: %s\n", dense_kernel_isa());
#if defined(__x86_64__)
  __builtin_cpu_init();
  const bool v3 = __builtin_cpu_supports("x86-64-v3");
  // the x86-64-v3 library is built wherever the compiler takes the flag (GCC 11+), so a CPU with it uses it
  EXPECT_STREQ(dense_kernel_isa(), v3 ? "x86-64-v3" : "baseline");
#endif
  std::mt19937 gen(3);
  for (const auto& [m, k, n] : {std::array<int, 3>{70, 70, 201}, {413, 300, 37}, {5, 1, 3}, {1, 9, 1}}) {
    const Eigen::MatrixXd A = random_matrix(m + 3, k + 2, gen), B = random_matrix(k + 4, n + 1, gen);
    // leading blocks of larger matrices, written into a column block of a larger result
    Eigen::MatrixXd C = Eigen::MatrixXd::Constant(m + 1, n + 5, 7.0), C0 = C;
    dense_product(A.topLeftCorner(m, k), B.topLeftCorner(k, n), C.middleCols(2, n).topRows(m));
    dense_product_baseline(A.topLeftCorner(m, k), B.topLeftCorner(k, n), C0.middleCols(2, n).topRows(m));
    const double scale = (A.topLeftCorner(m, k) * B.topLeftCorner(k, n)).norm();
    EXPECT_LT((C - C0).norm(), 1e-13 * scale) << m << " " << k << " " << n;
    EXPECT_EQ(C(m, 0), 7.0);  // nothing outside the block is written
    EXPECT_EQ(C.col(1).sum(), 7.0 * (m + 1));

    Eigen::MatrixXd R = random_matrix(k + 2, k + 2, gen);
    const Eigen::MatrixXd upper = R.topLeftCorner(k, k).triangularView<Eigen::Upper>();
    R.topLeftCorner(k, k).triangularView<Eigen::StrictlyLower>().setConstant(std::nan(""));  // must not be read
    Eigen::MatrixXd T(k, n), T0(k, n);
    upper_triangular_product(R.topLeftCorner(k, k), B.topLeftCorner(k, n), T);
    upper_triangular_product_baseline(R.topLeftCorner(k, k), B.topLeftCorner(k, n), T0);
    const Eigen::MatrixXd exact = upper * B.topLeftCorner(k, n);
    EXPECT_LT((T - exact).norm(), 1e-13 * exact.norm()) << k << " " << n;
    EXPECT_LT((T0 - exact).norm(), 1e-13 * exact.norm()) << k << " " << n;
  }
  Eigen::MatrixXd C(2, 2);
  EXPECT_THROW(dense_product(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 2), C), InputError);
  EXPECT_THROW(upper_triangular_product(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(3, 2), C), InputError);
}

}  // namespace
}  // namespace aqueous::la
