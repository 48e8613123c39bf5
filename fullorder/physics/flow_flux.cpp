// Face adjacency, oriented face fluxes and divergence integrals (see flow_flux.hpp).
#include "aqueous/physics/flow_flux.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/cell_values.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>

namespace aqueous::physics {
namespace {

using Key = std::array<int, 3>;

Key sorted_key(int a, int b, int c) {
  Key k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

void check_velocity(const fem::FESpace& space, const Eigen::VectorXd& u, const char* who) {
  if (u.size() != 3 * static_cast<Eigen::Index>(space.n_dofs()))
    throw InputError(std::string(who) + ": velocity has " + std::to_string(u.size()) + " entries, expected 3 x " +
                     std::to_string(space.n_dofs()));
}

bool selected(const std::vector<int>& tags, int tag) {
  return tags.empty() || std::find(tags.begin(), tags.end(), tag) != tags.end();
}

/// int div u_h (first) and int (div u_h)^2 (second) over the selected cells.
std::pair<double, double> divergence_integrals(const fem::FESpace& space, const Eigen::VectorXd& u,
                                               const std::vector<int>& region_tags) {
  const auto& mesh = space.mesh();
  const int n = space.n_dofs();
  fem::CellValues values(space, 2 * space.degree());
  double integral = 0.0, square = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    if (!selected(region_tags, mesh.cell_region[c])) continue;
    values.reinit(c);
    const auto dofs = values.dofs();
    for (int q = 0; q < values.n_points(); ++q) {
      double div = 0.0;
      for (int i = 0; i < values.n_dofs(); ++i)
        for (int d = 0; d < 3; ++d) div += u(d * n + dofs[i]) * values.gradients(q)(i, d);
      integral += div * values.jxw(q);
      square += div * div * values.jxw(q);
    }
  }
  return {integral, square};
}

}  // namespace

FaceAdjacency::FaceAdjacency(const mesh::Mesh& mesh)
    : mesh_(&mesh), cells_(mesh.n_faces(), {-1, -1}), sign_(mesh.n_faces(), {0.0, 0.0}) {
  std::vector<std::pair<Key, int>> faces;
  faces.reserve(mesh.n_faces());
  for (int f = 0; f < mesh.n_faces(); ++f)
    faces.emplace_back(sorted_key(mesh.faces[f][0], mesh.faces[f][1], mesh.faces[f][2]), f);
  std::sort(faces.begin(), faces.end());
  auto less_key = [](const std::pair<Key, int>& a, const Key& b) { return a.first < b; };
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const auto& t = mesh.cells[c];
    for (int skip = 0; skip < 4; ++skip) {
      int v[3], m = 0;
      for (int a = 0; a < 4; ++a)
        if (a != skip) v[m++] = t[a];
      const Key k = sorted_key(v[0], v[1], v[2]);
      for (auto it = std::lower_bound(faces.begin(), faces.end(), k, less_key); it != faces.end() && it->first == k;
           ++it) {
        const int f = it->second;
        const int slot = cells_[f][0] < 0 ? 0 : 1;
        if (slot == 1 && cells_[f][1] >= 0)
          throw InputError("mesh face " + std::to_string(f) + " is a face of more than two cells");
        const auto& tri = mesh.faces[f];
        const Eigen::Vector3d& a = mesh.vertices[tri[0]];
        const Eigen::Vector3d n = (mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a);
        cells_[f][slot] = c;
        sign_[f][slot] = n.dot(mesh.vertices[t[skip]] - a) > 0.0 ? -1.0 : 1.0;
      }
    }
  }
  for (int f = 0; f < mesh.n_faces(); ++f)
    if (cells_[f][0] < 0)
      throw InputError("mesh face " + std::to_string(f) + " (tag " + std::to_string(mesh.face_tag[f]) +
                       ") is not a face of any cell");
}

Eigen::Vector3d FaceAdjacency::normal_out_of(int f, int c) const {
  const auto& tri = mesh_->faces[f];
  const Eigen::Vector3d& a = mesh_->vertices[tri[0]];
  const Eigen::Vector3d n = (mesh_->vertices[tri[1]] - a).cross(mesh_->vertices[tri[2]] - a);
  return orientation(f, c) * n.normalized();
}

double FaceAdjacency::orientation_out_of(int f, std::optional<int> region_tag) const {
  const auto& cells = cells_[f];
  if (!region_tag) {
    if (cells[1] >= 0)
      throw InputError("face tag " + std::to_string(mesh_->face_tag[f]) +
                       " has internal faces: give the region the normal points out of");
    return sign_[f][0];
  }
  for (int s = 0; s < 2; ++s)
    if (cells[s] >= 0 && mesh_->cell_region[cells[s]] == *region_tag) {
      if (cells[1 - s] >= 0 && mesh_->cell_region[cells[1 - s]] == *region_tag)
        throw InputError("face " + std::to_string(f) + " (tag " + std::to_string(mesh_->face_tag[f]) +
                         ") lies inside region " + std::to_string(*region_tag) + ", not on its boundary");
      return sign_[f][s];
    }
  throw InputError("face " + std::to_string(f) + " (tag " + std::to_string(mesh_->face_tag[f]) +
                   ") does not touch region " + std::to_string(*region_tag));
}

double face_flux(const fem::FESpace& space, const Eigen::VectorXd& u, const FaceAdjacency& adjacency, int face_tag,
                 std::optional<int> out_of_region) {
  check_velocity(space, u, "face_flux");
  const auto& mesh = space.mesh();
  if (&adjacency.mesh() != &mesh) throw InputError("face_flux: adjacency built on another mesh");
  const int n = space.n_dofs();
  fem::FaceValues values(space, 2 * space.degree());
  double flux = 0.0;
  for (int f = 0; f < mesh.n_faces(); ++f) {
    if (mesh.face_tag[f] != face_tag) continue;
    values.reinit(f);
    const double sign = adjacency.orientation_out_of(f, out_of_region);
    const auto dofs = values.dofs();
    double face = 0.0;
    for (int q = 0; q < values.n_points(); ++q) {
      Eigen::Vector3d uq = Eigen::Vector3d::Zero();
      for (int i = 0; i < values.n_dofs(); ++i)
        for (int d = 0; d < 3; ++d) uq(d) += values.shape(q, i) * u(d * n + dofs[i]);
      face += uq.dot(values.normal()) * values.jxw(q);
    }
    flux += sign * face;
  }
  return flux;
}

double net_outflow(const fem::FESpace& space, const Eigen::VectorXd& u, const std::vector<int>& region_tags) {
  check_velocity(space, u, "net_outflow");
  return divergence_integrals(space, u, region_tags).first;
}

double divergence_l2_norm(const fem::FESpace& space, const Eigen::VectorXd& u, const std::vector<int>& region_tags) {
  check_velocity(space, u, "divergence_l2_norm");
  return std::sqrt(divergence_integrals(space, u, region_tags).second);
}

Eigen::VectorXd velocity_component(const fem::FESpace& space, const Eigen::VectorXd& u, int i) {
  check_velocity(space, u, "velocity_component");
  if (i < 0 || i > 2) throw InputError("velocity_component: component " + std::to_string(i) + " is not 0, 1 or 2");
  return u.segment(static_cast<Eigen::Index>(i) * space.n_dofs(), space.n_dofs());
}

}  // namespace aqueous::physics
