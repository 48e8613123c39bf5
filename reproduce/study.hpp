#pragma once
// The paper, reproduced: every table and figure of Begum et al. (../shared/paper.md)
// computed by our full order and reduced models, as a sequence of restartable steps.
//
//   mesh-study  Table 2: the steady flow on the preset ladder (eye/mesh_study.hpp)
//   flow        Table 1, Figure 2 top: mesh, heat (eq. 3), flow (eqs. 1-2) upright and supine
//   routes      Figures 3-5 and Figure 2 bottom (Shen 2020): the three routes, eqs. (4)-(7)
//   saccade     Figure 2 middle (6 deg: corneal WSS) and Figure 6 (50 deg), eqs. (8)-(10)
//   particles   Figures 7-8: nanocarriers of the three routes
//   rom         the reduced models: train, verify on unseen points, one explore map per route
// and, for each diagnostic scenario of `also` (e.g. paper-slow-flow), flow + routes
// (+ particles) under also/<name>/, so that the report shows which conclusions depend on
// the flow speed.
//
// Restart: a step writes <out>/<step>/step.json last (status, wall time, result); a rerun
// skips a step whose step.json says "done" and redoes the others, so a killed run goes on
// where it stopped and deleting a step's folder redoes only that step (and the steps that
// read its outputs: routes and particles read flow/). A step that fails records
// status "failed" and its message; the others still run. reproduce.json holds every
// step's status and every comparison with the paper (comparisons.hpp).
#include "aqueous/common/progress.hpp"
#include "aqueous/eye/mesh_study.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace aqueous::reproduce {

/// The steps, in the order they run (the names of --skip).
const std::vector<std::string>& step_names();

struct ReproduceOptions {
  std::string config = "paper";              ///< shipped scenario name or a .toml path
  std::string preset;                        ///< mesh preset of the study (empty: the scenario's)
  std::vector<std::string> overrides;        ///< key=value for every step
  std::string out_dir;
  std::vector<std::string> skip;             ///< step names not to run
  std::vector<std::string> also;             ///< diagnostic scenarios run beside (shipped names or paths)
  std::vector<std::string> mesh_study_presets;  ///< empty: the ladder coarse, normal, fine up to max(preset, normal); tiny alone
  std::optional<long> particles;             ///< per route (empty: the scenario's particles.n_particles)
  std::string saccade_preset;                ///< mesh of the saccade runs (empty: the preset, at most coarse)
  int saccade_steps_per_leg = 0;             ///< > 0 overrides saccade.steps_per_leg (>= 20)
  std::vector<std::string> rom_routes = {"implant", "lens"};  ///< routes of the reduced models
  int verify_samples = 20;                   ///< unseen points per route
  std::filesystem::path cache_root;          ///< eye cache of the rom step (empty: eye::default_cache_root())
  eye::MeshStudyRunner mesh_study_runner;    ///< empty: in process
};

/// Checks names and folders before any work.
/// @throws InputError for an unknown step in skip, an `also` scenario that does not load,
///         an out_dir that is a file, an unknown preset, a non-positive particle count or
///         verify_samples, an unknown ROM route
void check_options(const ReproduceOptions& options);

/// The mesh-study presets of the options (see ReproduceOptions::mesh_study_presets).
std::vector<std::string> mesh_study_presets(const ReproduceOptions& options, const std::string& preset);

/// Runs the steps not skipped (and not done already) and writes <out>/reproduce.json:
/// {"steps": {name: {status, wall_s, error?}}, "comparisons": [...], "also": {...}, ...}.
/// Returns that JSON. A failed step does not throw; bad options do (check_options).
nlohmann::json run_reproduce(const ReproduceOptions& options, const Log& log);

}  // namespace aqueous::reproduce
