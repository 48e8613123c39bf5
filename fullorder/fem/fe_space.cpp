// Dof numbering of the continuous P1/P2 space: vertices, then unique edges.
#include "aqueous/fem/fe_space.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/lagrange.hpp"

#include <algorithm>
#include <cstdint>
#include <string>

namespace aqueous::fem {
namespace {

std::uint64_t edge_key(int a, int b, int n_vertices) {
  if (a > b) std::swap(a, b);
  return static_cast<std::uint64_t>(a) * static_cast<std::uint64_t>(n_vertices) + static_cast<std::uint64_t>(b);
}

void check_mesh(const mesh::Mesh& mesh) {
  const int nv = mesh.n_vertices();
  if (static_cast<int>(mesh.cell_region.size()) != mesh.n_cells())
    throw InputError("mesh has " + std::to_string(mesh.n_cells()) + " cells but " +
                     std::to_string(mesh.cell_region.size()) + " region tags");
  if (static_cast<int>(mesh.face_tag.size()) != mesh.n_faces())
    throw InputError("mesh has " + std::to_string(mesh.n_faces()) + " faces but " +
                     std::to_string(mesh.face_tag.size()) + " face tags");
  for (int c = 0; c < mesh.n_cells(); ++c)
    for (int v : mesh.cells[c])
      if (v < 0 || v >= nv)
        throw InputError("mesh cell " + std::to_string(c) + " refers to vertex " + std::to_string(v) + " (mesh has " +
                         std::to_string(nv) + ")");
  for (int c = 0; c < mesh.n_cells(); ++c)
    if (mesh.cell_volume(c) == 0.0) throw InputError("mesh cell " + std::to_string(c) + " is degenerate (zero volume)");
  for (int f = 0; f < mesh.n_faces(); ++f)
    for (int v : mesh.faces[f])
      if (v < 0 || v >= nv)
        throw InputError("mesh face " + std::to_string(f) + " refers to vertex " + std::to_string(v) + " (mesh has " +
                         std::to_string(nv) + ")");
}

}  // namespace

FESpace::FESpace(const mesh::Mesh& mesh, int degree)
    : mesh_(&mesh), degree_(degree), n_cell_dofs_(n_tet_nodes(degree)), n_face_dofs_(n_triangle_nodes(degree)) {
  check_mesh(mesh);
  const int nv = mesh.n_vertices();
  const int nc = mesh.n_cells();
  const int nf = mesh.n_faces();
  cell_dofs_.resize(static_cast<std::size_t>(nc) * n_cell_dofs_);
  face_dofs_.resize(static_cast<std::size_t>(nf) * n_face_dofs_);
  for (int c = 0; c < nc; ++c)
    for (int i = 0; i < 4; ++i) cell_dofs_[static_cast<std::size_t>(c) * n_cell_dofs_ + i] = mesh.cells[c][i];
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) face_dofs_[static_cast<std::size_t>(f) * n_face_dofs_ + i] = mesh.faces[f][i];
  dof_coordinates_ = mesh.vertices;
  n_dofs_ = nv;
  if (degree_ == 1) return;

  // Unique edges: sort the keys of all cell edges.
  std::vector<std::uint64_t> keys;
  keys.reserve(static_cast<std::size_t>(nc) * 6);
  for (const auto& cell : mesh.cells)
    for (const auto& e : kTetEdges) keys.push_back(edge_key(cell[e[0]], cell[e[1]], nv));
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  edges_.resize(keys.size());
  for (std::size_t e = 0; e < keys.size(); ++e)
    edges_[e] = {static_cast<int>(keys[e] / nv), static_cast<int>(keys[e] % nv)};
  auto edge_id = [&](int a, int b) -> int {
    const auto k = edge_key(a, b, nv);
    const auto it = std::lower_bound(keys.begin(), keys.end(), k);
    return (it != keys.end() && *it == k) ? static_cast<int>(it - keys.begin()) : -1;
  };
  for (int c = 0; c < nc; ++c)
    for (int e = 0; e < 6; ++e)
      cell_dofs_[static_cast<std::size_t>(c) * 10 + 4 + e] =
          nv + edge_id(mesh.cells[c][kTetEdges[e][0]], mesh.cells[c][kTetEdges[e][1]]);
  for (int f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const int id = edge_id(mesh.faces[f][kTriangleEdges[e][0]], mesh.faces[f][kTriangleEdges[e][1]]);
      if (id < 0)
        throw InputError("mesh face " + std::to_string(f) + " (tag " + std::to_string(mesh.face_tag[f]) +
                         ") is not a face of any cell");
      face_dofs_[static_cast<std::size_t>(f) * 6 + 3 + e] = nv + id;
    }
  n_dofs_ = nv + static_cast<int>(edges_.size());
  dof_coordinates_.reserve(n_dofs_);
  for (const auto& e : edges_) dof_coordinates_.push_back(0.5 * (mesh.vertices[e[0]] + mesh.vertices[e[1]]));
}

Eigen::VectorXd interpolate(const FESpace& space, const ScalarFunction& f) {
  Eigen::VectorXd u(space.n_dofs());
  const auto& x = space.dof_coordinates();
  for (int i = 0; i < space.n_dofs(); ++i) u(i) = f(x[i]);
  return u;
}

}  // namespace aqueous::fem
