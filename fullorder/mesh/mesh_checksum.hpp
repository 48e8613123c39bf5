#pragma once
// A fingerprint of a mesh, so that files computed on one mesh (flow fields,
// transport snapshots, reduced bases) are never combined with another.
//
// FNV-1a 64 over the vertex coordinates (bit patterns), the cells and their
// region tags; faces are not included (the same cells with other boundary
// tags give the same dof numbering). Written as 16 lower-case hex digits.
#include "aqueous/mesh/mesh.hpp"

#include <string>

namespace aqueous::mesh {

/// 16 hex digits, equal for meshes with bitwise equal vertices, cells and region tags.
std::string mesh_checksum(const Mesh& mesh);

}  // namespace aqueous::mesh
