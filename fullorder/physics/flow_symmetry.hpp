#pragma once
// How axisymmetric a velocity field is about the optical axis (the z axis,
// x = y = 0; docs/geometry.md §1). In the supine posture gravity is along -z,
// the geometry (without implant) is a body of revolution, and the flow should
// be the toroidal ring vortex of paper §3.2: axisymmetric up to mesh error.
//
// Samples. Rings k = 1..K of constant (r_k, z_k), each sampled at N equally
// spaced angles theta_j = 2 pi j / N (through fem::PointLocator), where the
// velocity is resolved in the local cylindrical frame, U_kj = (u_r, u_theta, u_z).
// Ring mean U_k = (1/N) sum_j U_kj is the axisymmetric part on that ring.
//
// Measures (all dimensionless, 0 for an exactly axisymmetric field):
//   rel_deviation        delta = sqrt( sum_k r_k sum_j |U_kj - U_k|^2 / sum_k r_k sum_j |U_kj|^2 )
//                        the L2 norm of the non-axisymmetric part of u relative to
//                        the L2 norm of u; the weight r_k is the volume element
//                        r dr dtheta dz of a regular (r, z) grid of rings. In [0, 1].
//                        (flow_summary.json: axisymmetry_rel_deviation.)
//   speed_rel_deviation  the same with |u| instead of the vector U.
//   max_ring_speed_deviation
//                        max_k std_j |u_kj| / mean_j |u_kj| (population std) over
//                        the rings whose mean speed is at least speed_floor times
//                        the largest ring mean (near stagnation rings the ratio
//                        is ill-defined).
// Example: u = e_z (1 + a x) on a single ring of radius r gives
//   delta = (a r / sqrt 2) / sqrt(1 + a^2 r^2 / 2), max ring deviation = a r / sqrt 2 (a r < 1).
//
// The mesh itself is only axisymmetric up to its facets and element layout, so
// a discrete supine solution has delta of the order of the discretisation error.
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/fem/point_locator.hpp"

#include <Eigen/Core>

#include <vector>

namespace aqueous::physics {

struct AxisymmetryOptions {
  int n_angles = 36;            ///< N >= 3 samples per ring
  int n_r = 24;                 ///< ring grid: radii (i + 1/2) r_max / n_r, i < n_r
  int n_z = 16;                 ///< ring grid: heights z_min + (j + 1/2) (z_max - z_min) / n_z, j < n_z
  std::vector<int> region_tags; ///< a ring is used only if all its samples lie in cells of these regions (empty = any cell)
  double speed_floor = 0.1;     ///< rings entering max_ring_speed_deviation: mean speed >= floor * largest ring mean
};

struct AxisymmetryMeasure {
  double rel_deviation = 0.0;             ///< delta (vector, L2), see the file comment
  double speed_rel_deviation = 0.0;       ///< delta of |u|
  double max_ring_speed_deviation = 0.0;  ///< max over rings of std/mean of |u|
  int n_rings = 0;                        ///< rings used
  int n_angles = 0;                       ///< samples per ring
};

/// Axisymmetry measures on given rings.
/// @param[in] locator       point locator over velocity_space.mesh()
/// @param[in] velocity_space scalar Lagrange space of each component
/// @param[in] velocity_m_s  u_x | u_y | u_z blocks, size 3 * velocity_space.n_dofs()
/// @param[in] rings_rz_m    (r, z) of each ring [m], r > 0
/// @param[in] options       n_angles, region_tags and speed_floor are used (n_r, n_z are not)
/// Rings with a sample outside the mesh or outside the regions are skipped.
/// @throws InputError for a size mismatch, n_angles < 3, a ring with r <= 0, or no usable ring
AxisymmetryMeasure measure_axisymmetry(const fem::PointLocator& locator, const fem::FESpace& velocity_space,
                                       const Eigen::VectorXd& velocity_m_s, const std::vector<Eigen::Vector2d>& rings_rz_m,
                                       const AxisymmetryOptions& options = {});

/// Axisymmetry measures on the regular n_r x n_z grid of rings spanning the
/// (r, z) bounding box of the cells of options.region_tags (all cells if empty);
/// rings not entirely inside those regions are skipped.
/// @throws InputError as above (and for n_r, n_z < 1 or no selected cell)
AxisymmetryMeasure measure_axisymmetry(const fem::PointLocator& locator, const fem::FESpace& velocity_space,
                                       const Eigen::VectorXd& velocity_m_s, const AxisymmetryOptions& options = {});

}  // namespace aqueous::physics
