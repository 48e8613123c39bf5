// One full-order transport run (see transport_run.hpp): eq. (4) with the sources of
// eqs. (5)-(7) on the cached mesh and flow basis, integrated by CVODE BDF; metrics,
// snapshots (io/snapshot_file.hpp) and mid-plane samples written as the states come.
#include "aqueous/common/error.hpp"
#include "aqueous/eye/planes.hpp"
#include "aqueous/eye/transport_run.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/field_output.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/io/snapshot_file.hpp"
#include "aqueous/physics/drug_properties.hpp"
#include "aqueous/physics/flow_metrics.hpp"
#include "aqueous/physics/transport.hpp"
#include "aqueous/physics/transport_metrics.hpp"
#include "aqueous/physics/transport_solver.hpp"
#include "aqueous/physics/transport_sources.hpp"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <numbers>

namespace aqueous::eye {
namespace fs = std::filesystem;
double parse_implant_angle_deg(const std::string& text) {
  double a = std::nan("");
  try {
    std::size_t used = 0;
    a = std::stod(text, &used);
    if (used != text.size()) a = std::nan("");
  } catch (const std::logic_error&) {
  }
  if (!std::isfinite(a))
    throw InputError("--location '" + text + "': the implant route expects an angle in degrees along the iridocorneal angle");
  // one turn, written one way: 720 and 0 are the same place, and a study must not see them as two
  if (a < -180.0 || a > 180.0) throw InputError("--location '" + text + "': the implant angle must lie in [-180, 180] deg");
  return a;
}

void MetricsRow::check_finite(const std::string& stage) const {
  const std::array<double, 11> v = columns();
  for (std::size_t j = 0; j < v.size(); ++j) {
    const bool may_be_nan = j >= 5;  // means and CV
    if (std::isinf(v[j]) || (!may_be_nan && std::isnan(v[j]))) {
      char msg[256];
      std::snprintf(msg, sizeof msg, "%s: %s is %g at t = %g s (a scenario value beyond the range of double precision, e.g. the dose?)",
                    stage.c_str(), kMetricsHeader[j].c_str(), v[j], t_s);
      throw SolverError(msg);
    }
  }
}

std::string location_text_mm(const Eigen::Vector3d& x) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.4g,%.4g,%.4g", x.x() * 1e3, x.y() * 1e3, x.z() * 1e3);
  return buf;
}

std::string location_text_deg(double angle_deg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", angle_deg);
  return buf;
}

namespace {

double diffusivity(const scenario::Scenario& sc, double* radius_m = nullptr) {
  physics::DrugParams p;
  p.molecular_weight_g_mol = sc.drug.molecular_weight_kg_mol * 1e3;
  p.temperature_K = sc.drug.temperature_K;
  p.viscosity_Pa_s = sc.drug.viscosity_Pa_s;
  p.partial_specific_volume_cm3_g = sc.drug.partial_specific_volume_cm3_g;
  const physics::DrugDiffusivity d = physics::drug_diffusivity(p);
  if (radius_m) *radius_m = d.radius_m;
  return sc.drug.diffusivity_m2_s > 0 ? sc.drug.diffusivity_m2_s : d.diffusivity_m2_s;
}

}  // namespace

ScenarioTransport make_scenario_transport(const scenario::Scenario& sc, const EyeModel& eye) {
  ScenarioTransport st;
  const auto& mesh = eye.mesh();
  st.space = std::make_unique<fem::FESpace>(mesh, 1);
  st.velocity_coefficients = eye.coefficients(sc);
  st.diffusivity_m2_s = diffusivity(sc, &st.molecular_radius_m);
  physics::TransportDiscretisation disc;
  disc.outlet_tags = {mesh.boundary_tag("tm_outlet")};
  disc.supg = sc.transport.supg;
  disc.reference_coefficients = st.velocity_coefficients;
  disc.reference_diffusivity_m2_s = st.diffusivity_m2_s;
  st.op = std::make_unique<physics::TransportOperator>(*st.space, *eye.velocity_space, eye.velocity_terms, disc);
  st.outputs = physics::output_functionals(*st.op, {mesh.region_tag("anterior_chamber")},
                                           sc.transport.quadrant_rotation_deg * std::numbers::pi / 180.0);
  return st;
}

double ng_ml_per_mol_m3(const scenario::Scenario& sc) { return sc.drug.molecular_weight_kg_mol * 1e3 * 1e3; }

