#pragma once
// Navier-Stokes, eq. (1) with its convection term, by a fixed-point iteration
// on the factorised Stokes operator: the check of the Stokes superposition on
// meshes where the Oseen LU of StokesProblem::solve_navier_stokes does not fit
// (UMFPACK: ~3.5 GB and 30 s per factorisation on the `coarse` eye at 2.2e5
// unknowns, growing faster than linearly).
//
//   Stokes(u_(k+1), P_(k+1)) = f - N(x_k),   N(u)_i = rho ((u.grad) u, phi_i)   (term (4) of stokes.hpp)
//   x_(k+1) = Anderson(x_k, u_(k+1))                                            (la/anderson.hpp)
//
// Each step is one solve with the Stokes factorisation (Schur CG), the
// convection entering as an assembled load (FlowForcing::load_N; its Dirichlet
// rows are ignored, the boundary values are those of the forcing). The fixed
// point is the discrete Navier-Stokes solution of the Picard-Oseen iteration
// (same discretisation, same quadrature degree 5). The plain iteration
// contracts like ||S^-1 N'|| ~ Re-ish, small at Re ~ 0.5-3; Anderson mixing
// (depth 3) removes most of the remaining iterations.
// Stops when ||u_(k+1) - u_k|| / ||u_(k+1)|| <= tol.
#include "aqueous/physics/stokes.hpp"

#include <Eigen/Core>

namespace aqueous::physics {

struct FixedPointNavierStokesOptions {
  double relative_tolerance = 1e-8;  ///< on the relative velocity change
  int max_iterations = 40;
  int anderson_depth = 3;            ///< 0: plain fixed point
};

/// The convection load N(u)_i = rho ((u.grad) u, phi_i) (blocks x | y | z).
/// @param[in] velocity_space  P2 space of each velocity component
/// @param[in] velocity_m_s    size 3 n2
Eigen::VectorXd convection_load(const fem::FESpace& velocity_space, const Eigen::VectorXd& velocity_m_s,
                                double density_kg_m3);

/// Navier-Stokes by the fixed point above, from the Stokes solution of forcing.
/// @param[in] start  the Stokes solution of forcing if known (saves one solve), else nullptr
/// @return solution.report.method "Navier-Stokes fixed point on the Stokes factorisation (Anderson m)",
///         history the relative change per step
/// @throws SolverError naming the last change if it does not converge
NavierStokesSolution solve_navier_stokes_fixed_point(const StokesProblem& problem, const FlowForcing& forcing,
                                                     const FlowSolution* start = nullptr,
                                                     const FixedPointNavierStokesOptions& options = {});

}  // namespace aqueous::physics
