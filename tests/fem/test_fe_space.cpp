// FESpace: dof counts, the vertex prefix, edge midpoints, face dofs.
#include "aqueous/fem/fe_space.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/lagrange.hpp"
#include "aqueous/mesh/box_mesh.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace aqueous::fem {
namespace {

TEST(FESpace, DofCountsOnBox) {
  const int n = 3;
  const mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {1, 1, 1}, n, n, n);
  const FESpace p1(m, 1), p2(m, 2);
  EXPECT_EQ(p1.n_dofs(), (n + 1) * (n + 1) * (n + 1));
  // Kuhn split: axis edges 3 n (n+1)^2, face diagonals 3 n^2 (n+1), body diagonals n^3.
  const int n_edges = 3 * n * (n + 1) * (n + 1) + 3 * n * n * (n + 1) + n * n * n;
  EXPECT_EQ(p2.n_edges(), n_edges);
  EXPECT_EQ(p2.n_dofs(), p1.n_dofs() + n_edges);
  EXPECT_EQ(p1.n_cell_dofs(), 4);
  EXPECT_EQ(p2.n_cell_dofs(), 10);
  EXPECT_EQ(p2.n_face_dofs(), 6);
  EXPECT_THROW(FESpace(m, 3), InputError);
}

TEST(FESpace, CellAndFaceDofsSitAtTheirNodes) {
  const mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {1, 2, 3}, 2, 3, 2);
  const FESpace p2(m, 2);
  const auto& x = p2.dof_coordinates();
  for (int i = 0; i < m.n_vertices(); ++i) EXPECT_EQ((x[i] - m.vertices[i]).norm(), 0.0);
  for (int c = 0; c < m.n_cells(); ++c) {
    const auto dofs = p2.cell_dofs(c);
    for (int v = 0; v < 4; ++v) EXPECT_EQ(dofs[v], m.cells[c][v]);
    for (int e = 0; e < 6; ++e) {
      const Eigen::Vector3d mid = 0.5 * (m.vertices[m.cells[c][kTetEdges[e][0]]] + m.vertices[m.cells[c][kTetEdges[e][1]]]);
      EXPECT_NEAR((x[dofs[4 + e]] - mid).norm(), 0.0, 1e-15);
    }
  }
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto dofs = p2.face_dofs(f);
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3d mid =
          0.5 * (m.vertices[m.faces[f][kTriangleEdges[e][0]]] + m.vertices[m.faces[f][kTriangleEdges[e][1]]]);
      EXPECT_NEAR((x[dofs[3 + e]] - mid).norm(), 0.0, 1e-15);
    }
  }
}

TEST(FESpace, EdgesAreUniqueAndSorted) {
  const mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {1, 1, 1}, 2, 2, 2);
  const FESpace p2(m, 2);
  const auto& e = p2.edges();
  EXPECT_TRUE(std::is_sorted(e.begin(), e.end()));
  EXPECT_TRUE(std::adjacent_find(e.begin(), e.end()) == e.end());
  for (const auto& ab : e) EXPECT_LT(ab[0], ab[1]);
}

TEST(FESpace, RejectsFaceThatIsNotACellFace) {
  mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {1, 1, 1}, 2, 2, 2);
  m.faces.push_back({0, 2, 26});  // corner, mid-edge vertex and far corner: no common cell edge
  m.face_tag.push_back(9);
  EXPECT_THROW(FESpace(m, 2), InputError);
}

}  // namespace
}  // namespace aqueous::fem