double time_mean_after_first(std::span<const double> t, std::span<const double> y) {
  double integral = 0, span = 0;
  for (std::size_t i = 2; i < t.size() && i < y.size(); ++i) {
    const double dt = t[i] - t[i - 1];
    integral += 0.5 * dt * (y[i] + y[i - 1]);
    span += dt;
  }
  return span > 0 ? integral / span : 0.0;
}

std::vector<double> transport_output_times(const scenario::Scenario& sc, double t_char_s) {
  const auto& tr = sc.transport;
  const double t_end_s = t_char_s * tr.t_star_end;
  if (!std::isfinite(t_end_s) || !(t_end_s / (tr.n_times - 1) > 0.0)) {  // e.g. 1e308 x 3 overflows
    char buf[200];
    std::snprintf(buf, sizeof buf, "%.6g x %.6g s", tr.t_star_end, t_char_s);
    throw InputError(std::string("the end time transport.t_star_end x t_char = ") + buf +
                     " is not a finite time of positive steps: expected a smaller transport.t_star_end or --timescale-s");
  }
  std::vector<double> times(tr.n_times);
  for (int k = 0; k < tr.n_times; ++k) times[k] = t_end_s * k / (tr.n_times - 1);
  return times;
}

void check_transport_request(const scenario::Scenario& sc, const TransportRequest& r) {
  if (r.route != "injection" && r.route != "implant" && r.route != "lens")
    throw InputError("--route '" + r.route + "': expected injection, implant or lens");
  if (r.timescale_s) {
    if (r.route == "injection")
      throw InputError("--timescale-s: the injection route has no release timescale (t_char = V_AC / Q)");
    if (!(*r.timescale_s > 0.0) || !std::isfinite(*r.timescale_s)) {
      char given[32];
      std::snprintf(given, sizeof given, "%.6g", *r.timescale_s);
      throw InputError("--timescale-s " + std::string(given) + ": expected a positive release timescale in s");
    }
  }
  if (r.route == "lens" && !r.location.empty())
    throw InputError("--location '" + r.location + "': the lens route releases over the whole cornea (no location)");
  if (r.route == "implant" && !r.location.empty()) parse_implant_angle_deg(r.location);
  if (r.route == "injection" && !r.location.empty()) scenario::parse_point_mm(r.location, "--location");
  if (r.conforming_implant && r.route != "implant")
    throw InputError("--conforming-implant applies to the implant route only");
  if (r.conforming_implant && !sc.geometry.with_implant)
    throw InputError("--conforming-implant needs the implant in the mesh (implant.enabled = true)");
  if (r.conforming_implant && !r.location.empty() && parse_implant_angle_deg(r.location) != sc.geometry.implant_angle_deg)
    throw InputError("--location " + r.location + ": the conforming implant sits at implant.angle_deg = " +
                     sc.raw.at("implant.angle_deg") + "; set that key instead");
  if (!(sc.drug.dose_kg > 0.0)) throw InputError("scenario key 'drug.dose_ug': expected a positive dose");
}

