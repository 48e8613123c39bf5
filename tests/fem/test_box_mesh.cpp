// mesh::box_mesh: counts, orientation, conformity, tagged sides.
// (Lives in tests/fem because box_mesh.cpp belongs to the fem work package.)
#include "aqueous/mesh/box_mesh.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

namespace aqueous::mesh {
namespace {

TEST(BoxMesh, CountsVolumesAndOrientation) {
  const Mesh m = box_mesh({0.0, -1.0, 2.0}, {2.0, 1.0, 2.5}, 3, 4, 2);
  EXPECT_EQ(m.n_vertices(), 4 * 5 * 3);
  EXPECT_EQ(m.n_cells(), 6 * 3 * 4 * 2);
  EXPECT_EQ(m.n_faces(), 2 * 2 * (4 * 2 + 3 * 2 + 3 * 4));
  double min_volume = 1e300;
  for (int c = 0; c < m.n_cells(); ++c) min_volume = std::min(min_volume, m.cell_volume(c));
  const double cell_volume = (2.0 / 3) * (2.0 / 4) * (0.5 / 2) / 6.0;
  EXPECT_NEAR(min_volume, cell_volume, 1e-15);  // all cells equal and positive
  EXPECT_NEAR(region_volume(m, m.region_tag("domain")), 2.0 * 2.0 * 0.5, 1e-13);
  EXPECT_NEAR(boundary_area(m, m.boundary_tag("xmin")), 2.0 * 0.5, 1e-14);
  EXPECT_NEAR(boundary_area(m, m.boundary_tag("ymax")), 2.0 * 0.5, 1e-14);
  EXPECT_NEAR(boundary_area(m, m.boundary_tag("zmin")), 2.0 * 2.0, 1e-14);
  EXPECT_EQ(m.boundary_tag("zmax"), 6);
}

TEST(BoxMesh, ConformingAndBoundaryFacesOutward) {
  const Mesh m = box_mesh({0, 0, 0}, {1, 1, 1}, 3, 2, 4);
  // Each interior triangle is shared by exactly two cells, each boundary one by one.
  std::map<std::array<int, 3>, int> count;
  for (const auto& t : m.cells)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> f;
      for (int a = 0, k = 0; a < 4; ++a)
        if (a != skip) f[k++] = t[a];
      std::sort(f.begin(), f.end());
      ++count[f];
    }
  int n_single = 0;
  for (const auto& [f, n] : count) {
    EXPECT_LE(n, 2);
    n_single += (n == 1);
  }
  EXPECT_EQ(n_single, m.n_faces());
  const Eigen::Vector3d centre(0.5, 0.5, 0.5);
  for (int f = 0; f < m.n_faces(); ++f) {
    auto s = m.faces[f];
    const Eigen::Vector3d a = m.vertices[s[0]], b = m.vertices[s[1]], c = m.vertices[s[2]];
    EXPECT_GT((b - a).cross(c - a).dot((a + b + c) / 3 - centre), 0.0) << "face " << f;
    std::sort(s.begin(), s.end());
    EXPECT_EQ(count[s], 1) << "face " << f << " is not on the boundary";
  }
}

}  // namespace
}  // namespace aqueous::mesh
