// Local reduced sources (see sources.hpp).
#include "aqueous/rom/sources.hpp"

#include "aqueous/la/dense_kernels.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/physics/transport_sources.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <bit>
#include <cmath>
#include <sstream>
#include <string>

namespace aqueous::rom {
namespace {

std::string point_mm(const Eigen::Vector3d& x) {
  std::ostringstream s;
  s.precision(4);
  s << x.x() * 1e3 << "," << x.y() * 1e3 << "," << x.z() * 1e3;
  return s.str();
}

}  // namespace

InterpolationStencil cubic_stencil(const std::vector<double>& grid, double x, const char* key) {
  const int N = static_cast<int>(grid.size());
  if (N == 0) throw InputError(std::string(key) + ": no interpolation grid");
  const double slack = 1e-9 * std::max(1.0, std::abs(grid.back() - grid.front()));
  if (!(x >= grid.front() - slack && x <= grid.back() + slack))
    throw InputError(std::string(key) + " " + std::to_string(x) + " is outside the interpolation grid [" +
                     std::to_string(grid.front()) + ", " + std::to_string(grid.back()) + "] of the reduced model");
  InterpolationStencil s;
  if (N == 1) {
    s.n = 1;
    s.weight[0] = 1.0;
    return s;
  }
  const int j = std::clamp(static_cast<int>(std::upper_bound(grid.begin(), grid.end(), x) - grid.begin()) - 1, 0, N - 2);
  const int n = std::min(4, N);
  int first = std::clamp(j - 1, 0, N - n);  // nodes j-1 .. j+2, shifted inside the grid
  s.n = n;
  for (int m = 0; m < n; ++m) {
    s.index[m] = first + m;
    double w = 1.0;
    for (int l = 0; l < n; ++l)
      if (l != m) w *= (x - grid[first + l]) / (grid[first + m] - grid[first + l]);
    s.weight[m] = w;
  }
  return s;
}

InjectionProjector::InjectionProjector(const MeshData& mesh, const SparseMatrix& mass, const Eigen::MatrixXd& basis,
                                       double radius_m, double core_radii)
    : mesh_(mesh), radius_(radius_m), core_(core_radii), mass_(mass) {
  const int n = mesh.n_vertices();
  if (n == 0 || mass.rows() != n || basis.rows() != n)
    throw InputError("injection source: the reduced model needs the P1 mesh of its " + std::to_string(basis.rows()) +
                     " dofs (snapshot files without /mesh, or P2?)");
  if (!(radius_m > 0.0)) throw InputError("injection radius must be positive, got " + std::to_string(radius_m));
  if (!(core_radii >= 1.0 && core_radii <= kSupportRadii))
    throw InputError("injection core must be between 1 and " + std::to_string(kSupportRadii) + " radii, got " +
                     std::to_string(core_radii));
  mass_basis_t_ = (mass * basis).transpose();
  barycentric_maps_.resize(mesh.cells.size());
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const auto& v = mesh.cells[c];
    Eigen::Matrix3d J;
    for (int a = 0; a < 3; ++a) J.col(a) = mesh.vertices[v[a + 1]] - mesh.vertices[v[0]];
    const Eigen::Matrix3d B = J.inverse();  // a degenerate cell: inf/NaN, never found
    barycentric_maps_[c].leftCols<3>() = B;
    barycentric_maps_[c].col(3) = -B * mesh.vertices[v[0]];
  }
  lumped_ = mass * Eigen::VectorXd::Ones(n);
  // regions each vertex touches (bit per tag): the bolus stays in the region of its
  // centre, as physics::injection_bolus with the anterior chamber (no drug through the iris)
  vertex_regions_.assign(n, 0u);
  for (int c = 0; c < mesh.n_cells() && !mesh.cell_region.empty(); ++c) {
    const int tag = mesh.cell_region[c];
    if (tag >= 0 && tag < 32)
      for (int a : mesh.cells[c]) vertex_regions_[a] |= (1u << tag);
  }
  // bucket grids over the bounding box
  Eigen::Vector3d lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-12);
  lower_ = lo;
  auto dims_for = [&](double bucket) {
    std::array<int, 3> d{};
    for (int k = 0; k < 3; ++k) d[k] = std::clamp(static_cast<int>(std::ceil(extent(k) / bucket)), 1, 256);
    return d;
  };
  auto bucket_of = [&](const Eigen::Vector3d& x, double bucket, const std::array<int, 3>& d) {
    std::array<int, 3> b{};
    for (int k = 0; k < 3; ++k) b[k] = std::clamp(static_cast<int>((x(k) - lower_(k)) / bucket), 0, d[k] - 1);
    return b;
  };
  // buckets of one radius: the 6 R ball then visits ~1.5 times its volume
  vertex_bucket_ = std::max(radius_, extent.maxCoeff() / 256.0);
  vertex_dims_ = dims_for(vertex_bucket_);
  const std::size_t n_buckets = static_cast<std::size_t>(vertex_dims_[0]) * vertex_dims_[1] * vertex_dims_[2];
  std::vector<std::size_t> bucket(n);
  vertex_start_.assign(n_buckets + 1, 0);
  for (int i = 0; i < n; ++i) {
    const auto b = bucket_of(mesh.vertices[i], vertex_bucket_, vertex_dims_);
    bucket[i] = (static_cast<std::size_t>(b[2]) * vertex_dims_[1] + b[1]) * vertex_dims_[0] + b[0];
    ++vertex_start_[bucket[i] + 1];
  }
  for (std::size_t b = 0; b < n_buckets; ++b) vertex_start_[b + 1] += vertex_start_[b];
  vertex_ids_.resize(n);
  bucket_vertices_.resize(n);
  std::vector<int> fill(vertex_start_.begin(), vertex_start_.end() - 1);
  for (int i = 0; i < n; ++i) {
    const int at = fill[bucket[i]]++;
    vertex_ids_[at] = i;
    bucket_vertices_[at] = mesh.vertices[i];
  }
  // cells: bucket size ~ 2 x the mean cell extent
  double mean_extent = 0.0;
  for (const auto& c : mesh.cells) {
    Eigen::Vector3d clo = mesh.vertices[c[0]], chi = clo;
    for (int a = 1; a < 4; ++a) {
      clo = clo.cwiseMin(mesh.vertices[c[a]]);
      chi = chi.cwiseMax(mesh.vertices[c[a]]);
    }
    mean_extent += (chi - clo).maxCoeff();
  }
  mean_extent /= std::max(1, mesh.n_cells());
  cell_bucket_ = std::max(2.0 * mean_extent, extent.maxCoeff() / 128.0);
  cell_dims_ = dims_for(cell_bucket_);
  cell_buckets_.assign(static_cast<std::size_t>(cell_dims_[0]) * cell_dims_[1] * cell_dims_[2], {});
  for (int c = 0; c < mesh.n_cells(); ++c) {
    Eigen::Vector3d clo = mesh.vertices[mesh.cells[c][0]], chi = clo;
    for (int a = 1; a < 4; ++a) {
      clo = clo.cwiseMin(mesh.vertices[mesh.cells[c][a]]);
      chi = chi.cwiseMax(mesh.vertices[mesh.cells[c][a]]);
    }
    const auto b0 = bucket_of(clo, cell_bucket_, cell_dims_), b1 = bucket_of(chi, cell_bucket_, cell_dims_);
    for (int z = b0[2]; z <= b1[2]; ++z)
      for (int y = b0[1]; y <= b1[1]; ++y)
        for (int x = b0[0]; x <= b1[0]; ++x)
          cell_buckets_[(static_cast<std::size_t>(z) * cell_dims_[1] + y) * cell_dims_[0] + x].push_back(c);
  }
}

