// The restartable study of the paper (see study.hpp).
#include "aqueous/reproduce/study.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/eye/compare_routes.hpp"
#include "aqueous/eye/eye_model.hpp"
#include "aqueous/eye/particle_run.hpp"
#include "aqueous/eye/saccade_run.hpp"
#include "aqueous/eye/steps.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/mesh/mesh_sizing.hpp"
#include "aqueous/reproduce/comparisons.hpp"
#include "aqueous/rom/offline/full_order_setup.hpp"
#include "aqueous/rom/offline/greedy_training.hpp"
#include "aqueous/rom/offline/verification.hpp"
#include "aqueous/rom/online/explore.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <numbers>
#include <set>

namespace aqueous::reproduce {
namespace fs = std::filesystem;

const std::vector<std::string>& step_names() {
  static const std::vector<std::string> names = {"mesh-study", "flow", "routes", "saccade", "particles", "rom"};
  return names;
}

namespace {

bool skipped(const ReproduceOptions& o, const std::string& step) {
  return std::find(o.skip.begin(), o.skip.end(), step) != o.skip.end();
}

scenario::Scenario load(const std::string& config, std::vector<std::string> overrides, const std::string& preset) {
  if (!preset.empty()) overrides.push_back("mesh.preset=\"" + preset + "\"");
  return scenario::load_scenario(scenario::resolve_scenario_path(config), overrides);
}

/// step.json of a step folder, or null.
nlohmann::json read_step(const fs::path& dir) {
  std::ifstream in(dir / "step.json");
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return nullptr;  // a damaged record: the step is redone
  }
}

/// Runs one step unless its step.json says done (and `force` is false). Records done or
/// failed; never throws for a failure of the step itself.
class StepRunner {
 public:
  StepRunner(const Log& log) : log_(log) {}

  nlohmann::json run(const std::string& name, const fs::path& dir, bool force,
                     const std::function<nlohmann::json(const fs::path&)>& body) {
    const nlohmann::json old = read_step(dir);
    if (!force && old.is_object() && old.value("status", "") == "done") {
      log_("reproduce: " + name + ": done earlier (" + (dir / "step.json").string() + "), reused");
      return old;
    }
    rerun_.insert(name);
    log_("reproduce: " + name + " ...");
    const Stopwatch clock;
    nlohmann::json record;
    try {
      io::ensure_output_dir(dir);
      std::error_code ec;
      fs::remove(dir / "step.json", ec);
      nlohmann::json result = body(dir);
      record = {{"status", "done"}, {"wall_s", clock.seconds()}, {"peak_rss_mb", peak_rss_mb()}, {"result", result}};
      char msg[160];
      std::snprintf(msg, sizeof msg, "reproduce: %s done in %.1f s", name.c_str(), clock.seconds());
      log_(msg);
    } catch (const std::exception& e) {
      record = {{"status", "failed"}, {"wall_s", clock.seconds()}, {"error", e.what()}};
      log_("reproduce: " + name + " FAILED: " + e.what());
    }
    try {
      io::ensure_output_dir(dir);
      io::write_json_atomic(dir / "step.json", record);
    } catch (const std::exception& e) {
      log_("reproduce: " + name + ": cannot record the step: " + e.what());
    }
    return record;
  }

  bool rerun(const std::string& name) const { return rerun_.count(name) > 0; }

