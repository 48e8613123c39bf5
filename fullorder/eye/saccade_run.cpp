// A saccade on the eye mesh (eqs. 8-10): time loop, wall shear stress, outputs (saccade_run.hpp).
#include "aqueous/eye/saccade_run.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/eye/planes.hpp"
#include "aqueous/eye/saccade_transport.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/field_output.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/physics/flow_metrics.hpp"
#include "aqueous/physics/rotating_flow.hpp"
#include "aqueous/physics/wall_shear.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>

namespace aqueous::eye {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

Eigen::Vector3d rotation_axis(const std::string& axis) {
  if (axis == "vertical") return Eigen::Vector3d::UnitX();
  if (axis == "horizontal") return Eigen::Vector3d::UnitY();
  throw InputError("--axis '" + axis + "': expected vertical or horizontal");
}

double max_speed(const Eigen::VectorXd& u, int n) {
  double m = 0.0;
  for (int d = 0; d < n; ++d)
    m = std::max(m, std::sqrt(u(d) * u(d) + u(n + d) * u(n + d) + u(2 * n + d) * u(2 * n + d)));
  return m;
}

nlohmann::json point_json(const Eigen::Vector3d& x) { return {x.x() * 1e3, x.y() * 1e3, x.z() * 1e3}; }

/// Area-weighted mean of the face values on the vertices of the wall faces (0 elsewhere).
std::vector<double> vertex_field(const mesh::Mesh& mesh, const std::vector<int>& faces, const std::vector<double>& v) {
  std::vector<double> sum(mesh.n_vertices(), 0.0), w(mesh.n_vertices(), 0.0);
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const double a = mesh.face_area(faces[k]);
    for (int vtx : mesh.faces[faces[k]]) {
      sum[vtx] += a * v[k];
      w[vtx] += a;
    }
  }
  for (int i = 0; i < mesh.n_vertices(); ++i) sum[i] = w[i] > 0.0 ? sum[i] / w[i] : 0.0;
  return sum;
}

struct WallPeak {
  double max_Pa = 0.0, t_s = 0.0;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  double max_mean_Pa = 0.0;
};

}  // namespace

physics::SaccadeParams saccade_params(const scenario::Scenario& sc, const SaccadeOptions& o) {
  if (!(o.amplitude_deg > 0.0))
    throw InputError("--amplitude-deg " + std::to_string(o.amplitude_deg) + ": expected an amplitude > 0");
  if (o.amplitude_deg > 90.0)
    throw InputError("--amplitude-deg " + std::to_string(o.amplitude_deg) + ": expected at most 90 deg");
  if (o.duration_ms && !(*o.duration_ms > 0.0))
    throw InputError("--duration-ms " + std::to_string(*o.duration_ms) + ": expected a duration > 0");
  if (!(o.pause_ms >= 0.0)) throw InputError("--pause-ms " + std::to_string(o.pause_ms) + ": expected >= 0");
  rotation_axis(o.axis);
  if (o.solver != "auto" && o.solver != "direct" && o.solver != "schur")
    throw InputError("--solver '" + o.solver + "': expected auto, direct or schur");
  if (o.coriolis != "extrapolated" && o.coriolis != "implicit")
    throw InputError("--coriolis '" + o.coriolis + "': expected extrapolated or implicit");
  if (o.repeat < 1) throw InputError("--repeat " + std::to_string(o.repeat) + ": expected at least 1 saccade");
  if (!o.transport.empty()) check_saccade_transport({o.transport, o.transport_at_t_star});
  const int steps = o.steps_per_leg > 0 ? o.steps_per_leg : sc.saccade.steps_per_leg;
  if (steps < 20)
    throw InputError("--steps-per-leg " + std::to_string(steps) + ": expected at least 20 steps per leg to resolve the saccade");
  physics::SaccadeParams p;
  p.amplitude_rad = o.amplitude_deg / kDeg;
  p.duration_s = o.duration_ms ? *o.duration_ms * 1e-3
                                     : physics::main_sequence_duration_s(o.amplitude_deg, sc.saccade.duration_intercept_s,
                                                                         sc.saccade.duration_slope_s_per_deg);
  p.pause_s = o.pause_ms * 1e-3;
  if (o.repeat > 1 && !(o.interval_ms * 1e-3 > 2.0 * p.duration_s + p.pause_s))
    throw InputError("--interval-ms " + std::to_string(o.interval_ms) + ": expected more than one saccade, " +
                     std::to_string((2.0 * p.duration_s + p.pause_s) * 1e3) + " ms");
  return p;
}

