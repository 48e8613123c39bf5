// Axisymmetry measures of a velocity field about the z axis (see flow_symmetry.hpp).
#include "aqueous/physics/flow_symmetry.hpp"

#include "aqueous/common/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace aqueous::physics {
namespace {

bool selected(const std::vector<int>& tags, int tag) {
  return tags.empty() || std::find(tags.begin(), tags.end(), tag) != tags.end();
}

}  // namespace

AxisymmetryMeasure measure_axisymmetry(const fem::PointLocator& locator, const fem::FESpace& V,
                                       const Eigen::VectorXd& u, const std::vector<Eigen::Vector2d>& rings,
                                       const AxisymmetryOptions& options) {
  const int n = V.n_dofs();
  const int N = options.n_angles;
  if (u.size() != 3 * static_cast<Eigen::Index>(n))
    throw InputError("axisymmetry: velocity has " + std::to_string(u.size()) + " entries, expected 3 x " +
                     std::to_string(n));
  if (N < 3) throw InputError("axisymmetry: n_angles must be >= 3 (got " + std::to_string(N) + ")");
  const std::array<Eigen::VectorXd, 3> comp = {u.segment(0, n), u.segment(n, n), u.segment(2 * n, n)};
  const auto& mesh = locator.mesh();

  double dev2 = 0.0, norm2 = 0.0, speed_dev2 = 0.0, speed_norm2 = 0.0;
  std::vector<std::array<double, 2>> ring_speed;  // (mean, std) of |u| per used ring
  std::vector<Eigen::Vector3d> U(N);              // (u_r, u_theta, u_z) at each angle
  std::vector<double> speed(N);
  int n_used = 0;
  for (const auto& rz : rings) {
    const double r = rz.x(), z = rz.y();
    if (!(r > 0.0)) throw InputError("axisymmetry: ring radius must be positive (got " + std::to_string(r) + " m)");
    bool inside = true;
    for (int j = 0; j < N && inside; ++j) {
      const double th = 2.0 * std::numbers::pi * j / N, c = std::cos(th), s = std::sin(th);
      const auto loc = locator.locate({r * c, r * s, z}, 1e-10);
      if (!loc || !selected(options.region_tags, mesh.cell_region[loc->cell])) {
        inside = false;
        break;
      }
      Eigen::Vector3d v;
      for (int k = 0; k < 3; ++k) v[k] = fem::evaluate(V, comp[k], *loc);
      U[j] = {c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z()};
      speed[j] = v.norm();
    }
    if (!inside) continue;
    ++n_used;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double mean_speed = 0.0;
    for (int j = 0; j < N; ++j) mean += U[j] / N, mean_speed += speed[j] / N;
    double var_speed = 0.0;
    for (int j = 0; j < N; ++j) {
      dev2 += r * (U[j] - mean).squaredNorm();
      norm2 += r * U[j].squaredNorm();
      speed_dev2 += r * (speed[j] - mean_speed) * (speed[j] - mean_speed);
      speed_norm2 += r * speed[j] * speed[j];
      var_speed += (speed[j] - mean_speed) * (speed[j] - mean_speed) / N;
    }
    ring_speed.push_back({mean_speed, std::sqrt(var_speed)});
  }
  if (n_used == 0)
    throw InputError("axisymmetry: none of the " + std::to_string(rings.size()) +
                     " rings lies entirely inside the mesh and the selected regions");

  AxisymmetryMeasure m;
  m.n_rings = n_used;
  m.n_angles = N;
  m.rel_deviation = norm2 > 0.0 ? std::sqrt(dev2 / norm2) : 0.0;
  m.speed_rel_deviation = speed_norm2 > 0.0 ? std::sqrt(speed_dev2 / speed_norm2) : 0.0;
  double largest = 0.0;
  for (const auto& [mean, sd] : ring_speed) largest = std::max(largest, mean);
  for (const auto& [mean, sd] : ring_speed)
    if (largest > 0.0 && mean >= options.speed_floor * largest)
      m.max_ring_speed_deviation = std::max(m.max_ring_speed_deviation, sd / mean);
  return m;
}

AxisymmetryMeasure measure_axisymmetry(const fem::PointLocator& locator, const fem::FESpace& V,
                                       const Eigen::VectorXd& u, const AxisymmetryOptions& options) {
  if (options.n_r < 1 || options.n_z < 1)
    throw InputError("axisymmetry: the ring grid needs n_r, n_z >= 1 (got " + std::to_string(options.n_r) + ", " +
                     std::to_string(options.n_z) + ")");
  const auto& mesh = locator.mesh();
  double r_max = 0.0, z_min = std::numeric_limits<double>::max(), z_max = std::numeric_limits<double>::lowest();
  bool any = false;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    if (!selected(options.region_tags, mesh.cell_region[c])) continue;
    any = true;
    for (int v : mesh.cells[c]) {
      const auto& x = mesh.vertices[v];
      r_max = std::max(r_max, std::hypot(x.x(), x.y()));
      z_min = std::min(z_min, x.z());
      z_max = std::max(z_max, x.z());
    }
  }
  if (!any) throw InputError("axisymmetry: no cell in the selected regions");
  std::vector<Eigen::Vector2d> rings;
  rings.reserve(static_cast<std::size_t>(options.n_r) * options.n_z);
  for (int j = 0; j < options.n_z; ++j)
    for (int i = 0; i < options.n_r; ++i)
      rings.emplace_back((i + 0.5) * r_max / options.n_r, z_min + (j + 0.5) * (z_max - z_min) / options.n_z);
  return measure_axisymmetry(locator, V, u, rings, options);
}

}  // namespace aqueous::physics