namespace {

/// The route's source, eqs. (5)-(7): the bolus c0 (injection), the rod's or the implant
/// region's release (implant), the corneal release (lens); fills the run's parameters.
physics::TransportProblem route_problem(const scenario::Scenario& sc, const EyeModel& eye, const ScenarioTransport& st,
                                        const TransportRequest& request, TransportRunParams& p) {
  const auto& mesh = eye.mesh();
  const auto& tr = sc.transport;
  const physics::TransportOperator& op = *st.op;
  const int ac_tag = mesh.region_tag("anterior_chamber");
  physics::TransportProblem problem;
  problem.velocity_coefficients = st.velocity_coefficients;
  problem.diffusivity_m2_s = p.diffusivity_m2_s;
  problem.form = tr.advection_form == "advective" ? physics::AdvectionForm::advective : physics::AdvectionForm::conservative;
  if (p.route == "injection") {
    p.location_m = request.location.empty() ? tr.injection_location_m : scenario::parse_point_mm(request.location, "--location");
    p.location_text = location_text_mm(p.location_m);
    const fem::PointLocator locator(mesh);
    physics::check_injection_point(
        [&](const Eigen::Vector3d& x) { return locator.region_at(x); },
        ac_tag, p.location_m, tr.injection_radius_m, p.location_text);
    problem.initial_concentration =
        physics::injection_bolus(op, p.location_m, tr.injection_radius_m, p.dose_mol, {ac_tag});  // eq. (7)
    p.t_char_s = st.outputs.ac_volume_m3 / sc.fluid.inflow_m3_s;
  } else if (p.route == "implant") {
    p.timescale_s = request.timescale_s.value_or(tr.implant_timescale_s);
    p.location_deg = request.location.empty() ? sc.geometry.implant_angle_deg : parse_implant_angle_deg(request.location);
    p.location_text = location_text_deg(p.location_deg);
    if (request.conforming_implant) {  // eq. (5)
      problem.releases.push_back(
          physics::region_release(op, {mesh.region_tag("implant")}, p.dose_mol, p.timescale_s));
      p.location_m = eye.geometry.implant_centre_m;
    } else {
      const physics::Rod rod = physics::implant_rod(sc.geometry, p.location_deg);
      physics::check_rod_in_mesh(*st.space, rod, "--location " + p.location_text);
      problem.releases.push_back(physics::implant_release(op, rod, tr.implant_smoothing_m, p.dose_mol, p.timescale_s));
      p.location_m = rod.centre_m;
    }
    p.t_char_s = p.timescale_s;
  } else {  // eq. (6)
    p.timescale_s = request.timescale_s.value_or(tr.lens_timescale_s);
    problem.releases.push_back(
        physics::lens_release(op, {mesh.boundary_tag("cornea")}, p.dose_mol, p.timescale_s).source);
    p.t_char_s = p.timescale_s;
  }
  return problem;
}

/// The output steps nearest to the t* of Figure 3's contour panels.
std::vector<int> contour_steps(const std::vector<double>& times, double t_char_s, const std::vector<double>& t_star) {
  std::vector<int> steps(t_star.size());
  for (std::size_t j = 0; j < t_star.size(); ++j) {
    int best = 0;
    for (int k = 0; k < static_cast<int>(times.size()); ++k)
      if (std::abs(times[k] / t_char_s - t_star[j]) < std::abs(times[best] / t_char_s - t_star[j])) best = k;
    steps[j] = best;
  }
  return steps;
}

/// The run's parameters as the snapshot file's root attributes (io/snapshot_file.hpp).
io::SnapshotMetadata snapshot_metadata(const scenario::Scenario& sc, const EyeModel& eye, const TransportRequest& request,
                                       const TransportRunParams& p, const Eigen::VectorXd& a) {
  const auto& tr = sc.transport;
  io::SnapshotMetadata m;
  m.mesh_checksum = eye.mesh_checksum;
  m.route = p.route;
  m.timescale_s = p.timescale_s;
  m.location_text = p.location_text;
  if (p.route == "implant") m.location_deg = p.location_deg, m.implant_smoothing_m = tr.implant_smoothing_m;
  if (p.route == "injection") m.location_m = p.location_m, m.injection_radius_m = tr.injection_radius_m;
  m.conforming_implant = request.conforming_implant;
  m.dose_mol = p.dose_mol;
  m.dose_kg = p.dose_kg;
  m.ng_ml_per_mol_m3 = ng_ml_per_mol_m3(sc);
  m.diffusivity_m2_s = p.diffusivity_m2_s;
  m.velocity_coefficients.assign(a.data(), a.data() + a.size());
  m.t_char_s = p.t_char_s;
  m.supg = tr.supg;
  m.advection_form = tr.advection_form;
  m.scenario = sc.name;
  m.mesh_preset = sc.mesh_preset;
  m.snapshots = request.write_snapshots;
  return m;
}

}  // namespace

