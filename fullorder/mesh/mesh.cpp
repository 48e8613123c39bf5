// Mesh lookups and measures (volumes of tetrahedra, areas of triangles).
#include "aqueous/mesh/mesh.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Geometry>

namespace aqueous::mesh {
namespace {
const PhysicalGroup* find_group(const std::vector<PhysicalGroup>& groups, std::string_view name) {
  for (const auto& g : groups)
    if (g.name == name) return &g;
  return nullptr;
}
std::string list_names(const std::vector<PhysicalGroup>& groups) {
  std::string s;
  for (const auto& g : groups) s += (s.empty() ? "" : ", ") + g.name;
  return s.empty() ? "(none)" : s;
}
}  // namespace

int Mesh::region_tag(std::string_view name) const {
  if (const auto* g = find_group(regions, name)) return g->tag;
  throw InputError("mesh has no volume group '" + std::string(name) + "' (has: " + list_names(regions) + ")");
}

int Mesh::boundary_tag(std::string_view name) const {
  if (const auto* g = find_group(boundaries, name)) return g->tag;
  throw InputError("mesh has no surface group '" + std::string(name) + "' (has: " + list_names(boundaries) + ")");
}

bool Mesh::has_region(std::string_view name) const { return find_group(regions, name) != nullptr; }
bool Mesh::has_boundary(std::string_view name) const { return find_group(boundaries, name) != nullptr; }

double Mesh::cell_volume(int c) const {
  const auto& t = cells[c];
  const Eigen::Vector3d a = vertices[t[1]] - vertices[t[0]];
  const Eigen::Vector3d b = vertices[t[2]] - vertices[t[0]];
  const Eigen::Vector3d d = vertices[t[3]] - vertices[t[0]];
  return a.cross(b).dot(d) / 6.0;
}

double Mesh::face_area(int f) const {
  const auto& t = faces[f];
  return 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
}

double region_volume(const Mesh& mesh, int region_tag) {
  double v = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c)
    if (mesh.cell_region[c] == region_tag) v += mesh.cell_volume(c);
  return v;
}

double boundary_area(const Mesh& mesh, int surface_tag) {
  double a = 0.0;
  for (int f = 0; f < mesh.n_faces(); ++f)
    if (mesh.face_tag[f] == surface_tag) a += mesh.face_area(f);
  return a;
}

}  // namespace aqueous::mesh
