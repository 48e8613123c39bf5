#pragma once
// Outer boundary of a tetrahedral mesh and a check that it is fully tagged.
#include "aqueous/mesh/mesh.hpp"

#include <array>
#include <span>
#include <string_view>
#include <vector>

namespace aqueous::mesh {

/// Triangles that belong to exactly one cell (the outer boundary), each as the
/// cell's face with outward orientation, sorted by sorted-vertex key.
std::vector<std::array<int, 3>> outer_boundary_faces(const Mesh& mesh);

/// How the outer boundary is covered by a set of surface groups.
struct BoundaryTagReport {
  int n_boundary_faces = 0;   ///< triangles on the outer boundary
  int n_untagged = 0;         ///< boundary triangles in none of the groups
  int n_multiply_tagged = 0;  ///< boundary triangles in more than one group (or twice in one)
  int n_tagged_interior = 0;  ///< triangles of the groups that are not on the outer boundary
  std::array<int, 3> first_untagged{-1, -1, -1};  ///< vertices of one untagged boundary triangle, for diagnostics
  bool ok() const { return n_untagged == 0 && n_multiply_tagged == 0 && n_tagged_interior == 0; }
};

/// Checks that every outer boundary triangle is in exactly one of `groups` and
/// that those groups hold nothing else.
/// @throws InputError if a group name is not in the mesh.
BoundaryTagReport check_boundary_tags(const Mesh& mesh, std::span<const std::string_view> groups);

}  // namespace aqueous::mesh