TransportRun run_transport(const scenario::Scenario& sc, const EyeModel& eye, const TransportRequest& request,
                           const std::string& out_dir, const Log& log) {
  check_transport_request(sc, request);
  Stopwatch clock;
  io::ensure_output_dir(out_dir);
  const auto& mesh = eye.mesh();
  const auto& tr = sc.transport;
  TransportRun run;
  TransportRunParams& p = run.params;
  p.route = request.route;
  p.dose_kg = sc.drug.dose_kg;
  p.dose_mol = sc.drug.dose_kg / sc.drug.molecular_weight_kg_mol;
  const double to_ng_ml = ng_ml_per_mol_m3(sc);

  const ScenarioTransport st = make_scenario_transport(sc, eye);
  const physics::TransportOperator& op = *st.op;
  const fem::FESpace& C = *st.space;
  const Eigen::VectorXd& a = st.velocity_coefficients;
  const int ac_tag = mesh.region_tag("anterior_chamber");
  p.diffusivity_m2_s = st.diffusivity_m2_s;
  {
    char msg[160];
    std::snprintf(msg, sizeof msg, "transport, eq. (4): P1, %d dofs, D = %.4g m^2/s", C.n_dofs(), p.diffusivity_m2_s);
    log(msg);
  }
  physics::TransportProblem problem = route_problem(sc, eye, st, request, p);
  const std::vector<double> times = transport_output_times(sc, p.t_char_s);
  run.times_s = times;
  if (request.keep_states) run.states.resize(op.n_dofs(), tr.n_times);

  physics::TransportSolverOptions opt;
  opt.bdf.relative_tolerance = tr.rtol;
  opt.bdf.max_order = tr.bdf_max_order;
  opt.absolute_tolerance = tr.atol;
  opt.reference_mass = p.dose_mol;
  physics::TransportSolver solver(op, std::move(problem), opt);

  // Outputs, written as the states come.
  io::FieldWriter fields(fs::path(out_dir) / "transport", mesh);
  const std::vector<int> field_steps =
      request.write_snapshots ? std::vector<int>{} : contour_steps(times, p.t_char_s, request.field_t_star);
  if (request.write_snapshots || !field_steps.empty()) {
    fields.add_series({"concentration", "mol/m^3", io::FieldLocation::vertices, 1});
    fields.add_series({"concentration_ng_ml", "ng/mL", io::FieldLocation::vertices, 1});
  }
  const fem::PointLocator locator(mesh);
  const std::vector<io::PlaneGrid> planes = midplanes(eye.geometry, sc);
  const std::vector<double> plane_t_star = {0.0, 0.5, 1.0};
  const std::vector<int> plane_step = contour_steps(times, p.t_char_s, plane_t_star);
  double max_balance = 0.0, min_c_rel = 0.0;
  int k = 0;
  const Stopwatch integration_clock;
  auto observe = [&](const physics::TransportState& s) {
    const physics::TransportOutputs o = physics::evaluate_outputs(st.outputs, s.concentration);
    MetricsRow row;
    row.t_s = s.t_s;
    row.t_star = s.t_s / p.t_char_s;
    row.retention = s.in_fluid / p.dose_mol;
    row.cleared = s.cleared / p.dose_mol;
    row.in_source = s.in_sources / p.dose_mol;
    row.mean_ac_ng_ml = o.ac_mean * to_ng_ml;
    for (int q = 0; q < 4; ++q) row.quadrant_ng_ml[q] = o.quadrant_mean[q] * to_ng_ml;
    row.cv = o.cv;
    row.check_finite("transport " + request.route);
    run.metrics.push_back(row);
    max_balance = std::max(max_balance, s.mass_balance_error);
    const double cmax = s.concentration.maxCoeff();
    if (cmax > 0) min_c_rel = std::min(min_c_rel, s.concentration.minCoeff() / cmax);
    if (request.keep_states) run.states.col(k) = s.concentration;
    const Eigen::VectorXd c_ng = s.concentration * to_ng_ml;
    if (request.write_snapshots || std::find(field_steps.begin(), field_steps.end(), k) != field_steps.end()) {
      fields.begin_step(s.t_s);
      fields.write_step("concentration", std::span<const double>(s.concentration.data(), s.concentration.size()));
      fields.write_step("concentration_ng_ml", std::span<const double>(c_ng.data(), c_ng.size()));
    }
    for (std::size_t j = 0; j < plane_step.size(); ++j)
      if (plane_step[j] == k)
        for (io::PlaneGrid grid : planes) {
          char name[64];
          std::snprintf(name, sizeof name, "%s_tstar_%.2f", grid.name.c_str(), plane_t_star[j]);
          grid.name = name;
          write_plane(fields.hdf5(), grid, locator, C, c_ng, "concentration_ng_ml", "ng/mL");
          fields.hdf5().set_attribute(std::string("/planes/") + name, "t_s", s.t_s);
          fields.hdf5().set_attribute(std::string("/planes/") + name, "t_star", s.t_s / p.t_char_s);
        }
    ++k;
    if (k > 1 && (k % std::max(1, tr.n_times / 10) == 0 || k == tr.n_times)) {
      char msg[160];
      std::snprintf(msg, sizeof msg, "t* = %.3f (%d/%d outputs), %ld steps, %.1f s", s.t_s / p.t_char_s, k,
                    tr.n_times, solver.stats().bdf.steps, integration_clock.seconds());
      log(msg);
    }
  };
  {
    char msg[200];
    std::snprintf(msg, sizeof msg, "integrating %s to t* = %g (t_char = %.5g s) with CVODE BDF, rtol %g",
                  p.route.c_str(), tr.t_star_end, p.t_char_s, tr.rtol);
    log(msg);
  }
  solver.solve(times, observe, /*keep_states=*/false);
  const physics::TransportRunStats stats = solver.stats();

  io::write_snapshot_metadata(fields.hdf5(), snapshot_metadata(sc, eye, request, p, a), op.mass());
  std::vector<std::array<double, 11>> columns;
  for (const auto& row : run.metrics) columns.push_back(row.columns());
  io::write_metrics(fields.hdf5(), kMetricsHeader, columns);
  io::CsvWriter csv(fs::path(out_dir) / "metrics.csv", kMetricsHeader, 10);
  for (const auto& row : columns) csv.add_row(std::span<const double>(row.data(), row.size()));

  // Peak of the AC mean and summary.
  std::size_t peak = 0;
  for (std::size_t i = 0; i < run.metrics.size(); ++i)
    if (run.metrics[i].mean_ac_ng_ml > run.metrics[peak].mean_ac_ng_ml) peak = i;
  const physics::PecletSummary pe = op.peclet(a, p.diffusivity_m2_s);
  const Eigen::VectorXd u = op.velocity(a);
  const double u_ac = physics::mean_speed(*eye.velocity_space, u, {ac_tag});
  const double pe_global = u_ac * sc.geometry.chamber_height_m / p.diffusivity_m2_s;
  const MetricsRow& last = run.metrics.back();
  nlohmann::json& j = run.summary;
  j["scenario"] = sc.name;
  j["mesh_preset"] = sc.mesh_preset;
  j["mesh_checksum"] = eye.mesh_checksum;
  j["route"] = p.route;
  j["timescale_s"] = p.timescale_s;
  j["location"] = p.location_text;
  if (p.route == "implant") j["conforming_implant"] = request.conforming_implant;
  j["dose"] = {{"kg", p.dose_kg}, {"ug", p.dose_kg * 1e9}, {"mol", p.dose_mol}};
  j["D_m2_s"] = p.diffusivity_m2_s;
  j["molecular_radius_nm"] = st.molecular_radius_m * 1e9;
  j["D_source"] = sc.drug.diffusivity_m2_s > 0 ? "drug.diffusivity_m2_s" : "Stokes-Einstein";
  j["Pe"] = {{"global", pe_global}, {"definition", "mean AC speed x chamber height / D"},
             {"cell_max", pe.max}, {"cell_mean", pe.mean}, {"cell_fraction_above_1", pe.fraction_above_1}};
  j["t_char_s"] = p.t_char_s;
  j["t_char_definition"] = p.route == "injection" ? "V_AC / Q (anterior-chamber turnover)"
                           : p.route == "implant" ? "1 / gamma (eq. 5)" : "tau (eq. 6)";
  j["velocity_coefficients"] = {a(0), a(1), a(2), a(3)};
  j["peak_mean_ac_ng_ml"] = run.metrics[peak].mean_ac_ng_ml;
  j["time_of_peak_s"] = run.metrics[peak].t_s;
  j["t_star_of_peak"] = run.metrics[peak].t_star;
  j["mass_balance_max_rel_error"] = max_balance;
  j["min_concentration_rel_to_max"] = min_c_rel;
  j["n_dofs"] = op.n_dofs();
  j["n_times"] = tr.n_times;
  j["steps"] = stats.bdf.steps;
  j["newton_iterations"] = stats.bdf.newton_iterations;
  j["factorisations"] = stats.bdf.linear_setups;
  j["integration_s"] = stats.integration_s;
  j["rtol"] = tr.rtol;
  j["atol"] = tr.atol;
  j["supg"] = tr.supg;
  j["advection_form"] = tr.advection_form;
  j["flow_cache"] = eye.source_dir.string();
  j["final"] = {{"retention", last.retention}, {"cleared", last.cleared}, {"in_source", last.in_source}, {"cv", last.cv}};
  j["wall_s"] = clock.seconds();
  j["peak_rss_mb"] = peak_rss_mb();

  fields.commit();
  csv.commit();
  io::write_json_atomic(fs::path(out_dir) / "transport_summary.json", j);
  return run;
}

}  // namespace aqueous::eye
