// The flow step (see steps.hpp): eqs. (1)-(2) on the scenario's mesh and temperature,
// the four affine basis fields from one factorisation, the scenario's flow as their
// combination, the optional fidelity checks (flow_checks.hpp) and the outputs.
#include "aqueous/eye/steps.hpp"

#include "aqueous/eye/flow_checks.hpp"
#include "aqueous/eye/planes.hpp"
#include "aqueous/fem/norms.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/field_output.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/mesh/mesh_checksum.hpp"
#include "aqueous/physics/flow_flux.hpp"
#include "aqueous/physics/flow_metrics.hpp"
#include "aqueous/physics/flow_symmetry.hpp"
#include "aqueous/physics/navier_stokes_fixed_point.hpp"

#include <cmath>
#include <filesystem>
#include <optional>

namespace aqueous::eye {
namespace {

void add_velocity(io::FieldWriter& out, const std::string& name, const fem::FESpace& V, const Eigen::VectorXd& u) {
  const auto values = physics::interleave_components(u, V.n_dofs());
  out.add_field({name, "m/s", io::FieldLocation::p2_nodes, 3}, values);
}


/// How the Schur CG applied A^-1: CHOLMOD's factor size, or the PETSc Krylov counts
/// (inner iterations summed over the four basis solves).
nlohmann::json velocity_block_json(const physics::StokesProblem& problem) {
  if (problem.solver_kind() == physics::FlowSolverKind::direct) return nullptr;
  if (!problem.velocity_block_iterative()) {
    const la::SpdFactorStats f = problem.velocity_factor_stats();
    return {{"solver", "cholmod"}, {"factor_nonzeros", f.nonzeros}, {"factor_flops", f.flops},
            {"factorize_s", f.factorize_s}};
  }
  const la::KrylovStats k = problem.velocity_krylov_stats();
  return {{"solver", "amg"},
          {"method", k.method},
          {"setup_s", k.setup_s},
          {"solves", k.n_solves},
          {"iterations", k.total_iterations},
          {"mean_iterations", k.n_solves > 0 ? static_cast<double>(k.total_iterations) / k.n_solves : 0.0},
          {"last_relative_residual", k.relative_residual},
          {"solve_s", k.solve_s}};
}

}  // namespace

physics::FlowParams flow_params(const scenario::Scenario& sc, const mesh::Mesh& mesh) {
  physics::FlowParams params;
  params.viscosity_Pa_s = sc.fluid.viscosity_Pa_s;
  params.density_kg_m3 = sc.fluid.density_kg_m3;
  params.expansion_1_K = sc.fluid.thermal_expansion_1_K;
  params.reference_temperature_K = sc.thermal.reference_temperature_K;
  params.permeability_m2[mesh.region_tag("trabecular_meshwork")] = sc.fluid.tm_permeability_m2;
  if (mesh.has_region("implant")) params.permeability_m2[mesh.region_tag("implant")] = sc.implant_permeability_m2;
  params.grad_div_Pa_s = sc.numerics.grad_div_fluid * sc.fluid.viscosity_Pa_s;
  params.grad_div_porous = sc.numerics.grad_div_porous;
  if (sc.numerics.grad_div_pc > 0)  // the pupil flux error is int_PC div u_h (docs/validation.md)
    params.grad_div_region_Pa_s[mesh.region_tag("posterior_chamber")] = sc.numerics.grad_div_pc * sc.fluid.viscosity_Pa_s;
  return params;
}

physics::FlowBoundaries flow_boundaries(const mesh::Mesh& mesh) {
  physics::FlowBoundaries bc;
  bc.no_slip = {mesh.boundary_tag("cornea"), mesh.boundary_tag("iris"), mesh.boundary_tag("lens")};
  bc.inflow = {mesh.boundary_tag("ciliary_inlet")};
  bc.outlet = {mesh.boundary_tag("tm_outlet")};
  return bc;
}

physics::FlowSolverOptions flow_solver_options(const scenario::Scenario& sc) {
  physics::FlowSolverOptions solver;
  solver.relative_tolerance = sc.numerics.flow_tolerance;
  const std::string& kind = sc.numerics.flow_solver;
  if (kind == "direct") solver.velocity_block = physics::VelocityBlockSolver::cholmod;
  if (kind == "iterative") {  // also on meshes where auto would take the direct LU
    solver.kind = physics::FlowSolverKind::schur_cg;
    solver.velocity_block = physics::VelocityBlockSolver::amg;
  }
  if (!sc.numerics.flow_petsc_options.empty()) solver.velocity_petsc_options = sc.numerics.flow_petsc_options;
  return solver;
}

FlowStep run_flow_step(const scenario::Scenario& sc, const MeshStep& mesh_step, const HeatStep& heat_step,
                       const FlowOptions& options, const std::string& out_dir, const Log& log) {
  Stopwatch clock;
  io::ensure_output_dir(out_dir);
  const auto& mesh = mesh_step.mesh;
  const fem::FESpace& V = *heat_step.space;  // the P2 space of the temperature serves the velocity
  FlowStep step;
  step.pressure_space = std::make_unique<fem::FESpace>(mesh, 1);

  const physics::FlowParams params = flow_params(sc, mesh);
  const physics::FlowBoundaries bc = flow_boundaries(mesh);
  const physics::FlowSolverOptions solver = flow_solver_options(sc);
  const int n_dofs = 3 * V.n_dofs() + step.pressure_space->n_dofs();
  log("steady flow, eqs. (1)-(2): Taylor-Hood P2-P1, " + std::to_string(n_dofs) + " dofs; assembling and factorising");
  step.problem = std::make_unique<physics::StokesProblem>(V, *step.pressure_space, params, bc, solver);
  log("factorised in " + std::to_string(step.problem->setup_s()) + " s; solving the four basis fields");

  const physics::TemperatureField temperature{&V, heat_step.solution.temperature_K};
  step.basis = physics::compute_flow_basis(*step.problem, sc.fluid.inflow_m3_s, temperature, sc.fluid.gravity_m_s2);
  const Eigen::Vector3d gravity = sc.fluid.gravity_m_s2 * sc.fluid.gravity_direction;
  step.flow = step.basis.combine(sc.fluid.inflow_m3_s, gravity, 1.0, sc.fluid.iop_Pa);
  const FlowChecks ck = measure_flow(*step.problem, *step.pressure_space, step.flow);

  // Optional full-order check of the Stokes superposition: Navier-Stokes.
  nlohmann::json ns_json = nullptr;
  if (options.navier_stokes) {
    physics::FlowForcing forcing;
    forcing.inflow_m3_s = sc.fluid.inflow_m3_s;
    forcing.gravity_m_s2 = gravity;
    forcing.temperature = temperature;
    forcing.outlet_pressure_Pa = sc.fluid.iop_Pa;
    // Oseen LU per Picard step (direct path), or the fixed point on the Stokes factorisation,
    // which scales with the Schur solver (physics/navier_stokes_fixed_point.hpp).
    const bool fixed_point = options.ns_solver == "fixed-point" ||
                             (options.ns_solver == "auto" && step.problem->solver_kind() != physics::FlowSolverKind::direct);
    log(fixed_point ? "Navier-Stokes (fixed point on the Stokes factorisation, Anderson mixing)"
                    : "Navier-Stokes (Picard on the Oseen operator, UMFPACK per step)");
    const auto ns = fixed_point ? physics::solve_navier_stokes_fixed_point(*step.problem, forcing, &step.flow)
                                : step.problem->solve_navier_stokes(forcing);
    const double rel = (ns.solution.velocity_m_s - step.flow.velocity_m_s).norm() / step.flow.velocity_m_s.norm();
    const FlowChecks nck = measure_flow(*step.problem, *step.pressure_space, ns.solution);
    ns_json = {{"picard_iterations", ns.history.size()},
               {"method", ns.solution.report.method},
               {"picard_history", ns.history},
               {"solve_s", ns.solution.report.solve_s},
               {"relative_velocity_difference", rel},
               {"ac_mean_velocity_um_s", nck.ac_mean_speed_m_s * 1e6},
               {"max_velocity_um_s", nck.max_speed_m_s * 1e6},
               {"ac_mean_velocity_rel_change", nck.ac_mean_speed_m_s / ck.ac_mean_speed_m_s - 1.0},
               {"max_velocity_rel_change", nck.max_speed_m_s / ck.max_speed_m_s - 1.0}};
  }

  // Optional fidelity checks: heat advection (coupled Picard), TM permeability calibration.
  physics::FlowForcing full_forcing;
  full_forcing.inflow_m3_s = sc.fluid.inflow_m3_s;
  full_forcing.gravity_m_s2 = gravity;
  full_forcing.temperature = temperature;
  full_forcing.outlet_pressure_Pa = sc.fluid.iop_Pa;
  std::optional<HeatAdvectionCheck> heat_adv;
  if (options.heat_advection)
    heat_adv = heat_advection_check(sc, *step.problem, *step.pressure_space, full_forcing, step.flow, ck,
                                    heat_step.solution, log);
  nlohmann::json tm_json = nullptr;
  if (options.calibrate_tm)
    tm_json = calibrate_tm(sc, V, *step.pressure_space, params, bc, solver, full_forcing, step.flow, ck, log);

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
  if (heat_adv) {  // the coupled fields of --heat-advection
    add_velocity(out, "velocity_heat_advection", V, heat_adv->coupled.flow.velocity_m_s);
    const auto& Ta = heat_adv->coupled.heat.temperature_K;
    out.add_field({"temperature_heat_advection", "K", io::FieldLocation::p2_nodes, 1},
                  std::span<const double>(Ta.data(), Ta.size()));
  }
  auto& h5 = out.hdf5();
  h5.set_attribute("/", "basis_reference_inflow_m3_s", step.basis.reference_inflow_m3_s);
  h5.set_attribute("/", "basis_reference_gravity_m_s2", step.basis.reference_gravity_m_s2);
  h5.set_attribute("/", "gravity_m_s2", std::span<const double>(gravity.data(), 3));
  h5.set_attribute("/", "posture", sc.fluid.posture);
  h5.set_attribute("/", "mesh_checksum", mesh::mesh_checksum(mesh));
  const fem::PointLocator locator(mesh);
  write_velocity_planes(h5, midplanes(mesh_step.geometry, sc), locator, V, step.flow.velocity_m_s);
  // Axisymmetry about the optical axis on rings in the AC (supine: the ring vortex), physics/flow_symmetry.hpp.
  physics::AxisymmetryOptions axi;
  axi.region_tags = {mesh.region_tag("anterior_chamber")};
  const physics::AxisymmetryMeasure axisymmetry = physics::measure_axisymmetry(locator, V, step.flow.velocity_m_s, axi);
  double velocity_h1 = 0.0;
  for (int i = 0; i < 3; ++i)
    velocity_h1 += std::pow(fem::h1_seminorm(V, physics::velocity_component(V, step.flow.velocity_m_s, i)), 2);
  velocity_h1 = std::sqrt(velocity_h1);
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
      {"divergence_rel", physics::divergence_l2_norm(V, step.flow.velocity_m_s) / velocity_h1},  // ||div u||/|u|_H1
      {"axisymmetry_rel_deviation", axisymmetry.rel_deviation},
      {"axisymmetry_max_ring_speed_deviation", axisymmetry.max_ring_speed_deviation},
      {"solver", rep.method},
      {"solver_iterations", rep.iterations},
      {"solver_relative_residual", rep.relative_residual},
      {"setup_s", step.problem->setup_s()},
      {"velocity_block", velocity_block_json(*step.problem)},
      {"dofs", n_dofs},
      {"elements", mesh.n_cells()},
      {"navier_stokes", ns_json},
      {"heat_advection", heat_adv ? heat_adv->summary : nlohmann::json(nullptr)},
      {"tm_calibration", tm_json},
      {"wall_s", step.wall_s},
      {"peak_rss_mb", peak_rss_mb()}};
  io::write_json_atomic(std::filesystem::path(out_dir) / "flow_summary.json", step.summary);
  return step;
}

}  // namespace aqueous::eye
