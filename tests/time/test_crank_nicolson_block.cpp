// Block Crank-Nicolson (time/crank_nicolson_block.hpp) on M x' + A x = 0 with M = I,
// A = diag(lambda): exact solution x_i(t) = exp(-lambda_i t) x_i(0). Second order on the
// smooth component; the stiff component (lambda h = 1e5) survives plain CN with
// amplification ~ -1 per step, and the Rannacher start (two implicit-Euler half steps)
// damps it to round-off while the smooth component keeps the second order.
#include "aqueous/common/error.hpp"
#include "aqueous/time/crank_nicolson_block.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace aqueous {
namespace {

using Sparse = time::BlockCrankNicolson::Sparse;

Sparse diagonal(const Eigen::VectorXd& d) {
  Sparse m(d.size(), d.size());
  for (Eigen::Index i = 0; i < d.size(); ++i) m.insert(i, i) = d(i);
  m.makeCompressed();
  return m;
}

/// x(1) of x(0) = ones (2 columns: x and 2x) with `steps` steps, `half` implicit-Euler half steps first
Eigen::MatrixXd integrate(const Eigen::VectorXd& lambda, int steps, int half) {
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(lambda.size());
  const time::BlockCrankNicolson cn(diagonal(one), diagonal(lambda), 1.0 / steps);
  Eigen::MatrixXd x(lambda.size(), 2);
  x.col(0) = one, x.col(1) = 2.0 * one;
  for (int h = 0; h < half; ++h) cn.implicit_euler_half_step(x);
  for (int s = half / 2; s < steps; ++s) cn.step(x);
  return x;
}

TEST(TimeBlockCrankNicolson, SecondOrderAndTheRannacherStartDampsTheStiffComponent) {
  Eigen::VectorXd lambda(2);
  lambda << 1.0, 1e6;  // smooth, stiff (lambda h = 1e5 at 10 steps)
  const double exact = std::exp(-1.0);
  double previous = 0.0;
  for (int half : {0, 4}) {
    for (int steps : {10, 20, 40}) {
      const Eigen::MatrixXd x = integrate(lambda, steps, half);
      const double error = std::abs(x(0, 0) - exact);
      EXPECT_DOUBLE_EQ(x(0, 1), 2.0 * x(0, 0));  // the columns are independent and linear
      if (steps > 10) {
        const double order = std::log2(previous / error);
        std::printf("half steps %d, %d steps: smooth error %.2e, order %.3f, stiff component %.2e\n", half, steps, error,
                    order, std::abs(x(1, 0)));
        EXPECT_NEAR(order, 2.0, 0.1);
      }
      previous = error;
      if (half == 0)
        EXPECT_GT(std::abs(x(1, 0)), 0.99);  // |(1 - lambda h/2) / (1 + lambda h/2)|^steps ~ 1
      else
        EXPECT_LT(std::abs(x(1, 0)), 1e-15);  // (1 + lambda h/2)^-4 < 1e-19
    }
  }
}

TEST(TimeBlockCrankNicolson, RefusesBadInput) {
  const Sparse I = diagonal(Eigen::VectorXd::Ones(3));
  EXPECT_THROW(time::BlockCrankNicolson(I, I, 0.0), InputError);
  EXPECT_THROW(time::BlockCrankNicolson(I, diagonal(Eigen::VectorXd::Ones(2)), 0.1), InputError);
  EXPECT_THROW(time::BlockCrankNicolson(I, diagonal(Eigen::VectorXd::Constant(3, -20.0)), 0.1), SolverError);
}

}  // namespace
}  // namespace aqueous
