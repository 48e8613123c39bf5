// Tetrahedron quality measures (see quality.hpp).
#include "aqueous/mesh/quality.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace aqueous::mesh {
namespace {

struct CellQuality {
  double min_dihedral_rad;
  double radius_ratio;
  double volume;
  double longest_edge;
};

CellQuality cell_quality(const Mesh& mesh, int c) {
  const auto& t = mesh.cells[c];
  const Eigen::Vector3d p[4] = {mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], mesh.vertices[t[3]]};
  const Eigen::Vector3d a = p[1] - p[0], b = p[2] - p[0], d = p[3] - p[0];
  const double volume = a.cross(b).dot(d) / 6.0;
  const double vol = std::abs(volume);

  // Face k is opposite vertex k; n[k] its area vector, pointing away from vertex k.
  const int face[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  Eigen::Vector3d n[4];
  double area_sum = 0.0;
  for (int k = 0; k < 4; ++k) {
    const auto& f = face[k];
    n[k] = 0.5 * (p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]);
    if (n[k].dot(p[k] - p[f[0]]) > 0) n[k] = -n[k];
    area_sum += n[k].norm();
  }
  // Dihedral angle at the edge shared by faces k and l: pi - angle(n_k, n_l).
  double min_dihedral = std::numbers::pi;
  for (int k = 0; k < 4; ++k)
    for (int l = k + 1; l < 4; ++l) {
      const double nk = n[k].norm(), nl = n[l].norm();
      if (nk == 0.0 || nl == 0.0) {
        min_dihedral = 0.0;
        continue;
      }
      const double cosang = std::clamp(n[k].dot(n[l]) / (nk * nl), -1.0, 1.0);
      min_dihedral = std::min(min_dihedral, std::numbers::pi - std::acos(cosang));
    }

  // r_in = 3V / sum(face areas); r_circ = |a^2 (b x d) + b^2 (d x a) + d^2 (a x b)| / (12 V).
  double ratio = 0.0;
  if (vol > 0.0) {
    const double r_in = 3.0 * vol / area_sum;
    const Eigen::Vector3d num = a.squaredNorm() * b.cross(d) + b.squaredNorm() * d.cross(a) + d.squaredNorm() * a.cross(b);
    const double r_circ = num.norm() / (12.0 * vol);
    ratio = 3.0 * r_in / r_circ;
  }
  double longest = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) longest = std::max(longest, (p[i] - p[j]).norm());
  return {min_dihedral, ratio, volume, longest};
}

}  // namespace

QualityReport mesh_quality(const Mesh& mesh) {
  QualityReport q;
  q.n_cells = mesh.n_cells();
  if (q.n_cells == 0) return q;
  q.min_dihedral_deg = 180.0;
  q.min_radius_ratio = 1.0;
  double sum_dihedral = 0.0, sum_ratio = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const CellQuality cq = cell_quality(mesh, c);
    const double deg = cq.min_dihedral_rad * 180.0 / std::numbers::pi;
    q.min_dihedral_deg = std::min(q.min_dihedral_deg, deg);
    q.min_radius_ratio = std::min(q.min_radius_ratio, cq.radius_ratio);
    sum_dihedral += deg;
    sum_ratio += cq.radius_ratio;
    const double l3 = cq.longest_edge * cq.longest_edge * cq.longest_edge;
    if (std::abs(cq.volume) <= 1e-12 * l3)
      ++q.n_degenerate;
    else if (cq.volume < 0.0)
      ++q.n_inverted;
  }
  q.mean_min_dihedral_deg = sum_dihedral / q.n_cells;
  q.mean_radius_ratio = sum_ratio / q.n_cells;
  return q;
}

QualityReport check_quality(const Mesh& mesh) {
  const QualityReport q = mesh_quality(mesh);
  if (q.n_inverted > 0 || q.n_degenerate > 0)
    throw InputError("mesh has " + std::to_string(q.n_inverted) + " inverted and " + std::to_string(q.n_degenerate) +
                     " degenerate cells (of " + std::to_string(q.n_cells) + "); expected none");
  return q;
}

}  // namespace aqueous::mesh
