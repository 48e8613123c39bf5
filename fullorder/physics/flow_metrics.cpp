// Mean and maximum speed of a P2 velocity field (see flow_metrics.hpp).
#include "aqueous/physics/flow_metrics.hpp"

#include "aqueous/fem/cell_values.hpp"

#include <algorithm>
#include <cmath>

namespace aqueous::physics {
namespace {
bool selected(const std::vector<int>& tags, int tag) {
  return tags.empty() || std::find(tags.begin(), tags.end(), tag) != tags.end();
}
}  // namespace

double mean_speed(const fem::FESpace& V, const Eigen::VectorXd& u, const std::vector<int>& region_tags) {
  const auto& mesh = V.mesh();
  const int n = V.n_dofs();
  double integral = 0.0, volume = 0.0;
#pragma omp parallel reduction(+ : integral, volume)
  {
    fem::CellValues cv(V, 6);
#pragma omp for schedule(static)
    for (int c = 0; c < mesh.n_cells(); ++c) {
      if (!selected(region_tags, mesh.cell_region[c])) continue;
      cv.reinit(c);
      const auto dofs = cv.dofs();
      for (int q = 0; q < cv.n_points(); ++q) {
        Eigen::Vector3d uq = Eigen::Vector3d::Zero();
        for (int i = 0; i < cv.n_dofs(); ++i)
          for (int k = 0; k < 3; ++k) uq[k] += cv.shape(q, i) * u[k * n + dofs[i]];
        integral += uq.norm() * cv.jxw(q);
        volume += cv.jxw(q);
      }
    }
  }
  return volume > 0 ? integral / volume : 0.0;
}

double max_nodal_speed(const fem::FESpace& V, const Eigen::VectorXd& u, const std::vector<int>& region_tags) {
  const auto& mesh = V.mesh();
  const int n = V.n_dofs();
  double vmax = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    if (!selected(region_tags, mesh.cell_region[c])) continue;
    for (int d : V.cell_dofs(c)) vmax = std::max(vmax, std::hypot(u[d], u[n + d], u[2 * n + d]));
  }
  return vmax;
}

std::vector<double> interleave_components(const Eigen::VectorXd& blocks, int n_points) {
  std::vector<double> out(3 * static_cast<std::size_t>(n_points));
  for (int i = 0; i < n_points; ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = blocks[k * n_points + i];
  return out;
}

}  // namespace aqueous::physics
