// aqueous reproduce: every table and figure of the paper beside ours, with a report
// (reproduce::run_reproduce, scripts/figures.py, reproduce::write_report).
#include "aqueous/common/error.hpp"
#include "child_process.hpp"
#include "common_options.hpp"
#include "figure_process.hpp"
#include "aqueous/reproduce/report.hpp"
#include "aqueous/reproduce/study.hpp"

#include <cstdio>
#include <memory>
#include <optional>

namespace aqueous::app {

Command add_reproduce_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("reproduce", "the paper end to end: every table and figure beside ours, with a report");
  auto opts = std::make_shared<ScenarioOptions>();
  auto o = std::make_shared<reproduce::ReproduceOptions>();
  auto skip = std::make_shared<std::string>(), also = std::make_shared<std::string>();
  auto presets = std::make_shared<std::string>(), rom_routes = std::make_shared<std::string>("implant,lens");
  auto particles = std::make_shared<std::optional<long>>();
  auto cache = std::make_shared<std::string>();
  auto no_figures = std::make_shared<bool>(false);
  add_scenario_options(*cmd, *opts);
  std::string steps;
  for (const auto& s : reproduce::step_names()) steps += (steps.empty() ? "" : ",") + s;
  cmd->add_option("--skip", *skip, "comma-separated steps not to run: " + steps);
  cmd->add_option("--also", *also,
                  "comma-separated diagnostic scenarios run beside (flow, routes, particles), e.g. paper-slow-flow");
  cmd->add_option("--particles", *particles, "nanocarriers per route (default: the scenario's particles.n_particles)");
  cmd->add_option("--mesh-study-presets", *presets,
                  "presets of the mesh study (default: coarse,normal[,fine] up to the preset; tiny alone)");
  cmd->add_option("--saccade-preset", o->saccade_preset, "mesh of the saccade runs (default: the preset, at most coarse)");
  cmd->add_option("--saccade-steps-per-leg", o->saccade_steps_per_leg,
                  "time steps per saccade leg (default: the scenario's saccade.steps_per_leg; at least 20)");
  cmd->add_option("--rom-routes", *rom_routes, "routes of the reduced models (the injection trains ~30 min on coarse)")
      ->capture_default_str();
  cmd->add_option("--verify-samples", o->verify_samples, "unseen points per route for verify")->capture_default_str();
  cmd->add_flag("--no-figures", *no_figures, "do not draw the figures (scripts/figures.py); the report lists them as missing");
  add_cache_option(*cmd, *cache);
  cmd->footer(
      "--preset defaults to coarse (the whole study on 2 cores in well under an hour); fine is the paper's mesh.\n"
      "Steps (each in DIR/<step>/, recorded in DIR/<step>/step.json; a rerun skips the steps that are done, so a\n"
      "killed run restarts where it stopped and deleting a step's folder redoes that step):\n"
      "  mesh-study  Table 2     flow       Table 1, Figure 2 top (upright, supine)\n"
      "  routes      Figures 3-5, Figure 2 bottom (Shen 2020)\n"
      "  saccade     Figure 2 middle (6 deg corneal WSS), Figure 6 (50 deg)\n"
      "  particles   Figures 7-8   rom   train, verify on unseen points, one explore map per route\n"
      "Writes DIR/report.md, DIR/report.html (self-contained), DIR/reproduce.json (every comparison with its paper\n"
      "counterpart) and DIR/figures/fig2_flow.png ... fig8_particle_cv.png, table1_geometry.csv, table2_mesh_study.csv.\n"
      "Exit code 1 if a step failed (the report says which and why), 2 for bad options.\n"
      "Example: aqueous reproduce --config paper --preset coarse --also paper-slow-flow --out out/reproduce\n"
      "Smoke:   aqueous reproduce --config paper --preset tiny --particles 500 --verify-samples 3 --saccade-steps-per-leg 20 --out out/reproduce-tiny");
  return {cmd, [=]() {
            o->config = opts->config;
            o->preset = opts->preset.empty() ? "coarse" : opts->preset;
            o->overrides = opts->overrides;
            o->out_dir = opts->out_dir;
            o->skip = split_comma_list(*skip);
            o->also = split_comma_list(*also);
            o->mesh_study_presets = split_comma_list(*presets);
            o->rom_routes = split_comma_list(*rom_routes);
            o->particles = *particles;
            o->cache_root = cache_root(*cache);
            o->mesh_study_runner = child_mesh_study_runner(opts->config, opts->overrides, opts->quiet);
            reproduce::check_options(*o);
            const auto log = opts->logger();
            const Stopwatch clock;
            const nlohmann::json j = reproduce::run_reproduce(*o, log);
            if (!*no_figures) draw_figures(opts->out_dir, "reproduce");
            reproduce::write_report(opts->out_dir);
            int failed = 0, ok = 0;
            std::string failures;
            for (const auto& [name, s] : j["steps"].items()) {
              if (s["status"] == "failed") ++failed, failures += " " + name;
              if (s["status"] == "done") ++ok;
            }
            long checks = 0, passed = 0;
            for (const auto& c : j["comparisons"])
              if (c["check"].is_boolean()) ++checks, passed += c["check"].get<bool>();
            std::printf("reproduce: %d steps done, %d failed%s; %zu comparisons, %ld of %ld checkable claims hold; %.1f s\n",
                        ok, failed, failed ? (" (" + failures.substr(1) + ")").c_str() : "", j["comparisons"].size(),
                        passed, checks, clock.seconds());
            std::printf("  wrote %s/report.html, report.md, reproduce.json and figures/\n", opts->out_dir.c_str());
            return failed ? 1 : 0;
          }};
}

}  // namespace aqueous::app