int InjectionProjector::locate(const Eigen::Vector3d& x, double tolerance) const {
  std::array<int, 3> b{};
  for (int k = 0; k < 3; ++k) {
    const double f = (x(k) - lower_(k)) / cell_bucket_;
    if (f < -1e-9 || f > cell_dims_[k] + 1e-9) return -1;
    b[k] = std::clamp(static_cast<int>(f), 0, cell_dims_[k] - 1);
  }
  for (int c : cell_buckets_[(static_cast<std::size_t>(b[2]) * cell_dims_[1] + b[1]) * cell_dims_[0] + b[0]]) {
    const Eigen::Matrix<double, 3, 4>& map = barycentric_maps_[c];
    const Eigen::Vector3d xi = map.leftCols<3>() * x + map.col(3);
    const double l0 = 1.0 - xi.sum();
    if (xi.minCoeff() >= -tolerance && l0 >= -tolerance) return c;
  }
  return -1;
}

std::vector<int> InjectionProjector::vertices_near(const Eigen::Vector3d& x, double distance) const {
  const double d2 = distance * distance;
  const auto index = [&](int k, double v) {
    return std::clamp(static_cast<int>(std::floor((v - lower_(k)) / vertex_bucket_)), 0, vertex_dims_[k] - 1);
  };
  // the squared distance from x to the slab of bucket index b along axis k
  const auto gap2 = [&](int k, int b) {
    const double lo = lower_(k) + b * vertex_bucket_, hi = lo + vertex_bucket_;
    const double g = x(k) < lo ? lo - x(k) : (x(k) > hi ? x(k) - hi : 0.0);
    return g * g;
  };
  std::vector<int> out;
  for (int z = index(2, x(2) - distance); z <= index(2, x(2) + distance); ++z) {
    const double gz = gap2(2, z);
    if (gz > d2) continue;
    for (int y = index(1, x(1) - distance); y <= index(1, x(1) + distance); ++y) {
      const double gy = gz + gap2(1, y);
      if (gy > d2) continue;
      // the row's buckets along x that reach within the distance: one contiguous range
      const double reach = std::sqrt(d2 - gy);
      const std::size_t row = (static_cast<std::size_t>(z) * vertex_dims_[1] + y) * vertex_dims_[0];
      const int first = vertex_start_[row + index(0, x(0) - reach)], last = vertex_start_[row + index(0, x(0) + reach) + 1];
      for (int at = first; at < last; ++at)
        if ((bucket_vertices_[at] - x).squaredNorm() <= d2) out.push_back(vertex_ids_[at]);
    }
  }
  return out;
}

