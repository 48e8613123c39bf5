#pragma once
// Locating points in a tetrahedral mesh and evaluating FE fields there.
//
// Spatial index: a uniform grid of buckets over the mesh bounding box; each
// bucket lists the cells whose bounding box overlaps it (bucket side ~ the
// mean cell bounding-box size, so a query tests a handful of cells). A point is
// in cell c when all four barycentric coordinates are >= -tol.
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/mesh/mesh.hpp"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <vector>

namespace aqueous::fem {

/// A point's cell and its barycentric coordinates (lambda_0..lambda_3, sum 1).
struct Location {
  int cell = -1;
  Eigen::Vector4d barycentric = Eigen::Vector4d::Zero();
};

class PointLocator {
public:
  /// Builds the bucket grid.
  /// @param[in] mesh  must outlive the locator
  /// @throws InputError if the mesh has no cells or a degenerate cell
  explicit PointLocator(const mesh::Mesh& mesh);
  explicit PointLocator(mesh::Mesh&&) = delete;  ///< the mesh must outlive the locator

  /// Cell containing x and its barycentric coordinates (all >= -tol), or
  /// nullopt when no cell contains x (outside the mesh). On a shared face or
  /// edge any of the touching cells may be returned.
  /// @param[in] x    point [m]
  /// @param[in] tol  tolerance on barycentric coordinates [-]
  std::optional<Location> locate(const Eigen::Vector3d& x, double tol = 1e-12) const;
  /// Region tag (mesh::Mesh::cell_region) of the cell containing x, or -1 outside the mesh.
  int region_at(const Eigen::Vector3d& x, double tol = 1e-9) const;

  const mesh::Mesh& mesh() const { return *mesh_; }
  /// Buckets per axis of the index.
  const std::array<int, 3>& grid_size() const { return n_buckets_; }

private:
  int bucket_index(int i, int j, int k) const { return i + n_buckets_[0] * (j + n_buckets_[1] * k); }

  const mesh::Mesh* mesh_;
  Eigen::Vector3d lower_, upper_;      ///< bounding box of the vertices [m]
  Eigen::Vector3d bucket_size_;        ///< [m]
  std::array<int, 3> n_buckets_{};
  std::vector<int> bucket_offsets_;    ///< CSR offsets, n_buckets + 1
  std::vector<int> bucket_cells_;      ///< CSR cell lists
  std::vector<Eigen::Matrix3d> inverse_jacobian_;  ///< per cell, xi = J^-1 (x - x0)
};

/// Value of the field u (coefficients of space) at a location.
/// @pre loc comes from a locator over space.mesh()
double evaluate(const FESpace& space, const Eigen::VectorXd& u, const Location& loc);

/// Value of u at point x [m], or nullopt when x is outside the mesh.
std::optional<double> evaluate_at(const PointLocator& locator, const FESpace& space, const Eigen::VectorXd& u,
                                  const Eigen::Vector3d& x);

/// Values of u at points (NaN outside the mesh).
Eigen::VectorXd sample_points(const PointLocator& locator, const FESpace& space, const Eigen::VectorXd& u,
                              const std::vector<Eigen::Vector3d>& points);

/// Values of u on a regular grid in a plane: entry (i, j) is u at
///   origin + i / (n_u - 1) * axis_u + j / (n_v - 1) * axis_v
/// (the axes span the whole grid; a count of 1 puts the single row at origin),
/// NaN where the point is outside the mesh. Used for mid-plane contour plots.
/// @param[in] origin, axis_u, axis_v  [m]
/// @param[in] n_u, n_v                points per direction, >= 1
/// @return n_u x n_v matrix
Eigen::MatrixXd sample_grid(const PointLocator& locator, const FESpace& space, const Eigen::VectorXd& u,
                            const Eigen::Vector3d& origin, const Eigen::Vector3d& axis_u,
                            const Eigen::Vector3d& axis_v, int n_u, int n_v);

}  // namespace aqueous::fem
