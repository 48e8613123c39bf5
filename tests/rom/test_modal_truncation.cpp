// Products with a reduced trajectory that skip decayed modes (rom/online/modal_truncation.hpp):
// the dropped part is bounded by the reported tail, the tail respects the tolerance, and
// on a decaying LTI trajectory (modes ordered slowest first, lti_solver.hpp) the prefix
// shrinks with time. The norms from the triangular factor equal those of the product.
#include "aqueous/common/error.hpp"
#include "aqueous/rom/online/lti_solver.hpp"
#include "aqueous/rom/online/modal_truncation.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

namespace aqueous {
namespace {

TEST(RomModalTruncation, TailBoundsTheDroppedPartAndShrinksOnADecayingTrajectory) {
  const int r = 60;
  std::mt19937 gen(7);
  std::normal_distribution<double> g;
  Eigen::MatrixXd Q(r, r), S(r, r);
  for (Eigen::Index i = 0; i < Q.size(); ++i) Q.data()[i] = g(gen), S.data()[i] = g(gen);
  // a non-symmetric stiffness with rates 0.01..100 1/s: K = T diag(rates) T^-1, T well conditioned
  const Eigen::MatrixXd T = Eigen::MatrixXd::Identity(r, r) + 0.05 * S;
  Eigen::VectorXd rates(r);
  for (int i = 0; i < r; ++i) rates(i) = 0.01 * std::pow(1e4, static_cast<double>((i * 37) % r) / (r - 1));
  const Eigen::MatrixXd K = T * rates.asDiagonal() * T.inverse();
  const rom::LtiPropagator prop(Eigen::MatrixXd::Identity(r, r), K);
  ASSERT_TRUE(prop.modal());
  std::vector<double> times;
  for (int n = 0; n < 40; ++n) times.push_back(0.05 * n * n);
  const Eigen::MatrixXd zeta = prop.coordinates(Eigen::VectorXd::Ones(r), {}, times);
  const Eigen::MatrixXd& map = prop.coordinate_map();
  const Eigen::MatrixXd exact = Q * map;  // any P: here a random one in zeta coordinates
  const Eigen::VectorXd norms = exact.colwise().norm().transpose();
  const Eigen::MatrixXd full = exact * zeta;
  const rom::TruncatedProduct none = rom::truncated_product(exact, norms, zeta, 0.0);
  EXPECT_LT((none.value - full).norm(), 1e-12 * full.norm());
  EXPECT_EQ(none.prefix.minCoeff(), r);
  for (double tol : {1e-12, 1e-6}) {
    const rom::TruncatedProduct p = rom::truncated_product(exact, norms, zeta, tol);
    for (Eigen::Index n = 0; n < zeta.cols(); ++n) {
      const double dropped = (full.col(n) - p.value.col(n)).norm();
      const double budget = tol * zeta.col(n).cwiseAbs().dot(norms);
      EXPECT_LE(dropped, p.tail(n) * (1 + 1e-12) + 1e-13 * full.col(n).norm()) << "column " << n;
      EXPECT_LE(p.tail(n), budget * (1 + 1e-12)) << "column " << n;
    }
    std::printf("tolerance %.0e: prefix %d at t = 0, %d at t = %.1f s, %d at t = %.1f s (r = %d)\n", tol, p.prefix(0),
                p.prefix(10), times[10], p.prefix(39), times[39], r);
    EXPECT_EQ(p.prefix(0), r);        // nothing has decayed yet
    EXPECT_LT(p.prefix(39), r / 2);   // e^{-rate t} at t = 76 s leaves the slow half at most
    EXPECT_LE(p.prefix(39), p.prefix(10));
  }
  EXPECT_THROW(rom::truncated_product(exact, norms.head(3), zeta, 1e-8), InputError);
  EXPECT_THROW(rom::truncated_product(exact, norms, zeta, -1.0), InputError);
}

TEST(RomModalTruncation, NormsFromTheTriangularFactorEqualTheNormsOfTheProduct) {
  const int r = 50;
  std::mt19937 gen(11);
  std::normal_distribution<double> g;
  Eigen::MatrixXd S(r, r);
  for (Eigen::Index i = 0; i < S.size(); ++i) S.data()[i] = g(gen);
  const Eigen::MatrixXd T = Eigen::MatrixXd::Identity(r, r) + 0.05 * S;
  Eigen::VectorXd rates(r);
  for (int i = 0; i < r; ++i) rates(i) = 0.01 * std::pow(1e4, static_cast<double>((i * 17) % r) / (r - 1));
  const rom::LtiPropagator prop(Eigen::MatrixXd::Identity(r, r), T * rates.asDiagonal() * T.inverse());
  ASSERT_TRUE(prop.modal());
  std::vector<double> times;
  for (int n = 0; n < 30; ++n) times.push_back(0.08 * n * n);
  const Eigen::MatrixXd zeta = prop.coordinates(Eigen::VectorXd::Ones(r), {}, times);
  // tall, square and wide P: the factor is r x r, r x r and 20 x r (upper trapezoidal)
  for (int m : {80, r, 20}) {
    Eigen::MatrixXd P(m, r);
    for (Eigen::Index i = 0; i < P.size(); ++i) P.data()[i] = g(gen);
    const Eigen::VectorXd norms = P.colwise().norm().transpose();
    const Eigen::MatrixXd R = rom::triangular_factor(P);
    ASSERT_EQ(R.rows(), std::min(m, r));
    EXPECT_LT((R.transpose() * R - P.transpose() * P).norm(), 1e-12 * (P.transpose() * P).norm()) << m;
    EXPECT_EQ(R.triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(), 0.0) << m;
    for (double tol : {0.0, 1e-12, 1e-6}) {
      const rom::TruncatedProduct p = rom::truncated_product(P, norms, zeta, tol);
      const rom::TruncatedNorms q = rom::truncated_norms(R, norms, zeta, tol);
      EXPECT_EQ(q.prefix, p.prefix) << m << " " << tol;
      EXPECT_EQ((q.tail - p.tail).cwiseAbs().maxCoeff(), 0.0) << m << " " << tol;
      for (Eigen::Index n = 0; n < zeta.cols(); ++n) {
        const double expected = p.value.col(n).squaredNorm();
        EXPECT_NEAR(q.squared_norm(n), expected, 1e-12 * expected) << m << " " << tol << " column " << n;
      }
      if (tol == 1e-6) {
        EXPECT_LT(q.prefix(29), r / 2) << m;  // truncation took place
      }
    }
  }
  EXPECT_THROW(rom::truncated_norms(Eigen::MatrixXd::Zero(3, r), Eigen::VectorXd::Ones(r - 1), zeta, 0.0), InputError);
  EXPECT_THROW(rom::truncated_norms(Eigen::MatrixXd::Zero(r + 1, r), Eigen::VectorXd::Ones(r), zeta, 0.0), InputError);
}

}  // namespace
}  // namespace aqueous
