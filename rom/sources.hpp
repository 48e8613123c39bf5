#pragma once
// Reduced sources without full-order work online.
//
// Injection: c0 = dose g / (1^T M g), g_i = exp(-|x_i - x0|^2 / R^2) the nodal
// interpolant of the bolus (physics::injection_bolus). Its reduced initial
// condition a0 = Phi^T M c0 = dose (M Phi)^T g / ((M 1)^T g) and its norm
// c0^T M c0 need g only where it is not negligible: g < e^-36 ~ 2e-16 beyond
// 6 R, so a bucket grid of the vertices finds the few within 6 R, and the
// stored rows of M Phi, M 1 and M over them give a0 and ||c0||_M to round-off
// (tests/rom: equals the global computation to 1e-12).
//
// Online, the sums over those vertices with the r-vectors of M Phi and of the
// adjoints are most of an injection query, and the ball of 6 R holds 3-5 times
// the vertices of the ball of 4 R, where g is still e^-16 ~ 1e-7. So a projector
// can be given a smaller core (core_radii): c0 is then the Gaussian on the core,
// scaled to the dose, and what that leaves out is measured on the vertices out to
// 6 R from their positions and lumped masses alone, without the r-vectors: the
// mass fraction of the tail, and d = c0_full - c0_core bounded in the M-norm by
//   ||d||_M <= s_full ||g_tail||_{M_L} + (s_core - s_full) ||g_core||_M,
// with s = dose / (M 1)^T g over all or core vertices and M <= M_L (lumped; true
// for P1 elements). The reduced model adds ||d||_M to the error of c0 and of
// what is computed from it (route_evaluator.cpp).
// itself is located in the tetrahedra (bucket grid of cells): outside the mesh,
// or a bolus no vertex resolves (max g < 1e-3), is refused as by the full order.
//
// Implant: the rod's smoothed indicator makes s(angle) non-affine in the angle.
// Offline, s_g = s(angle_g) on a grid; online, piecewise-cubic Lagrange
// interpolation in the angle of the *vectors*, s_I(angle) = sum_g l_g(angle) s_g
// (4-point stencil), so the reduced load b = sum l_g Phi^T s_g and every
// estimator quantity of s_I are exact linear/quadratic combinations of stored
// grid data; what interpolation misses, ||s - s_I||, is measured offline at the
// interval midpoints and added to the estimate (error_estimator.hpp).
#include "aqueous/rom/full_order_data.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace aqueous::rom {

/// Weights of an interpolation stencil: f(x) ~ sum_m weight[m] f(grid[index[m]]), m < n.
struct InterpolationStencil {
  int n = 0;
  std::array<int, 4> index{};
  std::array<double, 4> weight{};
};

/// Piecewise-cubic Lagrange stencil on a strictly increasing grid (the 4 nodes around
/// the interval of x; fewer nodes: the highest degree they allow).
/// @throws InputError naming `key` if x lies outside [grid.front(), grid.back()]
InterpolationStencil cubic_stencil(const std::vector<double>& grid, double x, const char* key = "location");

/// Local reduced initial condition of the injection (see file comment).
class InjectionProjector {
public:
  /// Radii of R within which g is not negligible (g < e^-36 beyond).
  static constexpr double kSupportRadii = 6.0;
  /// @param[in] mesh, mass, basis  the model's mesh (P1: vertices = dofs), M and Phi (copied)
  /// @param[in] core_radii  c0 on the vertices within core_radii * R (<= kSupportRadii; see file comment)
  InjectionProjector(const MeshData& mesh, const SparseMatrix& mass, const Eigen::MatrixXd& basis, double radius_m,
                     double core_radii = kSupportRadii);

  struct Result {
    Eigen::VectorXd reduced;     ///< a0 = Phi^T M c0
    double norm_squared = 0.0;   ///< c0^T M c0
    int n_local = 0;             ///< vertices used
    int cell = -1;               ///< cell containing x0
    int region = 0;              ///< its region tag
    std::vector<int> dofs;       ///< the local vertices (increasing)
    Eigen::VectorXd values;      ///< c0 at them (zero elsewhere)
    double tail_mass_fraction = 0.0;  ///< of the full bolus, on the support outside the core
    double tail_norm = 0.0;           ///< bound of ||c0_full - c0||_M (file comment); 0 without a core
    double projection_error = 0.0;    ///< bound of ||c0_full - Phi a0||_M (Phi M-orthonormal)
    int n_reduced = 0;                ///< vertices of a0's sum
    /// The bolus on each smaller core project() was asked for: its vertices (increasing), the
    /// Gaussian there scaled to the dose, and the bound of its M-distance to the full bolus.
    struct InnerCore {
      double radii = 0.0;
      std::vector<int> dofs;
      Eigen::VectorXd values;
      double tail_norm = 0.0;
    };
    std::vector<InnerCore> inner;
  };
  /// @param[in] reduce  false: skip a0 = Phi^T M c0 (the r x support sum; Result::reduced empty)
  /// @param[in] reduce_core_radii  > 0 and below the core: a0 of the bolus on this smaller core (a
  ///   caller that needs a0 for the estimate only, where its distance to the full bolus, in
  ///   projection_error, is far below the projection error itself)
  /// @param[in] inner_radii  smaller cores (each >= 1 and below the core) on which the bolus is
  ///   also wanted (Result::inner), for sums whose results tolerate its distance to the full bolus
  /// @throws InputError naming the location if x0 is outside the mesh or the bolus is unresolved
  Result project(const Eigen::Vector3d& x0_m, double dose, bool reduce = true, double reduce_core_radii = 0.0,
                 const std::vector<double>& inner_radii = {}) const;
  /// Cell containing x (-1 if none), tolerance relative to the cell size.
  int locate(const Eigen::Vector3d& x_m, double tolerance = 1e-9) const;
  double radius_m() const { return radius_; }

private:
  /// The vertices within distance of x, in bucket order.
  std::vector<int> vertices_near(const Eigen::Vector3d& x, double distance) const;

  MeshData mesh_;
  double radius_, core_;
  Eigen::MatrixXd mass_basis_t_;   ///< (M Phi)^T, r x n: column i = row i of M Phi
  Eigen::VectorXd lumped_;         ///< M 1
  std::vector<std::uint32_t> vertex_regions_;  ///< bit t set: the vertex touches a cell of region t
  /// per cell the affine map to its barycentric coordinates, xi = B x + b (3 x 4: [B | b]);
  /// a query locates ~15 points (the bolus' wall check), each against the cells of a bucket
  std::vector<Eigen::Matrix<double, 3, 4>> barycentric_maps_;
  SparseMatrix mass_;
  // bucket grids
  Eigen::Vector3d lower_;
  double vertex_bucket_ = 0.0, cell_bucket_ = 0.0;
  std::array<int, 3> vertex_dims_{}, cell_dims_{};
  std::vector<std::vector<int>> cell_buckets_;
  /// vertices sorted by bucket (x fastest): bucket b holds vertex_ids_[vertex_start_[b] ..
  /// vertex_start_[b + 1]), so a row of buckets along x is one contiguous range
  std::vector<int> vertex_start_, vertex_ids_;
  std::vector<Eigen::Vector3d> bucket_vertices_;  ///< their positions, in that order
};

}  // namespace aqueous::rom