 private:
  Log log_;
  std::set<std::string> rerun_;
};

// ---- the steps ---------------------------------------------------------------------

/// Table 1 and Figure 2 top: mesh, heat and flow upright in dir/upright, and the flow of
/// the same mesh supine in dir/supine (the flow basis is posture independent, but a run
/// per posture keeps each folder a complete `aqueous flow` output).
nlohmann::json flow_step(const scenario::Scenario& sc, const scenario::Scenario& supine, bool with_supine,
                         const fs::path& dir, const Log& log) {
  nlohmann::json r;
  {
    const std::string up = (dir / "upright").string();
    const auto mesh = eye::run_mesh_step(sc, up, "", log);
    const auto heat = eye::run_heat_step(sc, mesh, up, log);
    const auto flow = eye::run_flow_step(sc, mesh, heat, eye::FlowOptions{}, up, log);
    r["mesh"] = mesh.summary;
    r["heat"] = heat.summary;
    r["upright"] = flow.summary;
  }
  if (with_supine) {
    const std::string down = (dir / "supine").string();
    const auto mesh = eye::run_mesh_step(supine, down, (dir / "upright" / "mesh.msh").string(), log);
    const auto heat = eye::run_heat_step(supine, mesh, down, log);
    const auto flow = eye::run_flow_step(supine, mesh, heat, eye::FlowOptions{}, down, log);
    r["supine"] = flow.summary;
  }
  nlohmann::json geometry;
  for (const auto& [key, value] : sc.raw)
    if (key.rfind("geometry.", 0) == 0) geometry[key.substr(9)] = value;
  r["geometry"] = geometry;
  return r;
}

eye::EyeModel eye_of_flow_step(const scenario::Scenario& sc, const fs::path& flow_dir) {
  const fs::path up = flow_dir / "upright";
  if (!fs::exists(up / "flow.h5"))
    throw SolverError("needs the flow step's outputs (" + (up / "flow.h5").string() + "), which are missing");
  return eye::load_eye(sc, up / "mesh.msh", up / "flow.h5");
}

nlohmann::json routes_step(const scenario::Scenario& sc, const fs::path& flow_dir, const fs::path& dir,
                           const Log& log) {
  const eye::EyeModel eye = eye_of_flow_step(sc, flow_dir);
  return eye::run_compare_routes(sc, eye, /*snapshots=*/false, dir.string(), log);
}

nlohmann::json particles_step(const scenario::Scenario& sc, const fs::path& flow_dir, std::optional<long> n,
                              const fs::path& dir, const Log& log) {
  const eye::EyeModel eye = eye_of_flow_step(sc, flow_dir);
  nlohmann::json r;
  // Stokes-Einstein D_p = k_B T / (3 pi mu d) at the drug's temperature and viscosity (paper §3.4).
  constexpr double kBoltzmann_J_K = 1.380649e-23;
  r["stokes_einstein_diffusivity_m2_s"] =
      kBoltzmann_J_K * sc.drug.temperature_K / (3.0 * std::numbers::pi * sc.drug.viscosity_Pa_s * sc.particles.diameter_m);
  for (const char* route : {"injection", "implant", "lens"}) {
    eye::ParticleRequest req;
    req.route = route;
    req.n_particles = n;
    eye::check_particle_request(sc, req);
    const eye::ParticleRun run = eye::run_particles(sc, eye, req, (dir / route).string(), log);
    r[route] = run.summary;
    // Figure 7's "confined to the inferior region": the time-mean share of the particle
    // density in the inferior quadrants (q3, q4: x < 0, gravity side upright).
    double share = 0.0, n = 0.0;
    for (const auto& row : run.metrics) {
      const auto& q = row.quadrant_per_mm3;
      const double total = q[0] + q[1] + q[2] + q[3];
      if (row.t_star > 0 && total > 0) share += (q[2] + q[3]) / total, n += 1;
    }
    r[route]["inferior_share_time_mean"] = n > 0 ? nlohmann::json(share / n) : nlohmann::json(nullptr);
  }
  return r;
}

/// Figure 2 middle (6 deg: corneal WSS) and Figure 6 (50 deg) on the saccade preset.
nlohmann::json saccade_step(const scenario::Scenario& sc, int steps_per_leg, const fs::path& dir, const Log& log) {
  const std::string flow_dir = (dir / "flow").string();
  const auto mesh = eye::run_mesh_step(sc, flow_dir, "", log);
  const auto heat = eye::run_heat_step(sc, mesh, flow_dir, log);
  const auto flow = eye::run_flow_step(sc, mesh, heat, eye::FlowOptions{}, flow_dir, log);
  nlohmann::json r;
  r["preset"] = sc.mesh_preset;
  for (double amplitude : {6.0, 50.0}) {
    eye::SaccadeOptions s;
    s.amplitude_deg = amplitude;
    s.steps_per_leg = steps_per_leg;
    if (amplitude == 50.0) s.transport = "implant";  // Figure 6: the implant's drug through the saccade
    const std::string name = std::to_string(static_cast<int>(amplitude)) + "deg";
    r[name] = eye::run_saccade_step(sc, mesh, heat, flow, s, (dir / name).string(), log).summary;
  }
  return r;
}

/// The explore grid of a route over its trained range (implant: timescale x angle;
/// lens: timescale; injection: the bolus centre's x and z).
std::string explore_spec(rom::Route route, const rom::TrainSettings& t, const scenario::Scenario& sc) {
  char buf[200];
  if (route == rom::Route::implant)
    std::snprintf(buf, sizeof buf, "timescale_s=%g:%g:40:log,location=%g:%g:25", t.implant_timescale_s[0],
                  t.implant_timescale_s[1], t.implant_angle_deg[0], t.implant_angle_deg[1]);
  else if (route == rom::Route::lens)
    std::snprintf(buf, sizeof buf, "timescale_s=%g:%g:60:log", t.lens_timescale_s[0], t.lens_timescale_s[1]);
  else {
    const double r_mm = 0.5 * sc.geometry.pupil_radius_m * 1e3;  // a box inside the chamber around the axis
    std::snprintf(buf, sizeof buf, "x_mm=%g:%g:25,y_mm=%g:%g:25", -r_mm, r_mm, -r_mm, r_mm);
  }
  return buf;
}

nlohmann::json rom_step(const scenario::Scenario& sc, const ReproduceOptions& o, const fs::path& dir, const Log& log) {
  const fs::path cache = o.cache_root.empty() ? eye::default_cache_root() : o.cache_root;
  const rom::FullOrderSetup fo = rom::make_full_order_setup(sc, cache, log);
  rom::TrainSettings t;
  t.routes = o.rom_routes;
  t.work_dir = dir / "runs";
  rom::check_train_settings(t);
  const fs::path rom_path = dir / "rom.h5";
  nlohmann::json r;
  rom::ReducedModel model;
  {
    const Stopwatch clock;
    nlohmann::json report;
    model = rom::train_reduced_model(sc, fo, t, log, report);
    report["wall_s"] = clock.seconds();
    report["peak_rss_mb"] = peak_rss_mb();
    report["scenario"] = sc.name;
    report["mesh_preset"] = sc.mesh_preset;
    report["work_dir"] = t.work_dir.string();
    rom::write_trained_model(rom_path, model, report);
    r["train"] = report;
  }
  rom::VerifySettings v;
  v.samples = o.verify_samples;
  v.runs_dir = dir / "verify" / "runs";
  r["verify"] = rom::write_verify_files(rom::verify_reduced_model(sc, fo, model, v, log), rom_path.string(),
                                        dir / "verify");
  for (const auto& name : o.rom_routes) {
    const rom::Route route = rom::route_from_string(name, "rom route");
    const auto axes = rom::parse_grid(explore_spec(route, t, sc), route, "explore grid");
    const rom::ExploreResult ex = rom::explore_grid(sc, model, route, axes);
    r["explore"][name] = rom::write_explore_files(ex, model, route, rom_path.string(), 1.0, dir / ("explore_" + name));
  }
  return r;
}

}  // namespace

