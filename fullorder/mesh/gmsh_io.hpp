#pragma once
// Reading Gmsh MSH files into a Mesh (the Gmsh calls stay in gmsh_io.cpp).
#include "aqueous/mesh/mesh.hpp"

#include <string>

namespace aqueous::mesh {

/// Reads a Gmsh MSH file (e.g. one written by build_anterior_segment) into a
/// Mesh: linear tetrahedra of every volume physical group (re-oriented to
/// positive volume), triangles of every surface physical group, compact 0-based
/// vertex ids, coordinates as stored in the file (metres for our files).
/// @throws InputError naming the path if it is missing, unreadable or holds no
///         tetrahedra in a volume physical group.
Mesh read_msh(const std::string& path);

}  // namespace aqueous::mesh
