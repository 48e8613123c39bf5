#pragma once
// Scalar measures of a velocity field used in the flow summaries and the
// mesh-independence study (paper §3.1: "average aqueous humour velocity
// magnitude within the anterior chamber", Table 2).
//
//   mean speed   |u|_R = (1/|R|) int_R |u_h| dx     (quadrature of degree 6 per cell;
//                                                    |u_h| is not polynomial, so this is
//                                                    a converged quadrature, not exact)
//   max speed    max over the P2 nodes of |u_h(x_i)|
#include "aqueous/fem/fe_space.hpp"

#include <Eigen/Core>

#include <vector>

namespace aqueous::physics {

/// Volume-averaged speed over the cells of region_tags (all if empty) [m/s].
/// @param[in] velocity_m_s  u_x | u_y | u_z blocks on velocity_space
double mean_speed(const fem::FESpace& velocity_space, const Eigen::VectorXd& velocity_m_s,
                  const std::vector<int>& region_tags = {});

/// Largest nodal speed over the dofs of the cells of region_tags (all if empty) [m/s].
double max_nodal_speed(const fem::FESpace& velocity_space, const Eigen::VectorXd& velocity_m_s,
                       const std::vector<int>& region_tags = {});

/// Point-major copy (x0, y0, z0, x1, ...) of a block-stored vector field, for output.
std::vector<double> interleave_components(const Eigen::VectorXd& blocks, int n_points);

}  // namespace aqueous::physics