std::vector<std::string> mesh_study_presets(const ReproduceOptions& o, const std::string& preset) {
  if (!o.mesh_study_presets.empty()) return o.mesh_study_presets;
  const std::vector<std::string> ladder = {"coarse", "normal", "fine"};
  const auto it = std::find(ladder.begin(), ladder.end(), preset);
  if (it == ladder.end()) return {preset};
  const auto last = std::max(it, ladder.begin() + 1);  // at least two presets: the first difference
  return std::vector<std::string>(ladder.begin(), last + 1);
}

void check_options(const ReproduceOptions& o) {
  if (o.out_dir.empty()) throw InputError("--out: expected an output folder");
  if (std::error_code ec; fs::exists(o.out_dir, ec) && !fs::is_directory(o.out_dir, ec))
    throw InputError("--out " + o.out_dir + ": is a file; expected an output folder");
  for (const auto& s : o.skip)
    if (std::find(step_names().begin(), step_names().end(), s) == step_names().end()) {
      std::string list;
      for (const auto& n : step_names()) list += (list.empty() ? "" : ", ") + n;
      throw InputError("--skip '" + s + "': unknown step; expected some of " + list);
    }
  for (const auto& a : o.also) {
    try {
      (void)load(a, o.overrides, o.preset);
    } catch (const InputError& e) {
      throw InputError("--also '" + a + "': " + e.what());
    }
  }
  const scenario::Scenario sc = load(o.config, o.overrides, o.preset);
  for (const auto& p : mesh_study_presets(o, sc.mesh_preset)) (void)mesh::mesh_preset(p);
  if (!o.saccade_preset.empty()) (void)mesh::mesh_preset(o.saccade_preset);
  if (o.particles && *o.particles < 1)
    throw InputError("--particles " + std::to_string(*o.particles) + ": expected a positive number of particles");
  if (o.verify_samples < 1)
    throw InputError("--verify-samples " + std::to_string(o.verify_samples) + ": expected at least 1");
  if (o.saccade_steps_per_leg != 0 && o.saccade_steps_per_leg < 20)
    throw InputError("--saccade-steps-per-leg " + std::to_string(o.saccade_steps_per_leg) + ": expected at least 20");
  if (o.rom_routes.empty()) throw InputError("--rom-routes: names no route");
  for (const auto& r : o.rom_routes) (void)rom::route_from_string(r, "--rom-routes");
}

