// The dense kernels of the reduced models (la/dense_kernels.hpp): the run-time choice agrees
// with the baseline build to round-off, on blocks with leading dimensions as the callers pass
// them, and the triangular product reads only the upper triangle; the gathered combination
// equals the plain sum and agrees with the baseline to the bit.
#include "aqueous/common/error.hpp"
#include "aqueous/la/dense_kernels.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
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
  if (dense_kernels_v3_built()) {  // then a CPU with AVX2 + FMA uses it
    __builtin_cpu_init();
    const bool v3 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    EXPECT_STREQ(dense_kernel_isa(), v3 ? "x86-64-v3" : "baseline");
  } else {
    EXPECT_STREQ(dense_kernel_isa(), "baseline");
  }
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
    // nothing outside the block is written: the row below it and the columns beside it
    EXPECT_TRUE((C.row(m).array() == 7.0).all()) << m << " " << k << " " << n;
    EXPECT_TRUE((C.leftCols(2).array() == 7.0).all() && (C.rightCols(3).array() == 7.0).all());

    Eigen::MatrixXd R = random_matrix(k + 2, k + 2, gen);
    const Eigen::MatrixXd upper = R.topLeftCorner(k, k).triangularView<Eigen::Upper>();
    R.topLeftCorner(k, k).triangularView<Eigen::StrictlyLower>().setConstant(std::nan(""));  // must not be read
    // into a block of a larger matrix, as truncated_norms does not, but a caller may
    Eigen::MatrixXd T = Eigen::MatrixXd::Constant(k + 2, n + 1, 7.0), T0(k, n);
    upper_triangular_product(R.topLeftCorner(k, k), B.topLeftCorner(k, n), T.block(1, 1, k, n));
    upper_triangular_product_baseline(R.topLeftCorner(k, k), B.topLeftCorner(k, n), T0);
    const Eigen::MatrixXd exact = upper * B.topLeftCorner(k, n);
    EXPECT_LT((T.block(1, 1, k, n) - exact).norm(), 1e-13 * exact.norm()) << k << " " << n;
    EXPECT_LT((T0 - exact).norm(), 1e-13 * exact.norm()) << k << " " << n;
    EXPECT_TRUE((T.row(0).array() == 7.0).all() && (T.row(k + 1).array() == 7.0).all() && (T.col(0).array() == 7.0).all());
  }
  // empty products: an empty result, and a zero inner dimension (C = 0)
  Eigen::MatrixXd empty(0, 4), zero = Eigen::MatrixXd::Constant(3, 4, 1.0);
  dense_product(Eigen::MatrixXd(0, 5), Eigen::MatrixXd::Ones(5, 4), empty);
  dense_product(Eigen::MatrixXd(3, 0), Eigen::MatrixXd(0, 4), zero);
  EXPECT_EQ(zero.norm(), 0.0);
  Eigen::MatrixXd C(2, 2);
  EXPECT_THROW(dense_product(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 2), C), InputError);
  EXPECT_THROW(upper_triangular_product(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(3, 2), C), InputError);
}

TEST(DenseKernels, GatheredCombinationIsTheSumOfTheWeightedColumnsInBothBuilds) {
  std::mt19937 gen(5);
  const Eigen::MatrixXd X = random_matrix(413, 900, gen);
  for (int n_columns : {0, 1, 3, 4, 7, 250}) {
    std::vector<int> columns;
    for (int m = 0; m < n_columns; ++m) columns.push_back(static_cast<int>((m * 37 + 11) % X.cols()));
    const Eigen::VectorXd w = random_matrix(n_columns, 1, gen);
    Eigen::VectorXd plain = Eigen::VectorXd::Zero(X.rows());
    for (int m = 0; m < n_columns; ++m) plain += w(m) * X.col(columns[m]);
    Eigen::VectorXd y = Eigen::VectorXd::Constant(2, 9.0), y0;  // resized and overwritten
    gathered_combination(X, columns, w, y);
    gathered_combination_baseline(X, columns, w, y0);
    ASSERT_EQ(y.size(), X.rows());
    EXPECT_LE((y - plain).norm(), 1e-13 * (1.0 + plain.norm())) << n_columns;
    EXPECT_EQ((y - y0).cwiseAbs().maxCoeff(), 0.0) << n_columns;  // the same arithmetic, no FMA
  }
  // a block of a larger matrix: the leading dimension is the larger one's
  const Eigen::VectorXd w = Eigen::VectorXd::Constant(2, 0.5);
  Eigen::VectorXd y;
  gathered_combination(X.topRows(10), {3, 800}, w, y);
  EXPECT_LE((y - 0.5 * (X.col(3) + X.col(800)).head(10)).norm(), 1e-15 * y.norm());
  EXPECT_THROW(gathered_combination(X, {900}, Eigen::VectorXd::Ones(1), y), InputError);
  EXPECT_THROW(gathered_combination(X, {-1}, Eigen::VectorXd::Ones(1), y), InputError);
  EXPECT_THROW(gathered_combination(X, {1, 2}, Eigen::VectorXd::Ones(1), y), InputError);
}

}  // namespace
}  // namespace aqueous::la
