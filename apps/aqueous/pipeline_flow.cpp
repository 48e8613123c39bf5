// The flow step of a scenario run (see pipeline.hpp): eqs. (1)-(2) on the
// scenario's mesh and temperature, the affine basis, checks and outputs.
#include "common_options.hpp"
#include "field_helpers.hpp"
#include "fem/norms.hpp"
#include "io/atomic_file.hpp"
#include "io/field_output.hpp"
#include "io/json_output.hpp"
#include "physics/flow_flux.hpp"
#include "physics/flow_metrics.hpp"
#include "pipeline.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace aqueous::app {
namespace {

constexpr double kPaPerMmHg = 133.322387415;
constexpr double kUlMinPerM3s = 60.0e9;  // 1 m^3/s = 6e10 uL/min

struct FlowChecks {
  double inflow_m3_s = 0, outflow_m3_s = 0, pupil_m3_s = 0, tm_interface_m3_s = 0, tm_net_m3_s = 0;
  double ac_mean_speed_m_s = 0, max_speed_m_s = 0, inlet_pressure_Pa = 0;
};

FlowChecks measure(const physics::StokesProblem& problem, const fem::FESpace& P, const physics::FlowSolution& f) {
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

void add_velocity(io::FieldWriter& out, const std::string& name, const fem::FESpace& V, const Eigen::VectorXd& u) {
  const auto values = physics::interleave_components(u, V.n_dofs());
  out.add_field({name, "m/s", io::FieldLocation::p2_nodes, 3}, values);
}

// Velocity magnitude and the two in-plane components on each mid-plane [um/s].
void write_velocity_planes(io::Hdf5Writer& h5, const std::vector<io::PlaneGrid>& planes,
                           const fem::PointLocator& locator, const fem::FESpace& V, const Eigen::VectorXd& u) {
  const int n = V.n_dofs();
  for (const auto& grid : planes) {
    std::array<Eigen::MatrixXd, 3> comp;
    for (int k = 0; k < 3; ++k) comp[k] = sample_plane(grid, locator, V, u.segment(k * n, n)) * 1e6;
    const Eigen::MatrixXd mag = (comp[0].array().square() + comp[1].array().square() + comp[2].array().square()).sqrt();
    const Eigen::MatrixXd in_u = comp[0] * grid.axis_u.x() + comp[1] * grid.axis_u.y() + comp[2] * grid.axis_u.z();
    const Eigen::MatrixXd in_v = comp[0] * grid.axis_v.x() + comp[1] * grid.axis_v.y() + comp[2] * grid.axis_v.z();
    auto put = [&](const char* name, const Eigen::MatrixXd& m) {
      io::write_plane_field(h5, grid, name, "um/s", std::span<const double>(m.data(), m.size()));
    };
    put("speed_um_s", mag);
    put("velocity_u_um_s", in_u);
    put("velocity_v_um_s", in_v);
  }
}

}  // namespace

FlowStep run_flow_step(const scenario::Scenario& sc, const MeshStep& mesh_step, const HeatStep& heat_step,
                       const FlowOptions& options, const std::string& out_dir, const Log& log) {
  Stopwatch clock;
  io::ensure_output_dir(out_dir);
  const auto& mesh = mesh_step.mesh;
  const fem::FESpace& V = *heat_step.space;  // the P2 space of the temperature serves the velocity
  FlowStep step;
  step.pressure_space = std::make_unique<fem::FESpace>(mesh, 1);

  physics::FlowParams params;
  params.viscosity_Pa_s = sc.fluid.viscosity_Pa_s;
  params.density_kg_m3 = sc.fluid.density_kg_m3;
  params.expansion_1_K = sc.fluid.thermal_expansion_1_K;
  params.reference_temperature_K = sc.thermal.reference_temperature_K;
  params.permeability_m2[mesh.region_tag("trabecular_meshwork")] = sc.fluid.tm_permeability_m2;
  if (mesh.has_region("implant")) params.permeability_m2[mesh.region_tag("implant")] = sc.implant_permeability_m2;
  params.grad_div_Pa_s = sc.numerics.grad_div_fluid * sc.fluid.viscosity_Pa_s;
  params.grad_div_porous = sc.numerics.grad_div_porous;

  physics::FlowBoundaries bc;
  bc.no_slip = {mesh.boundary_tag("cornea"), mesh.boundary_tag("iris"), mesh.boundary_tag("lens")};
  bc.inflow = {mesh.boundary_tag("ciliary_inlet")};
  bc.outlet = {mesh.boundary_tag("tm_outlet")};

  physics::FlowSolverOptions solver;
  solver.relative_tolerance = sc.numerics.flow_tolerance;
  const int n_dofs = 3 * V.n_dofs() + step.pressure_space->n_dofs();
  log("steady flow, eqs. (1)-(2): Taylor-Hood P2-P1, " + std::to_string(n_dofs) + " dofs; assembling and factorising");
  step.problem = std::make_unique<physics::StokesProblem>(V, *step.pressure_space, params, bc, solver);
  log("factorised in " + std::to_string(step.problem->setup_s()) + " s; solving the four basis fields");

  const physics::TemperatureField temperature{&V, heat_step.solution.temperature_K};
  step.basis = physics::compute_flow_basis(*step.problem, sc.fluid.inflow_m3_s, temperature, sc.fluid.gravity_m_s2);
  const Eigen::Vector3d gravity = sc.fluid.gravity_m_s2 * sc.fluid.gravity_direction;
  step.flow = step.basis.combine(sc.fluid.inflow_m3_s, gravity, 1.0, sc.fluid.iop_Pa);
  const FlowChecks ck = measure(*step.problem, *step.pressure_space, step.flow);

  // Optional full-order check of the Stokes superposition: Navier-Stokes.
  nlohmann::json ns_json = nullptr;
  if (options.navier_stokes) {
    log("Navier-Stokes (Picard on the Oseen operator)");
    physics::FlowForcing forcing;
    forcing.inflow_m3_s = sc.fluid.inflow_m3_s;
    forcing.gravity_m_s2 = gravity;
    forcing.temperature = temperature;
    forcing.outlet_pressure_Pa = sc.fluid.iop_Pa;
    const auto ns = step.problem->solve_navier_stokes(forcing);
    const double rel = (ns.solution.velocity_m_s - step.flow.velocity_m_s).norm() / step.flow.velocity_m_s.norm();
    const FlowChecks nck = measure(*step.problem, *step.pressure_space, ns.solution);
    ns_json = {{"picard_iterations", ns.history.size()},
               {"relative_velocity_difference", rel},
               {"ac_mean_velocity_um_s", nck.ac_mean_speed_m_s * 1e6},
               {"max_velocity_um_s", nck.max_speed_m_s * 1e6}};
  }

  // Outputs: fields (P2 velocity incl. basis, P1 pressure, P2 temperature) and mid-planes.
  const io::P2Geometry p2 = p2_geometry(V);
  io::FieldWriter out(std::filesystem::path(out_dir) / "flow", mesh, &p2);
  add_velocity(out, "velocity", V, step.flow.velocity_m_s);
  add_velocity(out, "velocity_basis_inflow", V, step.basis.inflow.velocity_m_s);
  const char* axes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i)
    add_velocity(out, std::string("velocity_basis_buoyancy_") + axes[i], V, step.basis.buoyancy[i].velocity_m_s);
  out.add_field({"pressure", "Pa", io::FieldLocation::vertices, 1},
                std::span<const double>(step.flow.pressure_Pa.data(), step.flow.pressure_Pa.size()));
  const auto& T = heat_step.solution.temperature_K;
  out.add_field({"temperature", "K", io::FieldLocation::p2_nodes, 1}, std::span<const double>(T.data(), T.size()));
  auto& h5 = out.hdf5();
  h5.set_attribute("/", "basis_reference_inflow_m3_s", step.basis.reference_inflow_m3_s);
  h5.set_attribute("/", "basis_reference_gravity_m_s2", step.basis.reference_gravity_m_s2);
  h5.set_attribute("/", "gravity_m_s2", std::span<const double>(gravity.data(), 3));
  h5.set_attribute("/", "posture", sc.fluid.posture);
  const fem::PointLocator locator(mesh);
  write_velocity_planes(h5, midplanes(mesh_step.geometry, sc), locator, V, step.flow.velocity_m_s);
  out.commit();

