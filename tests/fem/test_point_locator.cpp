// PointLocator: random points inside are found in a cell that contains them,
// points outside are rejected, P2 evaluation reproduces a quadratic.
#include "aqueous/fem/point_locator.hpp"

#include "fem_test_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace aqueous::fem {
namespace {

double quadratic(const Eigen::Vector3d& x) {
  return 0.5 - x(0) + 2 * x(1) * x(1) + x(0) * x(2) - 3 * x(1) * x(2) + x(2) * x(2);
}

void check_inside_points(const mesh::Mesh& m, int n_points, unsigned seed) {
  const PointLocator locator(m);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double worst_lambda = 0.0, worst_reconstruction = 0.0;
  int n_found = 0;
  for (int k = 0; k < n_points; ++k) {
    const Eigen::Vector3d x(u01(rng), u01(rng), u01(rng));
    const auto loc = locator.locate(x);
    if (!loc) continue;
    ++n_found;
    worst_lambda = std::min(worst_lambda, loc->barycentric.minCoeff());
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (int v = 0; v < 4; ++v) y += loc->barycentric(v) * m.vertices[m.cells[loc->cell][v]];
    worst_reconstruction = std::max(worst_reconstruction, (y - x).norm());
  }
  EXPECT_EQ(n_found, n_points);
  EXPECT_GE(worst_lambda, -1e-12);
  EXPECT_NEAR(worst_reconstruction, 0.0, 1e-12);
}

TEST(PointLocator, FindsRandomPointsInBoxMesh) {
  check_inside_points(mesh::box_mesh({0, 0, 0}, {1, 1, 1}, 7, 6, 5), 5000, 1);
}

TEST(PointLocator, FindsRandomPointsInPerturbedMesh) { check_inside_points(test::perturbed_box_mesh(8, 0.25, 2), 5000, 3); }

TEST(PointLocator, VerticesAndFacesAreFound) {
  const mesh::Mesh m = test::perturbed_box_mesh(4, 0.2, 4);
  const PointLocator locator(m);
  for (const auto& v : m.vertices) EXPECT_TRUE(locator.locate(v).has_value());
  EXPECT_TRUE(locator.locate({1.0, 0.3, 0.0}).has_value());
}

TEST(PointLocator, RejectsPointsOutside) {
  const mesh::Mesh m = test::perturbed_box_mesh(6, 0.2, 5);
  const PointLocator locator(m);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  int n_outside = 0, n_wrong = 0;
  while (n_outside < 2000) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    const bool inside = (x.array() >= 0.0).all() && (x.array() <= 1.0).all();
    if (inside) continue;
    ++n_outside;
    n_wrong += locator.locate(x).has_value();
  }
  EXPECT_EQ(n_wrong, 0);
  EXPECT_FALSE(locator.locate({1.0 + 1e-9, 0.5, 0.5}).has_value());
  EXPECT_FALSE(locator.locate({0.5, -1e-9, 0.5}).has_value());
}

TEST(PointLocator, P2EvaluationReproducesQuadratic) {
  const mesh::Mesh m = test::perturbed_box_mesh(5, 0.2, 8);
  const FESpace p2(m, 2);
  const PointLocator locator(m);
  const Eigen::VectorXd u = interpolate(p2, quadratic);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3d x(u01(rng), u01(rng), u01(rng));
    const auto value = evaluate_at(locator, p2, u, x);
    ASSERT_TRUE(value.has_value());
    worst = std::max(worst, std::abs(*value - quadratic(x)));
  }
  EXPECT_NEAR(worst, 0.0, 1e-12);
}

TEST(PointLocator, SampleGridInMidPlane) {
  // Box [0,2] x [0,1] x [0,1]; grid in the plane y = 0.5 that overhangs in x.
  const mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {2, 1, 1}, 6, 3, 3);
  const FESpace p2(m, 2);
  const PointLocator locator(m);
  const Eigen::VectorXd u = interpolate(p2, quadratic);
  const int nu = 31, nv = 11;  // x from -0.5 to 2.5 step 0.1, z from 0 to 1 step 0.1
  const Eigen::MatrixXd g = sample_grid(locator, p2, u, {-0.5, 0.5, 0.0}, {3.0, 0, 0}, {0, 0, 1.0}, nu, nv);
  ASSERT_EQ(g.rows(), nu);
  ASSERT_EQ(g.cols(), nv);
  int n_nan = 0;
  double worst = 0.0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const Eigen::Vector3d x(-0.5 + 0.1 * i, 0.5, 0.1 * j);
      const bool inside = x(0) >= -1e-13 && x(0) <= 2.0 + 1e-13;
      if (std::isnan(g(i, j))) {
        ++n_nan;
        EXPECT_FALSE(inside) << "x = " << x.transpose();
      } else {
        worst = std::max(worst, std::abs(g(i, j) - quadratic(x)));
      }
    }
  EXPECT_EQ(n_nan, 10 * nv);  // 5 columns on each side outside
  EXPECT_NEAR(worst, 0.0, 1e-12);
}

}  // namespace
}  // namespace aqueous::fem
