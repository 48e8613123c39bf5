// Structured tetrahedral box mesh: Kuhn (Freudenthal) split of each hexahedron
// into the 6 tetrahedra around its main diagonal (0,0,0)-(1,1,1).
//
// Every hexahedron is split the same way, so the diagonals of shared quads
// agree and the mesh is conforming. Vertex (i,j,k) has id
// i + (nx+1) (j + (ny+1) k). Boundary triangles are the tetrahedron faces
// lying in a side plane, listed in mesh.faces with outward normal
// ((b-a) x (c-a) points out of the box) and tagged 1..6 in the order
// xmin, xmax, ymin, ymax, zmin, zmax.
#include "aqueous/mesh/box_mesh.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <string>

namespace aqueous::mesh {

Mesh box_mesh(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, int nx, int ny, int nz) {
  if (nx < 1 || ny < 1 || nz < 1)
    throw InputError("box_mesh: need at least one cell per direction (got " + std::to_string(nx) + " x " +
                     std::to_string(ny) + " x " + std::to_string(nz) + ")");
  if (!(upper.array() > lower.array()).all()) throw InputError("box_mesh: upper corner must exceed lower corner");
  const std::array<int, 3> n{nx, ny, nz};
  Mesh mesh;
  auto vertex_id = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  mesh.vertices.reserve(static_cast<std::size_t>(nx + 1) * (ny + 1) * (nz + 1));
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const Eigen::Vector3d t(double(i) / nx, double(j) / ny, double(k) / nz);
        Eigen::Vector3d x = lower + (upper - lower).cwiseProduct(t);
        // exact end coordinates (no rounding of lower + (upper - lower) * 1)
        for (int d = 0; d < 3; ++d)
          if ((d == 0 ? i : d == 1 ? j : k) == n[d]) x(d) = upper(d);
        mesh.vertices.push_back(x);
      }

  // The 6 paths from corner (0,0,0) to (1,1,1) along axis permutations.
  std::array<int, 3> perm{0, 1, 2};
  std::vector<std::array<int, 3>> perms;
  do perms.push_back(perm);
  while (std::next_permutation(perm.begin(), perm.end()));

  mesh.cells.reserve(static_cast<std::size_t>(6) * nx * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& p : perms) {
          std::array<int, 3> ijk{i, j, k};
          std::array<int, 4> tet;
          tet[0] = vertex_id(ijk[0], ijk[1], ijk[2]);
          for (int s = 0; s < 3; ++s) {
            ++ijk[p[s]];
            tet[s + 1] = vertex_id(ijk[0], ijk[1], ijk[2]);
          }
          mesh.cells.push_back(tet);
          if (mesh.cell_volume(mesh.n_cells() - 1) < 0.0) std::swap(mesh.cells.back()[2], mesh.cells.back()[3]);
        }
  mesh.cell_region.assign(mesh.cells.size(), 1);
  mesh.regions = {{"domain", 1}};

  // Boundary faces: tetrahedron faces whose three vertices share a side index.
  auto index_of = [&](int v) {
    return std::array<int, 3>{v % (nx + 1), (v / (nx + 1)) % (ny + 1), v / ((nx + 1) * (ny + 1))};
  };
  const std::array<const char*, 6> names{"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  for (const auto& tet : mesh.cells)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> tri;
      for (int a = 0, m = 0; a < 4; ++a)
        if (a != skip) tri[m++] = tet[a];
      const auto i0 = index_of(tri[0]), i1 = index_of(tri[1]), i2 = index_of(tri[2]);
      for (int d = 0; d < 3; ++d)
        for (int side = 0; side < 2; ++side) {
          const int plane = side == 0 ? 0 : n[d];
          if (i0[d] != plane || i1[d] != plane || i2[d] != plane) continue;
          // Orient outward: normal along -e_d on the min side, +e_d on the max side.
          const Eigen::Vector3d normal = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                                             .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
          if ((side == 0 ? -normal(d) : normal(d)) < 0.0) std::swap(tri[1], tri[2]);
          mesh.faces.push_back(tri);
          mesh.face_tag.push_back(2 * d + side + 1);
        }
    }
  for (int t = 0; t < 6; ++t) mesh.boundaries.push_back({names[t], t + 1});
  return mesh;
}

}  // namespace aqueous::mesh
