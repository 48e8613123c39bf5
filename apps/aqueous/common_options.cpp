#include "common_options.hpp"

#include <sys/resource.h>

#include <iostream>

namespace aqueous::app {

void add_scenario_options(CLI::App& cmd, ScenarioOptions& opts, bool out_required) {
  cmd.add_option("--config", opts.config, "scenario: a shipped name (paper, physiological) or a .toml path")
      ->capture_default_str();
  cmd.add_option("--preset", opts.preset, "mesh preset: tiny, coarse, normal, fine, finer (overrides mesh.preset)");
  cmd.add_option("--set", opts.overrides, "override a scenario key, e.g. --set geometry.pupil_radius_mm=2.0")
      ->take_all()->allow_extra_args(false);
  auto* out = cmd.add_option("--out", opts.out_dir, "output folder (created if missing)");
  if (out_required) out->required();
  cmd.add_flag("--quiet,-q", opts.quiet, "no progress messages on stderr");
}

scenario::Scenario ScenarioOptions::load() const {
  std::vector<std::string> all = overrides;
  if (!preset.empty()) all.push_back("mesh.preset=\"" + preset + "\"");
  return scenario::load_scenario(scenario::resolve_scenario_path(config), all);
}

std::function<void(const std::string&)> ScenarioOptions::logger() const {
  if (quiet) return [](const std::string&) {};
  return [](const std::string& msg) { std::cerr << "  " << msg << std::endl; };
}

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace aqueous::app