InjectionProjector::Result InjectionProjector::project(const Eigen::Vector3d& x0, double dose, bool reduce,
                                                       double reduce_core_radii,
                                                       const std::vector<double>& inner_radii) const {
  if (!(dose > 0.0)) throw InputError("dose must be positive, got " + std::to_string(dose));
  Result res;
  res.cell = locate(x0);
  if (res.cell < 0) throw InputError("injection location " + point_mm(x0) + " mm is outside the fluid mesh");
  res.region = mesh_.cell_region.empty() ? 0 : mesh_.cell_region[res.cell];
  for (std::size_t k = 0; k < mesh_.region_names.size(); ++k)
    if (mesh_.region_names[k] == "anterior_chamber")  // the same check as the full order's (eq. (7))
      physics::check_injection_point(
          [&](const Eigen::Vector3d& x) {
            const int cell = locate(x);
            return cell < 0 ? -1 : mesh_.cell_region[cell];
          },
          mesh_.region_tags[k], x0, radius_, point_mm(x0));
  // the support (g not negligible) in the bolus' region, split into the core and its tail
  std::vector<int> local;
  double tail_integral = 0.0, tail_norm2 = 0.0;  // (M 1)^T g and sum g^2 (M 1) over the tail
  const double r2 = radius_ * radius_, core2 = core_ * core_ * r2;
  for (int i : vertices_near(x0, kSupportRadii * radius_)) {
    if (!(mesh_.cell_region.empty() || res.region < 0 || res.region >= 32 || (vertex_regions_[i] >> res.region & 1u)))
      continue;
    const double d2 = (mesh_.vertices[i] - x0).squaredNorm();
    if (d2 <= core2) {
      local.push_back(i);
    } else {
      const double g = std::exp(-d2 / r2);
      tail_integral += lumped_(i) * g;
      tail_norm2 += lumped_(i) * g * g;
    }
  }
  // increasing, so the sums read the stored rows in order: through a bitmap of the vertices,
  // a few hundred words where a comparison sort of the core costs more than the scan
  {
    std::vector<std::uint64_t> marked((static_cast<std::size_t>(mesh_.n_vertices()) + 63) / 64, 0);
    for (int i : local) marked[static_cast<std::size_t>(i) >> 6] |= std::uint64_t{1} << (i & 63);
    local.clear();
    for (std::size_t w = 0; w < marked.size(); ++w)
      for (std::uint64_t bits = marked[w]; bits != 0; bits &= bits - 1)
        local.push_back(static_cast<int>(w * 64 + static_cast<std::size_t>(std::countr_zero(bits))));
  }
  res.n_local = static_cast<int>(local.size());
  Eigen::VectorXd g(local.size()), d2(local.size());
  for (std::size_t m = 0; m < local.size(); ++m) {
    d2(m) = (mesh_.vertices[local[m]] - x0).squaredNorm();
    g(m) = std::exp(-d2(m) / r2);
  }
  if (g.size() == 0 || g.maxCoeff() < 1e-3)
    throw InputError("injection radius " + std::to_string(radius_ * 1e3) +
                     " mm is not resolved by the mesh (no node within 2.6 radii of the centre)");
  // g on all vertices (zero off the set) for g^T M g over a set: a dense scatter is cheaper
  // than searching the set for every matrix entry
  Eigen::VectorXd g_all = Eigen::VectorXd::Zero(mass_.cols());
  const auto sums = [&](const std::vector<int>& set, const Eigen::VectorXd& gs, double& integral, double& norm2) {
    for (std::size_t m = 0; m < set.size(); ++m) g_all(set[m]) = gs(m);
    integral = norm2 = 0.0;
    for (std::size_t m = 0; m < set.size(); ++m) {
      const int i = set[m];
      integral += lumped_(i) * gs(m);
      double row = 0.0;  // (M g)_i over the set (M symmetric: column i holds row i)
      for (SparseMatrix::InnerIterator it(mass_, i); it; ++it) row += it.value() * g_all(it.row());
      norm2 += gs(m) * row;
    }
  };
  // ||c0_full - c0_core||_M <= s_full ||g_tail||_{M_L} + (s_core - s_full) ||g_core||_M (file comment)
  const auto distance_to_full = [&](double core_integral, double core_norm2, double out_integral, double out_norm2) {
    const double scale = dose / core_integral, scale_full = dose / (core_integral + out_integral);
    return out_integral > 0.0 ? scale_full * std::sqrt(out_norm2) + (scale - scale_full) * std::sqrt(std::max(0.0, core_norm2))
                              : 0.0;
  };
  // the bolus on a smaller core: the rest of the core joins the tail (before the core's own
  // sums: g_all then holds the smaller core only)
  struct Inner {
    std::vector<int> dofs;
    Eigen::VectorXd g;
    double integral = 0.0, norm2 = 0.0, out_integral = 0.0, out_norm2 = 0.0;
  };
  const auto inner_core = [&](double radii, const char* what) {
    if (!(radii >= 1.0 && radii < core_))
      throw InputError(std::string("injection: ") + what + " core of " + std::to_string(radii) +
                       " radii, expected at least 1 and below the core's " + std::to_string(core_));
    const double inner2 = radii * radii * r2;
    Inner in;
    in.out_integral = tail_integral;
    in.out_norm2 = tail_norm2;
    std::vector<double> gi;
    for (std::size_t m = 0; m < local.size(); ++m) {
      const double gm = g(static_cast<Eigen::Index>(m));
      if (d2(static_cast<Eigen::Index>(m)) <= inner2) {
        in.dofs.push_back(local[m]);
        gi.push_back(gm);
      } else {
        in.out_integral += lumped_(local[m]) * gm;
        in.out_norm2 += lumped_(local[m]) * gm * gm;
      }
    }
    if (in.dofs.empty()) throw InputError(std::string("injection: no vertex within the ") + what + " core");
    in.g = Eigen::Map<const Eigen::VectorXd>(gi.data(), static_cast<Eigen::Index>(gi.size()));
    sums(in.dofs, in.g, in.integral, in.norm2);
    for (int i : in.dofs) g_all(i) = 0.0;
    return in;
  };
  for (double radii : inner_radii) {
    Inner in = inner_core(radii, "inner");
    Result::InnerCore c;
    c.radii = radii;
    c.values = (dose / in.integral) * in.g;
    c.tail_norm = distance_to_full(in.integral, in.norm2, in.out_integral, in.out_norm2);
    c.dofs = std::move(in.dofs);
    res.inner.push_back(std::move(c));
  }
  const bool smaller = reduce && reduce_core_radii > 0.0 && reduce_core_radii < core_;
  Inner a0_core;
  if (smaller) a0_core = inner_core(reduce_core_radii, "a0");
  double integral = 0.0, norm2 = 0.0;
  sums(local, g, integral, norm2);
  const double scale = dose / integral;
  res.norm_squared = norm2 * scale * scale;
  res.values = scale * g;
  if (tail_integral > 0.0) {
    res.tail_mass_fraction = tail_integral / (integral + tail_integral);
    res.tail_norm = distance_to_full(integral, norm2, tail_integral, tail_norm2);
  }
  if (reduce) {
    // ||c0_full - Phi a0|| <= ||c0_core - Phi a0|| + ||c0_full - c0_core||, the first by Phi's M-orthonormality
    if (smaller) {
      const double s = dose / a0_core.integral;
      la::gathered_combination(mass_basis_t_, a0_core.dofs, a0_core.g, res.reduced);
      res.reduced *= s;
      res.projection_error = std::sqrt(std::max(0.0, a0_core.norm2 * s * s - res.reduced.squaredNorm())) +
                             distance_to_full(a0_core.integral, a0_core.norm2, a0_core.out_integral, a0_core.out_norm2);
      res.n_reduced = static_cast<int>(a0_core.dofs.size());
    } else {
      la::gathered_combination(mass_basis_t_, local, g, res.reduced);
      res.reduced *= scale;
      res.projection_error = std::sqrt(std::max(0.0, res.norm_squared - res.reduced.squaredNorm())) + res.tail_norm;
      res.n_reduced = res.n_local;
    }
  }
  res.dofs = std::move(local);
  return res;
}

}  // namespace aqueous::rom
