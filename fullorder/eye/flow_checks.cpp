// Flow checks (see flow_checks.hpp).
#include "aqueous/eye/flow_checks.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/norms.hpp"
#include "aqueous/physics/flow_flux.hpp"
#include "aqueous/physics/flow_metrics.hpp"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace aqueous::eye {

FlowChecks measure_flow(const physics::StokesProblem& problem, const fem::FESpace& P, const physics::FlowSolution& f) {
  const auto& V = problem.velocity_space();
  const auto& mesh = V.mesh();
  const auto& adj = problem.adjacency();
  const int ac = mesh.region_tag("anterior_chamber"), pc = mesh.region_tag("posterior_chamber");
  const int tm = mesh.region_tag("trabecular_meshwork");
  FlowChecks c;
  c.inflow_m3_s = -physics::face_flux(V, f.velocity_m_s, adj, mesh.boundary_tag("ciliary_inlet"));
  c.outflow_m3_s = physics::face_flux(V, f.velocity_m_s, adj, mesh.boundary_tag("tm_outlet"));
  c.pupil_m3_s = physics::face_flux(V, f.velocity_m_s, adj, mesh.boundary_tag("pupil_interface"), pc);
  c.tm_interface_m3_s = physics::face_flux(V, f.velocity_m_s, adj, mesh.boundary_tag("tm_interface"), ac);
  c.tm_net_m3_s = physics::net_outflow(V, f.velocity_m_s, {tm});
  c.ac_mean_speed_m_s = physics::mean_speed(V, f.velocity_m_s, {ac});
  c.max_speed_m_s = physics::max_nodal_speed(V, f.velocity_m_s);
  const int inlet = mesh.boundary_tag("ciliary_inlet");
  c.inlet_pressure_Pa = fem::integrate_boundary(P, f.pressure_Pa, inlet) / fem::area(mesh, inlet);
  return c;
}

// --heat-advection: the flow coupled with advected heat (physics/heat_advection.hpp),
// started from the eq. (3) flow, and its effect on the AC velocity.


HeatAdvectionCheck heat_advection_check(const scenario::Scenario& sc, const physics::StokesProblem& problem,
                                        const fem::FESpace& P, const physics::FlowForcing& forcing,
                                        const physics::FlowSolution& stokes, const FlowChecks& base,
                                        const physics::HeatSolution& conduction, const Log& log) {
  const auto& V = problem.velocity_space();
  const auto& mesh = V.mesh();
  const physics::AdvectedHeatProblem heat(V, physics::eye_heat_params(mesh, sc.thermal, sc.fluid.density_kg_m3));
  const double alpha = heat.params().diffusivity_m2_s();
  const double L = sc.geometry.chamber_height_m;
  log("heat advection: Picard coupling of eq. (1)-(2) with rho c_p u.grad T (alpha = " + std::to_string(alpha) +
      " m^2/s)");
  HeatAdvectionCheck out;
  out.coupled = physics::solve_flow_with_heat_advection(problem, heat, forcing, &stokes);
  const auto& c = out.coupled;
  const FlowChecks ck = measure_flow(problem, P, c.flow);
  const int ac = mesh.region_tag("anterior_chamber");
  const Eigen::VectorXd dT = c.heat.temperature_K - conduction.temperature_K;
  const double ac_T = fem::integrate(V, c.heat.temperature_K, ac) / fem::volume(mesh, ac);
  out.summary = {
      {"peclet_ac_mean", base.ac_mean_speed_m_s * L / alpha},
      {"peclet_max", base.max_speed_m_s * L / alpha},
      {"peclet_definition", "|u| * L / alpha, alpha = k / (rho c_p), L = chamber height; |u| = AC mean or max (eq. 3 flow)"},
      {"max_cell_peclet", c.heat.max_cell_peclet},
      {"temperature_overshoot_K", c.heat.overshoot_K},
      {"picard_iterations", c.history.size()},
      {"picard_history", c.history},
      {"gmres_iterations_total", c.gmres_iterations_total},
      {"ac_mean_velocity_um_s", ck.ac_mean_speed_m_s * 1e6},
      {"max_velocity_um_s", ck.max_speed_m_s * 1e6},
      {"ac_mean_velocity_rel_change", ck.ac_mean_speed_m_s / base.ac_mean_speed_m_s - 1.0},
      {"max_velocity_rel_change", ck.max_speed_m_s / base.max_speed_m_s - 1.0},
      {"relative_velocity_difference", (c.flow.velocity_m_s - stokes.velocity_m_s).norm() / stokes.velocity_m_s.norm()},
      {"ac_mean_temperature_C", ac_T - 273.15},
      {"ac_mean_temperature_change_K", ac_T - conduction.ac_mean_temperature_K},
      {"max_temperature_change_K", dT.cwiseAbs().maxCoeff()},
      {"solve_s", c.solve_s}};
  return out;
}