nlohmann::json run_reproduce(const ReproduceOptions& o, const Log& log) {
  check_options(o);
  const fs::path out = o.out_dir;
  io::ensure_output_dir(out);
  const scenario::Scenario sc = load(o.config, o.overrides, o.preset);
  std::vector<std::string> supine_overrides = o.overrides;
  supine_overrides.push_back("fluid.posture=\"supine\"");
  const scenario::Scenario supine = load(o.config, supine_overrides, o.preset);
  // Saccades on the study's mesh up to coarse: one direct factorisation per time step takes
  // ~5 min and 3.4 GB for both saccades on coarse, and grows faster than the mesh
  // (docs/model.md A41).
  const std::string saccade_preset = !o.saccade_preset.empty() ? o.saccade_preset
                                     : sc.mesh_preset == "tiny"  ? "tiny"
                                                                 : "coarse";

  StepRunner steps(log);
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["mesh_preset"] = sc.mesh_preset;
  j["overrides"] = o.overrides;
  j["skip"] = o.skip;
  j["also"] = o.also;
  j["saccade_preset"] = saccade_preset;
  j["saccade_steps_per_leg"] = o.saccade_steps_per_leg;
  nlohmann::json records;

  auto record_skip = [&](const std::string& name) {
    records[name] = {{"status", "skipped"}, {"reason", "--skip " + name}};
  };
  if (skipped(o, "mesh-study"))
    record_skip("mesh-study");
  else {
    const auto presets = mesh_study_presets(o, sc.mesh_preset);
    j["mesh_study_presets"] = presets;
    const eye::MeshStudyRunner runner =
        o.mesh_study_runner ? o.mesh_study_runner : eye::in_process_mesh_study_runner(o.config, o.overrides, log);
    records["mesh-study"] = steps.run("mesh-study", out / "mesh-study", false, [&](const fs::path& d) {
      return eye::run_mesh_study(sc, presets, o.overrides, d.string(), runner, log);
    });
  }
  if (skipped(o, "flow"))
    record_skip("flow");
  else
    records["flow"] = steps.run("flow", out / "flow", false,
                                [&](const fs::path& d) { return flow_step(sc, supine, true, d, log); });
  const bool flow_rerun = steps.rerun("flow");
  if (skipped(o, "routes"))
    record_skip("routes");
  else
    records["routes"] = steps.run("routes", out / "routes", flow_rerun,
                                  [&](const fs::path& d) { return routes_step(sc, out / "flow", d, log); });
  if (skipped(o, "saccade"))
    record_skip("saccade");
  else {
    const scenario::Scenario ss = load(o.config, o.overrides, saccade_preset);
    records["saccade"] =
        steps.run("saccade", out / "saccade", false, [&](const fs::path& d) { return saccade_step(ss, o.saccade_steps_per_leg, d, log); });
  }
  if (skipped(o, "particles"))
    record_skip("particles");
  else
    records["particles"] = steps.run("particles", out / "particles", flow_rerun, [&](const fs::path& d) {
      return particles_step(sc, out / "flow", o.particles, d, log);
    });
  if (skipped(o, "rom"))
    record_skip("rom");
  else
    records["rom"] = steps.run("rom", out / "rom", false, [&](const fs::path& d) { return rom_step(sc, o, d, log); });

  // The diagnostic scenarios: the steps whose conclusions depend on the flow speed.
  nlohmann::json also;
  for (const auto& name : o.also) {
    const scenario::Scenario a = load(name, o.overrides, o.preset);
    const fs::path base = out / "also" / a.name;
    nlohmann::json rec;
    rec["flow"] = steps.run(a.name + "/flow", base / "flow", false,
                            [&](const fs::path& d) { return flow_step(a, a, false, d, log); });
    const bool again = steps.rerun(a.name + "/flow");
    rec["routes"] = steps.run(a.name + "/routes", base / "routes", again,
                              [&](const fs::path& d) { return routes_step(a, base / "flow", d, log); });
    if (!skipped(o, "particles"))
      rec["particles"] = steps.run(a.name + "/particles", base / "particles", again, [&](const fs::path& d) {
        return particles_step(a, base / "flow", o.particles, d, log);
      });
    also[a.name] = rec;
  }

  // The steps table: each step's record without its result.
  auto step_status = [](const nlohmann::json& rec) {
    nlohmann::json st = {{"status", rec.value("status", "")}};
    for (const char* k : {"wall_s", "error", "reason"})
      if (rec.contains(k)) st[k] = rec[k];
    return st;
  };
  nlohmann::json status;
  for (const auto& [name, rec] : records.items()) status[name] = step_status(rec);
  for (const auto& [scenario_name, rec] : also.items())
    for (const auto& [name, r] : rec.items()) status["also/" + scenario_name + "/" + name] = step_status(r);
  j["steps"] = status;
  j["comparisons"] = paper_comparisons(records, also);
  if (!also.empty()) j["flow_speed_dependence"] = flow_speed_dependence(records, also);
  j["peak_rss_mb"] = peak_rss_mb();
  io::write_json_atomic(out / "reproduce.json", j);
  return j;
}

}  // namespace aqueous::reproduce