SaccadeRunResult run_saccade_step(const scenario::Scenario& sc, const MeshStep& mesh_step, const HeatStep& heat_step,
                                  const FlowStep& flow_step, const SaccadeOptions& options, const std::string& out_dir,
                                  const Log& log) {
  Stopwatch clock;
  const physics::SaccadeParams kin = saccade_params(sc, options);
  const physics::SaccadeProfile profile(kin);
  const auto& mesh = mesh_step.mesh;
  const fem::FESpace& V = flow_step.problem->velocity_space();
  const fem::FESpace& P = *flow_step.pressure_space;
  const int n2 = V.n_dofs();
  const auto& sa = sc.saccade;
  const int steps_per_leg = options.steps_per_leg > 0 ? options.steps_per_leg : sa.steps_per_leg;

  physics::RotatingFrame frame;
  frame.axis = rotation_axis(options.axis);
  frame.centre_m = Eigen::Vector3d(0.0, 0.0, mesh_step.geometry.params.chamber_height_m - sa.rotation_centre_behind_apex_m);
  const int repeat = options.repeat;
  const double interval = options.interval_ms * 1e-3;
  const std::function<physics::SaccadeState(double)> motion = [profile, repeat, interval](double t) {
    const int k = repeat > 1 ? std::clamp(static_cast<int>(std::floor(t / interval)), 0, repeat - 1) : 0;
    return profile.at(t - k * interval);
  };
  frame.motion = motion;

  physics::SteadyState steady;
  steady.forcing.inflow_m3_s = sc.fluid.inflow_m3_s;
  steady.forcing.gravity_m_s2 = sc.fluid.gravity_m_s2 * sc.fluid.gravity_direction;
  steady.forcing.temperature = physics::TemperatureField{heat_step.space.get(), heat_step.solution.temperature_K};
  steady.forcing.outlet_pressure_Pa = sc.fluid.iop_Pa;
  steady.velocity_m_s = flow_step.flow.velocity_m_s;
  steady.pressure_Pa = flow_step.flow.pressure_Pa;
  physics::RotatingFlowOptions ro;
  ro.solver = flow_solver_options(sc);
  if (options.solver == "direct") ro.solver.kind = physics::FlowSolverKind::direct;
  if (options.solver == "schur") ro.solver.kind = physics::FlowSolverKind::schur_cg;
  ro.coriolis = options.coriolis == "implicit" ? physics::CoriolisTreatment::implicit
                                               : physics::CoriolisTreatment::extrapolated;
  if (repeat > 1) ro.kept_factorisations = 2;
  physics::RotatingFlowSolver solver(V, P, flow_params(sc, mesh), flow_boundaries(mesh), frame, steady, ro);

  const physics::FaceAdjacency& adjacency = flow_step.problem->adjacency();
  const double mu = sc.fluid.viscosity_Pa_s;
  const std::vector<std::string> walls = {"cornea", "iris", "lens"};
  std::vector<physics::WallShearEvaluator> wss;
  for (const auto& w : walls) wss.emplace_back(V, adjacency, std::vector<int>{mesh.boundary_tag(w)}, mu);
  const physics::WallShearEvaluator all_walls(
      V, adjacency, {mesh.boundary_tag("cornea"), mesh.boundary_tag("iris"), mesh.boundary_tag("lens")}, mu);

  // Step sizes of the saccade: each leg (and the pause) in equal steps.
  std::vector<double> saccade_steps;
  const double dt0 = kin.duration_s / steps_per_leg;
  for (int k = 0; k < steps_per_leg; ++k) saccade_steps.push_back(dt0);
  if (kin.return_leg) {
    if (kin.pause_s > 0.0) {
      const int m = static_cast<int>(std::ceil(kin.pause_s / dt0 - 1e-9));
      for (int k = 0; k < m; ++k) saccade_steps.push_back(kin.pause_s / m);
    }
    for (int k = 0; k < steps_per_leg; ++k) saccade_steps.push_back(dt0);
  }
  if (repeat > 1) {
    const std::vector<double> one = saccade_steps;
    const double gap = interval - profile.end_s();
    const int m = static_cast<int>(std::ceil(gap / (2.0 * dt0) - 1e-9));
    for (int r = 1; r < repeat; ++r) {
      for (int k = 0; k < m; ++k) saccade_steps.push_back(gap / m);
      saccade_steps.insert(saccade_steps.end(), one.begin(), one.end());
    }
  }
  const int n_saccade = static_cast<int>(saccade_steps.size());
  const int snapshot_every = std::max(1, n_saccade / std::max(1, options.n_snapshots));

  io::ensure_output_dir(out_dir);
  const io::P2Geometry p2 = p2_geometry(V);
  io::FieldWriter out(std::filesystem::path(out_dir) / "saccade", mesh, &p2);
  out.add_field({"velocity_steady", "m/s", io::FieldLocation::p2_nodes, 3},
                physics::interleave_components(steady.velocity_m_s, n2));
  out.add_series({"velocity", "m/s", io::FieldLocation::p2_nodes, 3});
  out.add_series({"wall_shear_stress", "Pa", io::FieldLocation::vertices, 1});
  auto snapshot = [&](double t) {
    out.begin_step(t);
    out.write_step("velocity", physics::interleave_components(solver.velocity(), n2));
    out.write_step("wall_shear_stress", vertex_field(mesh, all_walls.faces(), all_walls.face_means(solver.velocity())));
  };

  // The flow on the mid-planes at the instants of the streamline panels (Figure 6): the
  // steady flow, each leg's peak angular velocity and end, and the end of the relaxation.
  const std::vector<io::PlaneGrid> planes = midplanes(mesh_step.geometry, sc);
  const fem::PointLocator locator(mesh);
  std::vector<double> instants = {0.5 * kin.duration_s, kin.duration_s};
  std::vector<std::string> instant_labels = {"leg 1, peak omega", "end of leg 1"};
  if (kin.return_leg) {
    instants.push_back(kin.duration_s + kin.pause_s + 0.5 * kin.duration_s);
    instants.push_back(profile.end_s());
    instant_labels.push_back("leg 2, peak omega");
    instant_labels.push_back("end of the saccade");
  }
  instant_labels.push_back("end of the run (relaxed)");  // sampled when the run ends, after the saccade
  std::vector<double> instant_times;  // the step end at or after each instant
  write_velocity_planes(out.hdf5(), planes, locator, V, steady.velocity_m_s, "_steady");
  auto sample_instants = [&](bool done) {
    auto sample = [&]() {
      write_velocity_planes(out.hdf5(), planes, locator, V, solver.velocity(), "_t" + std::to_string(instant_times.size()));
      instant_times.push_back(solver.time_s());
    };
    while (instant_times.size() < instants.size() && solver.time_s() >= instants[instant_times.size()] - 1e-12) sample();
    if (done) sample();
  };


  std::vector<physics::WallShear> steady_wss;
  for (const auto& w : wss) steady_wss.push_back(w.evaluate(steady.velocity_m_s));
  std::vector<WallPeak> peaks(walls.size());
  SaccadeRunResult result;
  auto record = [&](double t) {
    const physics::SaccadeState s = motion(t);
    std::vector<physics::WallShear> now;
    for (std::size_t i = 0; i < wss.size(); ++i) {
      now.push_back(wss[i].evaluate(solver.velocity()));
      if (now[i].max_Pa > peaks[i].max_Pa) peaks[i] = {now[i].max_Pa, t, now[i].max_location_m, peaks[i].max_mean_Pa};
      peaks[i].max_mean_Pa = std::max(peaks[i].max_mean_Pa, now[i].mean_Pa);
    }
    result.rows.push_back({t, s.theta_rad * kDeg, s.omega_rad_s * kDeg, s.omega_dot_rad_s2 * kDeg,
                           solver.perturbation_kinetic_energy_J(), now[0].max_Pa, now[0].mean_Pa,
                           max_speed(solver.velocity(), n2) * 1e6});
  };
  // The transport through the saccade needs the velocity at every step.
  const bool transport = !options.transport.empty();
  std::vector<double> flow_times;
  std::vector<Eigen::VectorXd> perturbations;
  auto keep = [&]() {
    if (!transport) return;
    flow_times.push_back(solver.time_s());
    perturbations.push_back(solver.velocity() - steady.velocity_m_s);
  };
  record(0.0);
  snapshot(0.0);
  keep();

  log("saccade: A = " + std::to_string(kin.amplitude_rad * kDeg) + " deg, D = " + std::to_string(kin.duration_s * 1e3) +
      " ms per leg, dt = " + std::to_string(dt0 * 1e3) + " ms, axis " + options.axis);
  double ke_peak = 0.0, dt = dt0;
  int n_steps = 0, n_solves = 0, cg_iterations = 0, max_corrections = 0, level_steps = 0;
  double setup_s = 0.0, step_s_sum = 0.0, step_s_max = 0.0;  // step times without the factorisations
  // Eulerian mean of u - u_s over [(K-2) I, (K-1) I] (trapezoid on the steps), repeat > 1
  const double mean_from = (repeat - 2) * interval, mean_to = (repeat - 1) * interval;
  Eigen::VectorXd cycle_sum = Eigen::VectorXd::Zero(repeat > 1 ? 3 * n2 : 0);
  Eigen::VectorXd previous_perturbation = Eigen::VectorXd::Zero(cycle_sum.size());
  double cycle_span = 0.0;
  for (int k = 0;; ++k) {
    const bool in_saccade = k < n_saccade;
    if (in_saccade) {
      dt = saccade_steps[k];
    } else if (++level_steps > sa.steps_per_level) {
      dt = std::min(dt * sa.dt_growth, sa.dt_max_s);
      level_steps = 1;
    }
    const double t_before = solver.time_s();
    const physics::RotatingStepReport r = solver.step(dt);
    ++n_steps;
    if (repeat > 1) {
      const Eigen::VectorXd du = solver.velocity() - steady.velocity_m_s;
      if (t_before >= mean_from - 1e-12 && solver.time_s() <= mean_to + 1e-12) {
        cycle_sum += 0.5 * dt * (previous_perturbation + du);
        cycle_span += dt;
      }
      previous_perturbation = du;
    }
    n_solves += r.corrections;
    cg_iterations += r.cg_iterations;
    max_corrections = std::max(max_corrections, r.corrections);
    setup_s += r.setup_s;
    step_s_sum += r.solve_s - r.setup_s;
    step_s_max = std::max(step_s_max, r.solve_s - r.setup_s);
    record(solver.time_s());
    keep();
    const double ke = solver.perturbation_kinetic_energy_J();
    ke_peak = std::max(ke_peak, ke);
    const bool done = !in_saccade && (ke <= sa.ke_fraction * ke_peak || solver.time_s() >= sa.t_max_s);
    if ((in_saccade && (k + 1) % snapshot_every == 0) || (!in_saccade && level_steps == sa.steps_per_level) || done)
      snapshot(solver.time_s());
    sample_instants(done);
    if (k % 10 == 0 || done) {
      std::ostringstream os;
      os << "saccade: step " << n_steps << ", t = " << solver.time_s() << " s, dt = " << dt * 1e3
         << " ms, KE' = " << ke << " J (" << (ke_peak > 0 ? ke / ke_peak : 0.0) << " of peak), max WSS cornea "
         << result.rows.back().max_wss_cornea_Pa << " Pa, " << r.corrections << " solves";
      log(os.str());
    }
    if (done) break;
  }
  nlohmann::json train = nullptr;
  if (repeat > 1 && cycle_span > 0.0) {
    const Eigen::VectorXd mean = cycle_sum / cycle_span;
    out.add_field({"velocity_cycle_mean", "m/s", io::FieldLocation::p2_nodes, 3}, physics::interleave_components(mean, n2));
    train = {{"repeat", repeat},
             {"interval_ms", interval * 1e3},
             {"rate_hz", 1.0 / interval},
             {"cycle_mean_window_s", {mean_from, mean_to}},
             {"cycle_mean_max_speed_um_s", max_speed(mean, n2) * 1e6},
             {"steady_max_speed_um_s", max_speed(steady.velocity_m_s, n2) * 1e6},
             {"cycle_mean_rms_over_steady_rms",  // sqrt of the kinetic energies: an L2 ratio
              std::sqrt(solver.kinetic_energy_J(mean) / solver.kinetic_energy_J(steady.velocity_m_s))}};
  }
  out.hdf5().write("planes/instant_times_s", std::span<const double>(instant_times));
  std::string labels;
  for (const auto& l : instant_labels) labels += (labels.empty() ? "" : ";") + l;
  out.hdf5().set_attribute("planes/instant_times_s", "labels", labels);
  out.commit();

  // saccade.csv
  std::ostringstream csv;
  csv << "t_s,theta_deg,omega_deg_s,omega_dot_deg_s2,ke_perturbation,max_wss_cornea_pa,mean_wss_cornea_pa,max_speed_um_s\n";
  csv.precision(10);
  for (const auto& row : result.rows)
    csv << row.t_s << ',' << row.theta_deg << ',' << row.omega_deg_s << ',' << row.omega_dot_deg_s2 << ','
        << row.ke_perturbation_J << ',' << row.max_wss_cornea_Pa << ',' << row.mean_wss_cornea_Pa << ','
        << row.max_speed_um_s << '\n';
  io::write_text_atomic(std::filesystem::path(out_dir) / "saccade.csv", csv.str());

  const double nu = mu / sc.fluid.density_kg_m3;
  const double L = mesh_step.geometry.params.chamber_height_m;
  const double omega_char = std::numbers::pi / kin.duration_s;
  nlohmann::json wall_json = nlohmann::json::object();
  for (std::size_t i = 0; i < walls.size(); ++i)
    wall_json[walls[i]] = {{"peak_max_wss_Pa", peaks[i].max_Pa},
                           {"peak_time_s", peaks[i].t_s},
                           {"peak_location_mm", point_json(peaks[i].x)},
                           {"peak_mean_wss_Pa", peaks[i].max_mean_Pa},
                           {"steady_max_wss_Pa", steady_wss[i].max_Pa},
                           {"steady_mean_wss_Pa", steady_wss[i].mean_Pa},
                           {"steady_max_location_mm", point_json(steady_wss[i].max_location_m)},
                           {"area_mm2", steady_wss[i].area_m2 * 1e6}};
  const double ke_final = result.rows.back().ke_perturbation_J;
  nlohmann::json& j = result.summary;
  j = {{"scenario", sc.name},
       {"amplitude_deg", kin.amplitude_rad * kDeg},
       {"duration_ms", kin.duration_s * 1e3},
       {"duration_source", options.duration_ms ? "--duration-ms" : "main sequence D = D0 + k A (saccade.*)"},
       {"pause_ms", kin.pause_s * 1e3},
       {"axis", options.axis},
       {"rotation_axis", {frame.axis.x(), frame.axis.y(), frame.axis.z()}},
       {"centre_of_rotation_mm", point_json(frame.centre_m)},
       {"quintic_coefficients_rad_s", profile.coefficients()},
       {"peak_omega_deg_s", profile.peak_omega_rad_s() * kDeg},
       {"peak_omega_dot_deg_s2", profile.peak_omega_dot_rad_s2() * kDeg},
       {"womersley", {{"value", L * std::sqrt(omega_char / nu)},
                      {"L_m", L},
                      {"L", "central anterior-chamber depth (geometry.chamber_height_mm)"},
                      {"omega_char_rad_s", omega_char},
                      {"omega_char", "pi / D (one leg is half a period)"},
                      {"nu_m2_s", nu}}},
       {"walls", wall_json},
       {"peak_ke_perturbation_J", ke_peak},
       {"final_ke_perturbation_J", ke_final},
       {"final_ke_fraction_of_peak", ke_peak > 0.0 ? ke_final / ke_peak : 0.0},
       {"end_time_s", solver.time_s()},
       {"saccade_end_s", profile.end_s() + (repeat - 1) * interval},
       {"time_scheme", std::string("BDF2 (variable step), convection explicit by 2nd-order extrapolation, Coriolis ") +
                           (options.coriolis == "implicit" ? "implicit by defect correction (Anderson)"
                                                           : "explicit by 2nd-order extrapolation") +
                           ", one factorisation per dt (step-ratio changes by defect correction), centrifugal force "
                           "in the reduced pressure"},
       {"coriolis", options.coriolis},
       {"dt_saccade_ms", dt0 * 1e3},
       {"steps", n_steps},
       {"solves", n_solves},
       {"max_solves_per_step", max_corrections},
       {"schur_cg_iterations", cg_iterations},
       {"factorisations", solver.n_factorisations()},
       {"factorisation_s", setup_s},
       {"n_dofs", 3 * n2 + P.n_dofs()},
       {"solver", options.solver},
       {"solver_used", solver.solver_kind() == physics::FlowSolverKind::direct ? "direct (UMFPACK LU)"
                                                                               : "schur (CHOLMOD + Schur CG)"},
       {"mean_step_s", n_steps > 0 ? step_s_sum / n_steps : 0.0},
       {"max_step_s", step_s_max},
       {"mesh_preset", sc.mesh_preset},
       {"wall_s", clock.seconds()},
       {"peak_rss_mb", peak_rss_mb()}};
  if (!train.is_null()) j["train"] = train;
  if (transport) {
    SaccadeTransportOptions to;
    to.route = options.transport;
    to.at_t_star = options.transport_at_t_star;
    const SaccadeTransportResult tr =
        run_saccade_transport(sc, mesh_step, flow_step, to, flow_times, perturbations, out_dir, log);
    j["transport"] = tr.summary;
    j["wall_s"] = clock.seconds();
    j["peak_rss_mb"] = peak_rss_mb();
  }
  io::write_json_atomic(std::filesystem::path(out_dir) / "saccade_summary.json", j);
  return result;
}

}  // namespace aqueous::eye
