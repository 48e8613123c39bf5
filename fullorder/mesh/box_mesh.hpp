#pragma once
// Structured tetrahedral meshes of boxes, for tests and verification studies.
#include "aqueous/mesh/mesh.hpp"

namespace aqueous::mesh {

/// Box [x0,x1]x[y0,y1]x[z0,z1] split into nx*ny*nz hexahedra, each cut into 6
/// positively oriented tetrahedra (Kuhn/Freudenthal split, conforming).
/// One volume group "domain" (tag 1); the six sides are surface groups
/// "xmin","xmax","ymin","ymax","zmin","zmax" (tags 1..6).
Mesh box_mesh(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, int nx, int ny, int nz);

}  // namespace aqueous::mesh
