// Bucket-grid point location in tetrahedral meshes and point evaluation.
#include "aqueous/fem/point_locator.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/lagrange.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace aqueous::fem {

PointLocator::PointLocator(const mesh::Mesh& mesh) : mesh_(&mesh) {
  const int nc = mesh.n_cells();
  if (nc == 0) throw InputError("PointLocator: mesh has no cells");
  lower_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  upper_ = -lower_;
  std::vector<Eigen::Vector3d> cell_lo(nc), cell_hi(nc);
  inverse_jacobian_.resize(nc);
  Eigen::Vector3d mean_extent = Eigen::Vector3d::Zero();
  for (int c = 0; c < nc; ++c) {
    const auto& t = mesh.cells[c];
    cell_lo[c] = cell_hi[c] = mesh.vertices[t[0]];
    Eigen::Matrix3d J;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& v = mesh.vertices[t[k + 1]];
      J.col(k) = v - mesh.vertices[t[0]];
      cell_lo[c] = cell_lo[c].cwiseMin(v);
      cell_hi[c] = cell_hi[c].cwiseMax(v);
    }
    const double det = J.determinant();
    if (det == 0.0) throw InputError("PointLocator: mesh cell " + std::to_string(c) + " is degenerate");
    inverse_jacobian_[c] = J.inverse();
    lower_ = lower_.cwiseMin(cell_lo[c]);
    upper_ = upper_.cwiseMax(cell_hi[c]);
    mean_extent += cell_hi[c] - cell_lo[c];
  }
  mean_extent /= nc;
  const Eigen::Vector3d extent = upper_ - lower_;
  // Pad so that points on the bounding box (and within a relative tolerance) fall in a bucket.
  const double pad = 1e-9 * extent.maxCoeff();
  lower_.array() -= pad;
  upper_.array() += pad;
  // Bucket side = mean cell extent, capped so the grid has at most ~ 2 n_cells buckets.
  const double max_buckets = 2.0 * nc + 8.0;
  double scale = 1.0;
  for (;;) {
    double total = 1.0;
    for (int k = 0; k < 3; ++k) total *= std::ceil((upper_(k) - lower_(k)) / (scale * std::max(mean_extent(k), pad)));
    if (total <= max_buckets) break;
    scale *= 1.25;
  }
  for (int k = 0; k < 3; ++k) {
    n_buckets_[k] = std::max(1, static_cast<int>(std::ceil((upper_(k) - lower_(k)) / (scale * std::max(mean_extent(k), pad)))));
    bucket_size_(k) = (upper_(k) - lower_(k)) / n_buckets_[k];
  }
  auto range = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::array<int, 3>& first,
                   std::array<int, 3>& last) {
    for (int k = 0; k < 3; ++k) {
      first[k] = std::clamp(static_cast<int>(std::floor((lo(k) - pad - lower_(k)) / bucket_size_(k))), 0, n_buckets_[k] - 1);
      last[k] = std::clamp(static_cast<int>(std::floor((hi(k) + pad - lower_(k)) / bucket_size_(k))), 0, n_buckets_[k] - 1);
    }
  };
  const int n_total = n_buckets_[0] * n_buckets_[1] * n_buckets_[2];
  bucket_offsets_.assign(n_total + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int> fill;
    if (pass == 1) {
      for (int b = 0; b < n_total; ++b) bucket_offsets_[b + 1] += bucket_offsets_[b];
      bucket_cells_.resize(bucket_offsets_[n_total]);
      fill.assign(bucket_offsets_.begin(), bucket_offsets_.end() - 1);
    }
    for (int c = 0; c < nc; ++c) {
      std::array<int, 3> first, last;
      range(cell_lo[c], cell_hi[c], first, last);
      for (int k = first[2]; k <= last[2]; ++k)
        for (int j = first[1]; j <= last[1]; ++j)
          for (int i = first[0]; i <= last[0]; ++i) {
            const int b = bucket_index(i, j, k);
            if (pass == 0) ++bucket_offsets_[b + 1];
            else bucket_cells_[fill[b]++] = c;
          }
    }
  }
}

int PointLocator::region_at(const Eigen::Vector3d& x, double tol) const {
  const auto at = locate(x, tol);
  return at ? mesh_->cell_region[at->cell] : -1;
}

std::optional<Location> PointLocator::locate(const Eigen::Vector3d& x, double tol) const {
  std::array<int, 3> idx;
  for (int k = 0; k < 3; ++k) {
    if (!(x(k) >= lower_(k) && x(k) <= upper_(k))) return std::nullopt;  // also rejects NaN
    idx[k] = std::min(static_cast<int>((x(k) - lower_(k)) / bucket_size_(k)), n_buckets_[k] - 1);
  }
  const int b = bucket_index(idx[0], idx[1], idx[2]);
  for (int n = bucket_offsets_[b]; n < bucket_offsets_[b + 1]; ++n) {
    const int c = bucket_cells_[n];
    const Eigen::Vector3d xi = inverse_jacobian_[c] * (x - mesh_->vertices[mesh_->cells[c][0]]);
    const Eigen::Vector4d lambda(1.0 - xi.sum(), xi(0), xi(1), xi(2));
    if (lambda.minCoeff() >= -tol) return Location{c, lambda};
  }
  return std::nullopt;
}

double evaluate(const FESpace& space, const Eigen::VectorXd& u, const Location& loc) {
  const Eigen::Vector3d xi = loc.barycentric.tail<3>();
  const ShapeValues phi = tet_shape_values(space.degree(), xi);
  const auto dofs = space.cell_dofs(loc.cell);
  double s = 0.0;
  for (int i = 0; i < space.n_cell_dofs(); ++i) s += phi(i) * u(dofs[i]);
  return s;
}

std::optional<double> evaluate_at(const PointLocator& locator, const FESpace& space, const Eigen::VectorXd& u,
                                  const Eigen::Vector3d& x) {
  const auto loc = locator.locate(x);
  if (!loc) return std::nullopt;
  return evaluate(space, u, *loc);
}

Eigen::VectorXd sample_points(const PointLocator& locator, const FESpace& space, const Eigen::VectorXd& u,
                              const std::vector<Eigen::Vector3d>& points) {
  const long n = static_cast<long>(points.size());
  Eigen::VectorXd values(n);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    const auto v = evaluate_at(locator, space, u, points[i]);
    values(i) = v ? *v : std::numeric_limits<double>::quiet_NaN();
  }
  return values;
}

Eigen::MatrixXd sample_grid(const PointLocator& locator, const FESpace& space, const Eigen::VectorXd& u,
                            const Eigen::Vector3d& origin, const Eigen::Vector3d& axis_u,
                            const Eigen::Vector3d& axis_v, int n_u, int n_v) {
  if (n_u < 1 || n_v < 1)
    throw InputError("sample_grid: grid counts must be >= 1 (got " + std::to_string(n_u) + " x " +
                     std::to_string(n_v) + ")");
  Eigen::MatrixXd values(n_u, n_v);
  const double du = n_u > 1 ? 1.0 / (n_u - 1) : 0.0;
  const double dv = n_v > 1 ? 1.0 / (n_v - 1) : 0.0;
#pragma omp parallel for schedule(static)
  for (int j = 0; j < n_v; ++j)
    for (int i = 0; i < n_u; ++i) {
      const Eigen::Vector3d x = origin + (i * du) * axis_u + (j * dv) * axis_v;
      const auto v = evaluate_at(locator, space, u, x);
      values(i, j) = v ? *v : std::numeric_limits<double>::quiet_NaN();
    }
  return values;
}

}  // namespace aqueous::fem
