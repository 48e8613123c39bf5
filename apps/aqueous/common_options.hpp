#pragma once
// Options shared by the subcommands (scenario, cache, ROM enrichment, ranges) and the
// subcommand registry. The library does the work (fullorder/eye, rom/); these turn
// options into its plain inputs.
#include "aqueous/common/progress.hpp"
#include "aqueous/rom/online/route_evaluator.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <CLI/CLI.hpp>

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace aqueous::app {

struct ScenarioOptions {
  std::string config = "paper";            ///< shipped scenario name or a path
  std::string preset;                      ///< overrides mesh.preset when set
  std::vector<std::string> overrides;      ///< --set key=value
  std::string out_dir;
  bool quiet = false;

  /// Loads the scenario with the overrides (and --preset) applied.
  scenario::Scenario load() const;
  /// Progress sink for library code: stderr; with --quiet only the lines starting "warning:".
  std::function<void(const std::string&)> logger() const;
};

/// Adds --config, --preset, --set, --out (required if out_required) and --quiet.
void add_scenario_options(CLI::App& cmd, ScenarioOptions& opts, bool out_required = true);

/// The --cache option of every command that builds or reads the eye cache, and its value
/// (an empty option: eye::default_cache_root()).
void add_cache_option(CLI::App& cmd, std::string& cache);
std::filesystem::path cache_root(const std::string& cache_option);

/// --enrich-field and the enrichment vectors (query, verify, bench rom; rom/injection_enrichment.hpp).
struct EnrichmentFlags {
  bool enrich_field = false;
  int vectors = 1;
  void apply(rom::Query& q) const { q.enrich_field = enrich_field, q.enrichment_vectors = vectors; }
};
/// Adds --enrich-field and --enrichment-vectors; `what` completes the flag's help.
std::shared_ptr<EnrichmentFlags> add_enrichment_options(CLI::App& cmd, const std::string& what);

/// "lo:hi" -> {lo, hi}. @throws InputError naming key.
std::array<double, 2> parse_range(const std::string& text, const std::string& key);

/// A subcommand: its parser and what to run once parsed (returns exit code).
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_mesh_command(CLI::App& root);
Command add_heat_command(CLI::App& root);
Command add_flow_command(CLI::App& root);
Command add_run_command(CLI::App& root);
Command add_bench_command(CLI::App& root);
Command add_mesh_study_command(CLI::App& root);
Command add_transport_command(CLI::App& root);
Command add_compare_routes_command(CLI::App& root);
Command add_train_command(CLI::App& root);
Command add_query_command(CLI::App& root);
Command add_saccade_command(CLI::App& root);
Command add_explore_command(CLI::App& root);
Command add_verify_command(CLI::App& root);
Command add_particles_command(CLI::App& root);
Command add_reproduce_command(CLI::App& root);

}  // namespace aqueous::app
