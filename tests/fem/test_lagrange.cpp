// P1/P2 Lagrange bases: nodal property, partition of unity, gradients.
#include "aqueous/fem/lagrange.hpp"

#include "aqueous/common/error.hpp"

#include <gtest/gtest.h>

namespace aqueous::fem {
namespace {

TEST(Lagrange, TetBasisIsNodal) {
  for (int p : {1, 2}) {
    const auto nodes = tet_reference_nodes(p);
    ASSERT_EQ(static_cast<int>(nodes.size()), n_tet_nodes(p));
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      const ShapeValues phi = tet_shape_values(p, nodes[j]);
      for (int i = 0; i < phi.size(); ++i) EXPECT_NEAR(phi(i), i == static_cast<int>(j) ? 1.0 : 0.0, 1e-15);
    }
  }
}

TEST(Lagrange, TriangleBasisIsNodal) {
  for (int p : {1, 2}) {
    const auto nodes = triangle_reference_nodes(p);
    ASSERT_EQ(static_cast<int>(nodes.size()), n_triangle_nodes(p));
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      const ShapeValues phi = triangle_shape_values(p, nodes[j]);
      for (int i = 0; i < phi.size(); ++i) EXPECT_NEAR(phi(i), i == static_cast<int>(j) ? 1.0 : 0.0, 1e-15);
    }
  }
}

TEST(Lagrange, GradientsMatchFiniteDifferencesAndSumToZero) {
  const Eigen::Vector3d x(0.21, 0.17, 0.33);
  const double h = 1e-6;
  for (int p : {1, 2}) {
    const TetShapeGradients g = tet_shape_gradients(p, x);
    EXPECT_NEAR(tet_shape_values(p, x).sum(), 1.0, 1e-15);
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(g.col(d).sum(), 0.0, 1e-14);
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(d) * h;
      const Eigen::VectorXd fd = (tet_shape_values(p, x + e) - tet_shape_values(p, x - e)) / (2 * h);
      for (int i = 0; i < g.rows(); ++i) EXPECT_NEAR(g(i, d), fd(i), 1e-8);
    }
  }
  const Eigen::Vector2d y(0.3, 0.45);
  const TriangleShapeGradients g = triangle_shape_gradients(2, y);
  for (int d = 0; d < 2; ++d) {
    const Eigen::Vector2d e = Eigen::Vector2d::Unit(d) * h;
    const Eigen::VectorXd fd = (triangle_shape_values(2, y + e) - triangle_shape_values(2, y - e)) / (2 * h);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(g(i, d), fd(i), 1e-8);
  }
}

TEST(Lagrange, TraceOfTetBasisOnFaceIsTriangleBasis) {
  // Face z = 0 of the reference tet is the reference triangle with local
  // vertices 0,1,2 and edges (0,1),(1,2),(0,2) = tet nodes 0,1,2,4,5,6.
  const Eigen::Vector2d y(0.23, 0.41);
  const ShapeValues tet = tet_shape_values(2, Eigen::Vector3d(y(0), y(1), 0.0));
  const ShapeValues tri = triangle_shape_values(2, y);
  const int map[6] = {0, 1, 2, 4, 5, 6};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(tet(map[i]), tri(i), 1e-15);
  for (int i : {3, 7, 8, 9}) EXPECT_NEAR(tet(i), 0.0, 1e-15);
}

TEST(Lagrange, RejectsDegreeThree) { EXPECT_THROW(n_tet_nodes(3), InputError); }

}  // namespace
}  // namespace aqueous::fem
