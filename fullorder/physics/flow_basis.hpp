#pragma once
// Affine flow basis.
//
// The Stokes problem of physics/stokes.hpp is linear in its forcing, and the
// temperature of eq. (3) does not depend on the flow, so with the hydrostatic
// part rho g in the modified pressure
//
//   u(Q, g, s) = (Q / Q0) u_Q + s * sum_i (g_i / g0) u_b,i
//   P(Q, g, s) = (Q / Q0) P_Q + s * sum_i (g_i / g0) P_b,i + p_out
//
//   u_Q    inflow Q0 on the inflow tags, no buoyancy, p_out = 0
//   u_b,i  buoyancy -rho beta0 (T - T_ref) g0 e_i (gravity g0 along +e_i), no inflow, p_out = 0
//   s      = beta dT / (beta0 dT0): the buoyancy scaling relative to the basis
//          (beta0 = FlowParams::expansion_1_K, dT0 the temperature field used)
//   p_out  only shifts P by a constant (a do-nothing outlet makes the constant
//          an exact solution of the homogeneous problem), so it is added last.
// The four fields come from one factorisation (StokesProblem); combining them
// costs a few vector operations. Navier-Stokes is not affine: its difference
// to the combination is the check of this superposition.
#include "aqueous/physics/stokes.hpp"

#include <Eigen/Core>

#include <array>

namespace aqueous::physics {

struct FlowBasis {
  double reference_inflow_m3_s = 0.0;   ///< Q0 of u_Q
  double reference_gravity_m_s2 = 1.0;  ///< g0 of u_b,i
  FlowSolution inflow;                  ///< u_Q, P_Q
  std::array<FlowSolution, 3> buoyancy; ///< u_b,x, u_b,y, u_b,z

  /// The flow for inflow Q, gravity vector g and buoyancy scale s (see file comment).
  /// @param[in] inflow_m3_s        Q >= 0
  /// @param[in] gravity_m_s2       any direction (upright -x, supine -z in the eye frame)
  /// @param[in] buoyancy_scale     beta dT / (beta0 dT0), 1 for the basis temperature field
  /// @param[in] outlet_pressure_Pa added to the pressure
  /// @return report.method "affine combination", solve_s 0
  FlowSolution combine(double inflow_m3_s, const Eigen::Vector3d& gravity_m_s2, double buoyancy_scale = 1.0,
                       double outlet_pressure_Pa = 0.0) const;
};

/// Solves the four basis problems with the factorisation of problem.
/// @param[in] problem                 assembled Stokes problem (hydrostatic_in_pressure must be true)
/// @param[in] reference_inflow_m3_s   Q0 > 0 (0 allowed if the problem has no inflow tags: u_Q = 0)
/// @param[in] temperature             field T of the buoyancy basis
/// @param[in] reference_gravity_m_s2  g0 > 0
/// @throws InputError if the hydrostatic part is kept in the momentum equation
///         (then u is not affine in g and s), g0 <= 0, or Q0 < 0
FlowBasis compute_flow_basis(const StokesProblem& problem, double reference_inflow_m3_s,
                             const TemperatureField& temperature, double reference_gravity_m_s2 = 1.0);

}  // namespace aqueous::physics
