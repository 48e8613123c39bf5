// One-screen reports of the eye model's steps (mesh, heat, flow) for the CLI.
#include "reports.hpp"

#include <cstdio>

namespace aqueous::app {

void print_mesh_report(const eye::MeshStep& step) {
  const auto& s = step.summary;
  std::printf("mesh: %d elements, %d nodes, preset '%s' (%.1f s)\n", step.mesh.n_cells(), step.mesh.n_vertices(),
              s["preset"].get<std::string>().c_str(), step.wall_s);
  std::printf("  %-26s %14s %14s %9s\n", "quantity", "mesh", "analytic", "diff");
  for (const char* key : {"volume_ac_m3", "volume_pc_m3", "volume_tm_m3", "volume_implant_m3", "area_inlet_m2",
                          "area_outlet_m2", "area_cornea_m2", "area_pupil_interface_m2"}) {
    const std::string k = key;
    if (!s.contains(k + "_exact") || s[k + "_exact"].get<double>() <= 0) continue;
    std::printf("  %-26s %14.6e %14.6e %8.3f%%\n", key, s[k].get<double>(), s[k + "_exact"].get<double>(),
                100 * s[k + "_rel_diff"].get<double>());
  }
  std::printf("  quality: min dihedral %.2f deg, mean min dihedral %.2f deg, min radius ratio %.3f\n",
              s["quality"]["min_dihedral_deg"].get<double>(), s["quality"]["mean_min_dihedral_deg"].get<double>(),
              s["quality"]["min_radius_ratio"].get<double>());
}

void print_heat_report(const eye::HeatStep& step) {
  const auto& s = step.summary;
  std::printf("heat: %d P2 dofs, AC mean temperature %.4f C (range %.4f .. %.4f C) (%.1f s)\n", s["dofs"].get<int>(),
              s["ac_mean_temperature_C"].get<double>(), s["min_temperature_C"].get<double>(),
              s["max_temperature_C"].get<double>(), step.wall_s);
}

void print_flow_report(const eye::FlowStep& step) {
  const auto& s = step.summary;
  std::printf("flow: %d dofs, %s, %d iterations (%.1f s)\n", s["dofs"].get<int>(), s["solver"].get<std::string>().c_str(),
              s["solver_iterations"].get<int>(), step.wall_s);
  std::printf("  AC mean |u| %.3f um/s, max |u| %.2f um/s, Re %.3f (posture %s)\n",
              s["ac_mean_velocity_um_s"].get<double>(), s["max_velocity_um_s"].get<double>(),
              s["reynolds"].get<double>(), s["posture"].get<std::string>().c_str());
  std::printf("  inflow %.6f uL/min (v0 %.3f um/s), outflow %.6f uL/min, |out-in|/in %.2e\n",
              s["inflow_ul_min"].get<double>(), s["inlet_velocity_um_s"].get<double>(),
              s["outflow_ul_min"].get<double>(), s["mass_balance_rel_error"].get<double>());
  std::printf("  pupil flux %.4f Q, AC->TM flux %.4f Q, TM mass error %.2e Q\n", s["pupil_flux_rel"].get<double>(),
              s["tm_interface_flux_rel"].get<double>(), s["tm_mass_error_rel"].get<double>());
  std::printf("  axisymmetry about the optical axis: rel. deviation %.3e (meaningful for supine)\n",
              s["axisymmetry_rel_deviation"].get<double>());
  std::printf("  pressure drop %.2f Pa (inlet %.3f mmHg), outflow facility %.3f uL/min/mmHg\n",
              s["pressure_drop_pa"].get<double>(), s["inlet_pressure_mmHg"].get<double>(),
              s["outflow_facility_ul_min_mmHg"].get<double>());
  if (!s["navier_stokes"].is_null())
    std::printf("  Navier-Stokes: %d Picard iterations, |u_NS - u_Stokes|/|u_Stokes| = %.3e\n",
                s["navier_stokes"]["picard_iterations"].get<int>(),
                s["navier_stokes"]["relative_velocity_difference"].get<double>());
  if (!s["heat_advection"].is_null()) {
    const auto& h = s["heat_advection"];
    std::printf("  heat advection: Pe %.2f (AC mean) / %.2f (max), cell Pe max %.2f, %d Picard iterations;\n"
                "    AC mean |u| %.3f um/s (%+.3f %%), max |u| %.2f um/s (%+.3f %%), AC mean T %+.4f K\n",
                h["peclet_ac_mean"].get<double>(), h["peclet_max"].get<double>(), h["max_cell_peclet"].get<double>(),
                h["picard_iterations"].get<int>(), h["ac_mean_velocity_um_s"].get<double>(),
                100 * h["ac_mean_velocity_rel_change"].get<double>(), h["max_velocity_um_s"].get<double>(),
                100 * h["max_velocity_rel_change"].get<double>(), h["ac_mean_temperature_change_K"].get<double>());
  }
  if (!s["tm_calibration"].is_null()) {
    const auto& t = s["tm_calibration"];
    std::printf("  TM calibration: K_TM %.4e m^2 (%d solves) gives inlet %.3f mmHg with outlet (EVP) %.2f mmHg,\n"
                "    facility %.4f uL/min/mmHg; AC mean |u| %.3f um/s (%+.2e rel), |u - u_scenario|/|u| %.2e\n",
                t["permeability_m2"].get<double>(), t["solves"].get<int>(), t["inlet_pressure_mmHg"].get<double>(),
                t["outlet_pressure_mmHg"].get<double>(), t["outflow_facility_ul_min_mmHg"].get<double>(),
                t["ac_mean_velocity_um_s"].get<double>(), t["ac_mean_velocity_rel_change"].get<double>(),
                t["relative_velocity_difference"].get<double>());
  }
}

}  // namespace aqueous::app
