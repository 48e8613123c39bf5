#pragma once
// Checks of the eye's steady flow beyond the Stokes solve (see flow_checks.cpp):
// the fluxes and speeds every flow summary reports, heat advection (the flow coupled
// with rho c_p u.grad T by Picard, physics/heat_advection.hpp), and the calibration of
// the TM permeability to a measured IOP with the outlet at the episcleral venous pressure.
#include "aqueous/common/progress.hpp"
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/physics/heat.hpp"
#include "aqueous/physics/heat_advection.hpp"
#include "aqueous/physics/stokes.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <nlohmann/json.hpp>

namespace aqueous::eye {

inline constexpr double kPaPerMmHg = 133.322387415;
inline constexpr double kUlMinPerM3s = 60.0e9;  // 1 m^3/s = 6e10 uL/min

/// Fluxes through the eye's boundaries and interfaces, speeds, inlet pressure of a flow.
struct FlowChecks {
  double inflow_m3_s = 0, outflow_m3_s = 0, pupil_m3_s = 0, tm_interface_m3_s = 0, tm_net_m3_s = 0;
  double ac_mean_speed_m_s = 0, max_speed_m_s = 0, inlet_pressure_Pa = 0;
};
FlowChecks measure_flow(const physics::StokesProblem& problem, const fem::FESpace& P, const physics::FlowSolution& f);

/// The flow coupled with advected heat, started from the eq. (3) flow, and its effect.
struct HeatAdvectionCheck {
  physics::CoupledHeatFlowSolution coupled;
  nlohmann::json summary;  ///< flow_summary.json "heat_advection"
};
HeatAdvectionCheck heat_advection_check(const scenario::Scenario& sc, const physics::StokesProblem& problem,
                                        const fem::FESpace& P, const physics::FlowForcing& forcing,
                                        const physics::FlowSolution& stokes, const FlowChecks& base,
                                        const physics::HeatSolution& conduction, const Log& log);

/// K_TM for which the inlet pressure is the IOP with the outlet at the EVP (secant in 1/K).
/// Returns flow_summary.json "tm_calibration".
/// @throws InputError if the EVP is not below the IOP; SolverError if the secant fails
nlohmann::json calibrate_tm(const scenario::Scenario& sc, const fem::FESpace& V, const fem::FESpace& P,
                            physics::FlowParams params, const physics::FlowBoundaries& bc,
                            const physics::FlowSolverOptions& solver, physics::FlowForcing forcing,
                            const physics::FlowSolution& base_flow, const FlowChecks& base, const Log& log);

}  // namespace aqueous::eye
