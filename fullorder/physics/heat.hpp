#pragma once
// Steady heat conduction in the aqueous humour, eq. (3) of the paper:
//
//   -div(k grad T) = 0            in Omega = AC u PC u TM (u implant)
//   T = T_cornea                  on `cornea`
//   T = T_wall                    on `iris`, `lens`, `ciliary_inlet`, `tm_outlet`
//
// Weak form: find T in V_h (P1 or P2 Lagrange) with the Dirichlet values such
// that  int_Omega k grad T . grad v dx = 0  for all v in V_h vanishing on the
// walls. Symmetric elimination of the wall dofs keeps the matrix SPD; solved
// with a sparse Cholesky (CHOLMOD). Heat advection is neglected, as in the
// paper (so T is independent of the flow); docs/model.md A8-A9 state the
// boundary values and the treatment of the edge where cornea meets outlet.
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <Eigen/Core>

namespace aqueous::physics {

struct HeatSolution {
  Eigen::VectorXd temperature_K;   ///< nodal values on the FE space's dofs [K]
  double ac_mean_temperature_K = 0;  ///< volume average over `anterior_chamber` [K]
  double min_temperature_K = 0;    ///< min over the dofs [K]
  double max_temperature_K = 0;    ///< max over the dofs [K]
  int n_dofs = 0;
  int n_wall_dofs = 0;
};

/// Solves eq. (3) on the anterior-segment mesh of `space`.
/// @param[in] space    P1 or P2 space on a mesh with the wall groups above
/// @param[in] thermal  wall temperatures [K] and conductivity [W/m/K]
/// @throws InputError if a wall group is missing from the mesh
/// @throws SolverError if the factorisation fails
HeatSolution solve_heat(const fem::FESpace& space, const scenario::ThermalParams& thermal);

}  // namespace aqueous::physics
