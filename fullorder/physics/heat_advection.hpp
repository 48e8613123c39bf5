#pragma once
// Steady heat with advection by the aqueous flow: the full-order fidelity
// check of eq. (3), which neglects the convection of heat.
//
//   rho c_p u . grad T - div(k grad T) = 0    in Omega
//   T = T_i                                   on the wall groups (eq. 3's walls:
//                                             T_cornea on `cornea`, T_wall on iris,
//                                             lens, ciliary_inlet, tm_outlet)
//
// Weak form (P2 Galerkin, no stabilisation): find T_h in V_h with the
// Dirichlet values such that for all v in V_h vanishing on the walls
//     (k grad T, grad v)                      (1) conduction (eq. 3)
//   + (rho c_p u_h . grad T, v)               (2) advection, u_h the Taylor-Hood velocity
//   = 0.
// Quadrature degree 5 (u_h in P2 x grad P2 x P2: exact).
// Galerkin without SUPG is adequate when the cell Peclet number
//   Pe_h = max|u_h| h / (2 alpha),   alpha = k / (rho c_p),  h = longest edge,
// is below ~1 (for P2 the effective size is h/2, so this is conservative).
// It is measured and reported (AdvectedHeatSolution::max_cell_peclet), and so
// is the violation of the maximum principle (overshoot above/below the wall
// temperatures), the practical symptom of an under-resolved advection.
// The Dirichlet walls are the same as eq. (3) (docs/model.md A8), including the
// outlet: the flow leaves through tm_outlet at the wall temperature; with
// |u| ~ 2 um/s in the TM the local Peclet number there is ~0.01 (no layer).
// u_h is only weakly divergence-free, so (2) is not exactly skew-symmetric;
// the error is of the order of the Taylor-Hood mass error.
//
// Solver. K + C(u) is non-symmetric. The eliminated conduction matrix K (SPD)
// is factorised once (CHOLMOD) and used as the right preconditioner of
// restarted GMRES (la/gmres.hpp): K^-1 (K + C) = I + K^-1 C is the identity
// plus a compact operator of size ~ Pe, so the iteration count depends on the
// Peclet number, not on the mesh.
//
// Coupling (solve_flow_with_heat_advection): Picard iteration
//   T_0 = eq. (3),  u_0 = Stokes(T_0);  T_k = heat(u_(k-1)),  u_k = Stokes(T_k)
// until ||u_k - u_(k-1)|| / ||u_k|| <= tol (Euclidean over the velocity dofs),
// with Anderson mixing of the temperature iterates (Walker & Ni, SIAM J. Numer.
// Anal. 49:1715, 2011; depth 3 by default): the plain iteration contracts by
// ~0.4 per step on the eye (tiny: 14 iterations to 1e-6), Anderson(3) needs 7 on
// tiny, coarse and normal alike.
// The Stokes operator does not depend on T (Boussinesq: T is only in the body
// force), so the factorised StokesProblem serves every iteration; only the
// right-hand side changes. The coupled flow is not affine in (Q, g, beta dT):
// the default model stays eq. (3) (docs/model.md A14).
//
// Not implemented: SUPG / streamline diffusion, viscous dissipation, Robin
// (convective) wall conditions, Newton coupling.
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/la/gmres.hpp"
#include "aqueous/physics/stokes.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <vector>

namespace aqueous::la {
class SpdSolver;
}

