#include "common_options.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/eye/eye_model.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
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
  if (quiet)  // --quiet silences progress, not warnings (a damaged cache entry rebuilt)
    return [](const std::string& msg) {
      if (msg.rfind("warning:", 0) == 0) std::cerr << "  " << msg << std::endl;
    };
  return [](const std::string& msg) { std::cerr << "  " << msg << std::endl; };
}

void add_cache_option(CLI::App& cmd, std::string& cache) {
  cmd.add_option("--cache", cache, "cache folder of meshes and flow bases (default $AQUEOUS_CACHE or ~/.cache/aqueous)");
}

std::filesystem::path cache_root(const std::string& cache_option) {
  return cache_option.empty() ? eye::default_cache_root() : std::filesystem::path(cache_option);
}

std::shared_ptr<EnrichmentFlags> add_enrichment_options(CLI::App& cmd, const std::string& what) {
  auto f = std::make_shared<EnrichmentFlags>();
  cmd.add_flag("--enrich-field", f->enrich_field, "injection: " + what + " the field in span(basis, c0) (docs/rom.md)");
  cmd.add_option("--enrichment-vectors", f->vectors, "with --enrich-field: c0 and the next local Krylov vectors")
      ->capture_default_str()
      ->check(CLI::Range(1, 20));
  return f;
}

std::array<double, 2> parse_range(const std::string& text, const std::string& key) {
  const auto colon = text.find(':');
  try {
    if (colon != std::string::npos) {
      std::size_t u1 = 0, u2 = 0;
      const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
      const double lo = std::stod(a, &u1), hi = std::stod(b, &u2);
      if (u1 == a.size() && u2 == b.size() && std::isfinite(lo) && std::isfinite(hi) && lo < hi) return {lo, hi};
    }
  } catch (const std::logic_error&) {
  }
  throw InputError(key + " '" + text + "': expected lo:hi with lo < hi");
}

}  // namespace aqueous::app
