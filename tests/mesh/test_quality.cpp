// Tetrahedron quality measures and the outer-boundary tag check.
#include "aqueous/mesh/boundary_tags.hpp"
#include "aqueous/mesh/box_mesh.hpp"
#include "aqueous/mesh/quality.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string_view>

namespace aqueous::mesh {
namespace {

Mesh single_tet(const std::array<Eigen::Vector3d, 4>& p) {
  Mesh m;
  m.vertices.assign(p.begin(), p.end());
  m.cells = {{0, 1, 2, 3}};
  m.cell_region = {1};
  m.regions = {{"domain", 1}};
  return m;
}

TEST(MeshQuality, RegularTetrahedron) {
  const Mesh m = single_tet({Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, -1, -1), Eigen::Vector3d(-1, -1, 1),
                             Eigen::Vector3d(-1, 1, -1)});
  ASSERT_GT(m.cell_volume(0), 0.0);
  const auto q = check_quality(m);
  EXPECT_NEAR(q.min_dihedral_deg, std::acos(1.0 / 3.0) * 180.0 / M_PI, 1e-10);  // 70.53 deg
  EXPECT_NEAR(q.min_radius_ratio, 1.0, 1e-12);
  EXPECT_EQ(q.n_inverted, 0);
  EXPECT_EQ(q.n_degenerate, 0);
}

TEST(MeshQuality, RightCornerTetrahedron) {
  const Mesh m = single_tet({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                             Eigen::Vector3d(0, 0, 1)});
  const auto q = mesh_quality(m);
  // Dihedral angles: 90 deg at the three axis edges, acos(1/sqrt(3)) = 54.74 deg at the others.
  EXPECT_NEAR(q.min_dihedral_deg, std::acos(1.0 / std::sqrt(3.0)) * 180.0 / M_PI, 1e-10);
  // r_in = 1/(3+sqrt(3)), r_circ = sqrt(3)/2.
  EXPECT_NEAR(q.min_radius_ratio, 3.0 / (3.0 + std::sqrt(3.0)) / (std::sqrt(3.0) / 2.0), 1e-12);
}

TEST(MeshQuality, InvertedAndDegenerateCellsAreReported) {
  Mesh m = single_tet({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0),
                       Eigen::Vector3d(0, 0, 1)});  // negative orientation
  EXPECT_EQ(mesh_quality(m).n_inverted, 1);
  EXPECT_THROW(check_quality(m), InputError);
  m.vertices[3] = Eigen::Vector3d(0.3, 0.3, 1e-14);  // flat
  const auto q = mesh_quality(m);
  EXPECT_EQ(q.n_degenerate, 1);
  EXPECT_EQ(q.n_inverted, 0);
  EXPECT_THROW(check_quality(m), InputError);
}

TEST(BoundaryTags, BoxIsCoveredByItsSixSides) {
  const Mesh m = box_mesh(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 2, 3), 3, 2, 4);
  const std::array<std::string_view, 6> sides = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  const auto all = check_boundary_tags(m, sides);
  // 2 triangles per boundary quad: 2 * 2 * (3*2 + 2*4 + 3*4) = 104.
  EXPECT_EQ(all.n_boundary_faces, 104);
  EXPECT_EQ(all.n_untagged, 0);
  EXPECT_EQ(all.n_multiply_tagged, 0);
  EXPECT_EQ(all.n_tagged_interior, 0);
  EXPECT_TRUE(all.ok());
  const std::array<std::string_view, 5> five = {"xmin", "xmax", "ymin", "ymax", "zmin"};
  const auto missing = check_boundary_tags(m, five);
  EXPECT_EQ(missing.n_untagged, 2 * 3 * 2);  // the zmax side
  EXPECT_FALSE(missing.ok());
}

TEST(BoundaryTags, OuterFacesPointOutwards) {
  const Mesh m = box_mesh(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1), 2, 2, 2);
  const Eigen::Vector3d centre(0.5, 0.5, 0.5);
  int n_out = 0;
  const auto faces = outer_boundary_faces(m);
  for (const auto& f : faces) {
    const Eigen::Vector3d a = m.vertices[f[0]], b = m.vertices[f[1]], c = m.vertices[f[2]];
    n_out += (b - a).cross(c - a).dot((a + b + c) / 3 - centre) > 0;
  }
  EXPECT_EQ(n_out, static_cast<int>(faces.size()));
}

}  // namespace
}  // namespace aqueous::mesh