namespace aqueous::physics {

/// One Dirichlet wall group: T = temperature_K on the faces with these tags.
struct HeatWall {
  std::vector<int> face_tags;
  double temperature_K = 0.0;
};

/// Material constants and walls of the advected heat problem (SI).
struct AdvectedHeatParams {
  double conductivity_W_m_K = 0.0;    ///< k > 0
  double density_kg_m3 = 0.0;         ///< rho > 0
  double heat_capacity_J_kg_K = 0.0;  ///< c_p > 0
  std::vector<HeatWall> walls;        ///< later entries win at dofs shared with earlier ones
  /// Thermal diffusivity alpha = k / (rho c_p) [m^2/s].
  double diffusivity_m2_s() const { return conductivity_W_m_K / (density_kg_m3 * heat_capacity_J_kg_K); }
};

/// The walls of eq. (3) on the anterior-segment mesh (physics/heat.hpp): the
/// other walls first, the cornea last (so it wins on the cornea/outlet edge, A8).
/// @throws InputError if a wall group is missing from the mesh
AdvectedHeatParams eye_heat_params(const mesh::Mesh& mesh, const scenario::ThermalParams& thermal,
                                   double density_kg_m3);

struct AdvectedHeatSolution {
  Eigen::VectorXd temperature_K;     ///< nodal values on the heat space [K]
  int gmres_iterations = 0;
  double relative_residual = 0.0;    ///< ||b - (K + C) theta|| / ||b_free||, theta = T - min T_wall, b_free = lifted load on the free rows
  double max_cell_peclet = 0.0;      ///< max over cells of max nodal |u_h| * longest edge / (2 alpha)
  double overshoot_K = 0.0;          ///< max(0, max T - max T_wall, min T_wall - min T) [K]
};

class AdvectedHeatProblem {
public:
  /// Assembles and factorises the conduction matrix (the preconditioner).
  /// @param[in] space  P1 or P2 space; must outlive this object
  /// @throws InputError for non-positive k, rho, c_p, no walls, or a wall tag without faces
  /// @throws SolverError if the factorisation fails
  AdvectedHeatProblem(const fem::FESpace& space, AdvectedHeatParams params, la::GmresOptions gmres = {});
  ~AdvectedHeatProblem();
  AdvectedHeatProblem(AdvectedHeatProblem&&) noexcept;
  AdvectedHeatProblem& operator=(AdvectedHeatProblem&&) noexcept;

  /// Pure conduction (u = 0): eq. (3) with the same walls.
  Eigen::VectorXd solve_conduction() const;

  /// Heat advected by the velocity u_h (blocks u_x | u_y | u_z of velocity_space).
  /// @param[in] velocity_space  scalar Lagrange space on the same mesh
  /// @param[in] velocity_m_s    size 3 * velocity_space.n_dofs()
  /// @param[in] initial_guess   GMRES start (empty: the conduction solution)
  /// @throws InputError for another mesh or a size mismatch
  /// @throws SolverError naming the residual if GMRES does not converge
  AdvectedHeatSolution solve(const fem::FESpace& velocity_space, const Eigen::VectorXd& velocity_m_s,
                             const Eigen::VectorXd& initial_guess = {}) const;

  const fem::FESpace& space() const { return *space_; }
  const AdvectedHeatParams& params() const { return params_; }

private:
  Eigen::SparseMatrix<double> advection_matrix(const fem::FESpace& velocity_space,
                                               const Eigen::VectorXd& velocity_m_s) const;

  const fem::FESpace* space_;
  AdvectedHeatParams params_;
  la::GmresOptions gmres_;
  std::vector<int> fixed_dofs_;
  Eigen::VectorXd dirichlet_values_;    ///< full length, wall values at fixed dofs
  Eigen::SparseMatrix<double> K_;       ///< conduction matrix before elimination
  Eigen::VectorXd conduction_rhs_;      ///< eliminated right-hand side of eq. (3)
  std::unique_ptr<la::SpdSolver> conduction_solver_;  ///< eliminated K
  double wall_min_K_ = 0.0, wall_max_K_ = 0.0;
};

struct CoupledHeatFlowOptions {
  double relative_tolerance = 1e-6;  ///< on ||u_k - u_(k-1)|| / ||u_k||
  int max_iterations = 50;
  int anderson_depth = 3;            ///< Anderson mixing of the last m temperature iterates (0: plain Picard)
};

struct CoupledHeatFlowSolution {
  FlowSolution flow;                  ///< velocity and pressure with the advected temperature
  AdvectedHeatSolution heat;          ///< the last heat solve, heat(u_(k-1)) (equal to the T driving flow within the tolerance)
  std::vector<double> history;        ///< relative velocity change per Picard iteration
  int gmres_iterations_total = 0;
  double solve_s = 0.0;               ///< wall time of the coupled iteration [s]
};

/// Picard coupling of the flow and the advected heat (see the file comment).
/// @param[in] flow     factorised Stokes problem on the mesh of heat.space()
/// @param[in] heat     advected heat problem
/// @param[in] forcing  inflow, gravity, outlet pressure; its temperature is replaced
///                     by the iterate (the start T_0 is the conduction solution)
/// @param[in] start    the Stokes flow of T_0 if already known (saves one solve), else nullptr
/// @throws SolverError naming the last change if the tolerance is not met in max_iterations
CoupledHeatFlowSolution solve_flow_with_heat_advection(const StokesProblem& flow, const AdvectedHeatProblem& heat,
                                                       FlowForcing forcing, const FlowSolution* start = nullptr,
                                                       const CoupledHeatFlowOptions& options = {});

}  // namespace aqueous::physics
