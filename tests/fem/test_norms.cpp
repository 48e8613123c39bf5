// Integrals and measures by quadrature: volumes, side areas, linear functions.
#include "aqueous/fem/norms.hpp"

#include "fem_test_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace aqueous::fem {
namespace {

TEST(Norms, VolumeAndSideAreasOfBox) {
  const mesh::Mesh m = mesh::box_mesh({-1, 0, 0.5}, {2, 0.5, 1.5}, 6, 3, 4);  // 3 x 0.5 x 1
  EXPECT_NEAR(volume(m, m.region_tag("domain")), 1.5, 1e-14);
  EXPECT_NEAR(area(m, m.boundary_tag("xmin")), 0.5, 1e-14);
  EXPECT_NEAR(area(m, m.boundary_tag("xmax")), 0.5, 1e-14);
  EXPECT_NEAR(area(m, m.boundary_tag("ymin")), 3.0, 1e-14);
  EXPECT_NEAR(area(m, m.boundary_tag("ymax")), 3.0, 1e-14);
  EXPECT_NEAR(area(m, m.boundary_tag("zmin")), 1.5, 1e-14);
  EXPECT_NEAR(area(m, m.boundary_tag("zmax")), 1.5, 1e-14);
  EXPECT_NEAR(area(m, 42), 0.0, 0.0);  // unknown tag: empty set
}

TEST(Norms, IntegralsOfLinearFieldsAreExact) {
  const mesh::Mesh m = test::perturbed_box_mesh(4, 0.2, 21);
  auto linear = [](const Eigen::Vector3d& x) { return 1.0 + 2 * x(0) - 3 * x(1) + 0.5 * x(2); };
  // int over the unit cube = 1 + 1 - 1.5 + 0.25
  const double exact = 0.75;
  for (int p : {1, 2}) {
    const FESpace space(m, p);
    const Eigen::VectorXd u = interpolate(space, linear);
    EXPECT_NEAR(integrate(space, u), exact, 1e-13);
    EXPECT_NEAR(integrate(space, u, 1), exact, 1e-13);
    // xmax side: x = 1, int (3 - 3y + 0.5 z) dy dz = 3 - 1.5 + 0.25
    EXPECT_NEAR(integrate_boundary(space, u, 2), 1.75, 1e-13);
  }
  EXPECT_NEAR(integrate_function(m, linear, 1, 1), exact, 1e-13);
  EXPECT_NEAR(integrate_function_boundary(m, linear, 5, 1), 1.0 + 1.0 - 1.5, 1e-13);  // zmin
}

TEST(Norms, L2NormOfQuadraticField) {
  const mesh::Mesh m = test::perturbed_box_mesh(3, 0.2, 22);
  const FESpace p2(m, 2);
  const Eigen::VectorXd u = interpolate(p2, [](const Eigen::Vector3d& x) { return x(0) * x(1); });
  EXPECT_NEAR(l2_norm(p2, u), 1.0 / 3.0, 1e-14);        // (int x^2 y^2)^1/2 = 1/3
  EXPECT_NEAR(h1_seminorm(p2, u), std::sqrt(2.0 / 3.0), 1e-14);  // int y^2 + x^2
  EXPECT_NEAR(integrate_function(m, [](const Eigen::Vector3d& x) { return std::pow(x(2), 6); }, 1, 6), 1.0 / 7.0,
              1e-14);
}

}  // namespace
}  // namespace aqueous::fem
