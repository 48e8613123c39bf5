// Exactness of the triangle and tetrahedron quadrature rules on monomials.
#include "aqueous/fem/quadrature.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace aqueous::fem {
namespace {

double factorial(int n) { return std::tgamma(n + 1.0); }

TEST(Quadrature, TetRulesIntegrateMonomialsExactly) {
  for (int degree = 0; degree <= 12; ++degree) {
    const TetRule rule = tet_quadrature(degree);
    SCOPED_TRACE("requested degree " + std::to_string(degree) + ", " + std::to_string(rule.n_points()) + " points");
    EXPECT_GE(rule.degree, degree);
    for (int q = 0; q < rule.n_points(); ++q) {
      EXPECT_GT(rule.weights[q], 0.0);
      const auto& x = rule.points[q];
      EXPECT_GE(std::min({x(0), x(1), x(2), 1.0 - x.sum()}), 0.0);
    }
    for (int a = 0; a <= degree; ++a)
      for (int b = 0; a + b <= degree; ++b)
        for (int c = 0; a + b + c <= degree; ++c) {
          double sum = 0.0;
          for (int q = 0; q < rule.n_points(); ++q) {
            const auto& x = rule.points[q];
            sum += rule.weights[q] * std::pow(x(0), a) * std::pow(x(1), b) * std::pow(x(2), c);
          }
          const double exact = factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 3);
          EXPECT_NEAR(sum, exact, 1e-13) << "x^" << a << " y^" << b << " z^" << c;
        }
  }
}

TEST(Quadrature, TriangleRulesIntegrateMonomialsExactly) {
  for (int degree = 0; degree <= 12; ++degree) {
    const TriangleRule rule = triangle_quadrature(degree);
    SCOPED_TRACE("requested degree " + std::to_string(degree) + ", " + std::to_string(rule.n_points()) + " points");
    EXPECT_GE(rule.degree, degree);
    for (int q = 0; q < rule.n_points(); ++q) {
      EXPECT_GT(rule.weights[q], 0.0);
      const auto& x = rule.points[q];
      EXPECT_GE(std::min({x(0), x(1), 1.0 - x.sum()}), 0.0);
    }
    for (int a = 0; a <= degree; ++a)
      for (int b = 0; a + b <= degree; ++b) {
        double sum = 0.0;
        for (int q = 0; q < rule.n_points(); ++q)
          sum += rule.weights[q] * std::pow(rule.points[q](0), a) * std::pow(rule.points[q](1), b);
        const double exact = factorial(a) * factorial(b) / factorial(a + b + 2);
        EXPECT_NEAR(sum, exact, 1e-13) << "x^" << a << " y^" << b;
      }
  }
}

TEST(Quadrature, ConicalRulesReachTheirDegree) {
  // n points per direction are exact to 2n-1 but not to 2n (the rule is Gaussian).
  for (int n = 1; n <= 5; ++n) {
    const TetRule rule = tet_conical_rule(n);
    EXPECT_EQ(rule.n_points(), n * n * n);
    double sum = 0.0;
    for (int q = 0; q < rule.n_points(); ++q) sum += rule.weights[q] * std::pow(rule.points[q](2), 2 * n);
    const double exact = factorial(2 * n) / factorial(2 * n + 3);
    EXPECT_GT(std::abs(sum - exact), 1e-10 * exact) << "n = " << n;
  }
}

TEST(Quadrature, PointCountsOfSymmetricRules) {
  EXPECT_EQ(tet_quadrature(1).n_points(), 1);
  EXPECT_EQ(tet_quadrature(2).n_points(), 4);
  EXPECT_EQ(tet_quadrature(5).n_points(), 14);
  EXPECT_EQ(tet_quadrature(6).n_points(), 24);
  EXPECT_EQ(triangle_quadrature(2).n_points(), 3);
  EXPECT_EQ(triangle_quadrature(4).n_points(), 6);
  EXPECT_EQ(triangle_quadrature(5).n_points(), 7);
  EXPECT_EQ(triangle_quadrature(6).n_points(), 12);
  EXPECT_EQ(triangle_quadrature(8).n_points(), 16);
}

TEST(Quadrature, RejectsNegativeDegree) { EXPECT_THROW(tet_quadrature(-1), std::runtime_error); }

}  // namespace
}  // namespace aqueous::fem