  step.wall_s = clock.seconds();
  const double Q = sc.fluid.inflow_m3_s;
  const double dp = ck.inlet_pressure_Pa - sc.fluid.iop_Pa;
  const double L = sc.geometry.chamber_height_m;
  const auto& rep = step.basis.inflow.report;
  step.summary = {
      {"scenario", sc.name},
      {"preset", sc.mesh_preset},
      {"posture", sc.fluid.posture},
      {"ac_mean_velocity_um_s", ck.ac_mean_speed_m_s * 1e6},
      {"max_velocity_um_s", ck.max_speed_m_s * 1e6},
      {"reynolds", sc.fluid.density_kg_m3 * ck.max_speed_m_s * L / sc.fluid.viscosity_Pa_s},
      {"reynolds_definition", "rho * max|u| * L / mu, L = chamber height (geometry.chamber_height_mm)"},
      {"inflow_ul_min", ck.inflow_m3_s * kUlMinPerM3s},
      {"outflow_ul_min", ck.outflow_m3_s * kUlMinPerM3s},
      {"mass_balance_rel_error", std::abs(ck.outflow_m3_s - ck.inflow_m3_s) / Q},
      {"inflow_rel_error", std::abs(ck.inflow_m3_s - Q) / Q},
      {"inlet_velocity_um_s", step.problem->inlet_velocity_m_s(Q) * 1e6},
      {"inlet_nodal_velocity_um_s", step.problem->inlet_nodal_velocity_m_s(Q) * 1e6},
      {"inlet_nodal_flux_ratio_uncorrected", step.problem->inlet_nodal_flux_ratio()},
      {"pressure_drop_pa", dp},
      {"inlet_pressure_mmHg", ck.inlet_pressure_Pa / kPaPerMmHg},
      {"outflow_facility_ul_min_mmHg", Q * kUlMinPerM3s / (dp / kPaPerMmHg)},
      {"pupil_flux_rel", ck.pupil_m3_s / Q},
      {"tm_interface_flux_rel", ck.tm_interface_m3_s / Q},
      {"tm_mass_error_rel", ck.tm_net_m3_s / Q},
      {"solver", rep.method},
      {"solver_iterations", rep.iterations},
      {"solver_relative_residual", rep.relative_residual},
      {"setup_s", step.problem->setup_s()},
      {"dofs", n_dofs},
      {"elements", mesh.n_cells()},
      {"navier_stokes", ns_json},
      {"wall_s", step.wall_s},
      {"peak_rss_mb", peak_rss_mb()}};
  io::write_json_atomic(std::filesystem::path(out_dir) / "flow_summary.json", step.summary);
  return step;
}

void print_flow_report(const FlowStep& step) {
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
  std::printf("  pressure drop %.2f Pa (inlet %.3f mmHg), outflow facility %.3f uL/min/mmHg\n",
              s["pressure_drop_pa"].get<double>(), s["inlet_pressure_mmHg"].get<double>(),
              s["outflow_facility_ul_min_mmHg"].get<double>());
  if (!s["navier_stokes"].is_null())
    std::printf("  Navier-Stokes: %d Picard iterations, |u_NS - u_Stokes|/|u_Stokes| = %.3e\n",
                s["navier_stokes"]["picard_iterations"].get<int>(),
                s["navier_stokes"]["relative_velocity_difference"].get<double>());
}

}  // namespace aqueous::app
