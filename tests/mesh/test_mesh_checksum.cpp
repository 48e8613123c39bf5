// mesh_checksum: equal for equal meshes, different after any change of a
// vertex, a cell or a region tag.
#include "aqueous/mesh/box_mesh.hpp"
#include "aqueous/mesh/mesh_checksum.hpp"

#include <gtest/gtest.h>

namespace aqueous {
namespace {

TEST(MeshChecksum, DetectsEveryKindOfChange) {
  const mesh::Mesh a = mesh::box_mesh({0, 0, 0}, {1, 1, 1}, 2, 2, 2);
  const std::string ref = mesh::mesh_checksum(a);
  EXPECT_EQ(ref.size(), 16u);
  EXPECT_EQ(ref, mesh::mesh_checksum(mesh::box_mesh({0, 0, 0}, {1, 1, 1}, 2, 2, 2)));
  mesh::Mesh moved = a;
  moved.vertices[3].x() += 1e-15;
  EXPECT_NE(ref, mesh::mesh_checksum(moved));
  mesh::Mesh renumbered = a;
  std::swap(renumbered.cells[0][0], renumbered.cells[0][1]);
  EXPECT_NE(ref, mesh::mesh_checksum(renumbered));
  mesh::Mesh retagged = a;
  retagged.cell_region[5] += 1;
  EXPECT_NE(ref, mesh::mesh_checksum(retagged));
  EXPECT_NE(ref, mesh::mesh_checksum(mesh::box_mesh({0, 0, 0}, {1, 1, 1}, 3, 2, 2)));
}

}  // namespace
}  // namespace aqueous