// --calibrate-tm: the TM permeability for which the inlet pressure is the IOP
// with the outlet at the episcleral venous pressure. In the Darcy-dominated TM
// dp(K) = a / K + b (b: the small viscous drop in the chambers): a first step
// K1 = K0 dp0 / dp_target, then secant steps in 1/K, each a new factorisation
// and one solve, until |dp - dp_target| <= 1e-4 dp_target.
nlohmann::json calibrate_tm(const scenario::Scenario& sc, const fem::FESpace& V, const fem::FESpace& P,
                            physics::FlowParams params, const physics::FlowBoundaries& bc,
                            const physics::FlowSolverOptions& solver, physics::FlowForcing forcing,
                            const physics::FlowSolution& base_flow, const FlowChecks& base, const Log& log) {
  const double iop = sc.fluid.iop_Pa, evp = sc.fluid.episcleral_venous_pressure_Pa;
  if (!(evp < iop))
    throw InputError("scenario key 'fluid.episcleral_venous_pressure_mmHg' = " +
                     sc.raw.at("fluid.episcleral_venous_pressure_mmHg") + ": --calibrate-tm needs it below fluid.iop_mmHg (" +
                     sc.raw.at("fluid.iop_mmHg") + ")");
  const int tm = V.mesh().region_tag("trabecular_meshwork");
  const double target = iop - evp;
  forcing.outlet_pressure_Pa = evp;
  std::vector<double> K = {sc.fluid.tm_permeability_m2};
  std::vector<double> dp = {base.inlet_pressure_Pa - sc.fluid.iop_Pa};  // the scenario's run (outlet at IOP)
  nlohmann::json steps = nlohmann::json::array();
  steps.push_back({{"permeability_m2", K[0]}, {"pressure_drop_pa", dp[0]}, {"inlet_pressure_mmHg", (evp + dp[0]) / kPaPerMmHg}});
  physics::FlowSolution flow;
  FlowChecks ck;
  constexpr double kTolerance = 1e-4;
  constexpr int kMaxSolves = 6;
  for (int k = 1;; ++k) {
    double next;
    if (k == 1) {
      next = K[0] * dp[0] / target;  // dp ~ 1/K
    } else {  // secant in 1/K: dp = a / K + b through the last two points
      const std::size_t n = K.size();
      const double a = (dp[n - 1] - dp[n - 2]) / (1.0 / K[n - 1] - 1.0 / K[n - 2]);
      const double b = dp[n - 1] - a / K[n - 1];
      next = a / (target - b);
    }
    if (!(next > 0.0) || !std::isfinite(next))
      throw SolverError("--calibrate-tm: the pressure drop does not fall like 1/K_TM (next K = " + std::to_string(next) + ")");
    params.permeability_m2[tm] = next;
    log("TM calibration: solve " + std::to_string(k) + " with K_TM = " + std::to_string(next * 1e16) + "e-16 m^2");
    const physics::StokesProblem problem(V, P, params, bc, solver);
    flow = problem.solve(forcing);
    ck = measure_flow(problem, P, flow);
    K.push_back(next);
    dp.push_back(ck.inlet_pressure_Pa - evp);
    steps.push_back({{"permeability_m2", next}, {"pressure_drop_pa", dp.back()},
                     {"inlet_pressure_mmHg", ck.inlet_pressure_Pa / kPaPerMmHg}});
    if (std::abs(dp.back() - target) <= kTolerance * target) break;
    if (k == kMaxSolves) {
      std::ostringstream os;
      os << "--calibrate-tm did not converge in " << k << " solves: inlet pressure "
         << ck.inlet_pressure_Pa / kPaPerMmHg << " mmHg reached, " << iop / kPaPerMmHg << " requested";
      throw SolverError(os.str());
    }
  }
  const std::size_t n = K.size();
  const double a = (dp[n - 1] - dp[n - 2]) / (1.0 / K[n - 1] - 1.0 / K[n - 2]);
  const double Q = sc.fluid.inflow_m3_s;
  return {{"target_inlet_pressure_mmHg", iop / kPaPerMmHg},
          {"outlet_pressure_mmHg", evp / kPaPerMmHg},
          {"permeability_m2", K.back()},
          {"pressure_drop_pa", dp.back()},
          {"inlet_pressure_mmHg", ck.inlet_pressure_Pa / kPaPerMmHg},
          {"outflow_facility_ul_min_mmHg", Q * kUlMinPerM3s / (dp.back() / kPaPerMmHg)},
          {"non_darcy_pressure_drop_pa", dp.back() - a / K.back()},
          {"solves", n - 1},
          {"steps", steps},
          {"ac_mean_velocity_um_s", ck.ac_mean_speed_m_s * 1e6},
          {"max_velocity_um_s", ck.max_speed_m_s * 1e6},
          {"ac_mean_velocity_rel_change", ck.ac_mean_speed_m_s / base.ac_mean_speed_m_s - 1.0},
          {"max_velocity_rel_change", ck.max_speed_m_s / base.max_speed_m_s - 1.0},
          {"relative_velocity_difference",
           (flow.velocity_m_s - base_flow.velocity_m_s).norm() / base_flow.velocity_m_s.norm()},
          {"pupil_flux_rel", ck.pupil_m3_s / Q},
          {"tm_interface_flux_rel", ck.tm_interface_m3_s / Q}};
}

}  // namespace aqueous::eye
