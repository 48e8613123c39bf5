// aqueous verify: accuracy of a reduced model against the full order at parameters it
// was not trained on (rom/offline/verification.hpp); writes verify.csv and verify.json.
#include "child_process.hpp"
#include "aqueous/common/error.hpp"
#include "common_options.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/rom/offline/full_order_setup.hpp"
#include "aqueous/rom/offline/verification.hpp"
#include "aqueous/rom/storage/rom_file.hpp"

#include <cstdio>

namespace aqueous::app {

Command add_verify_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("verify", "ROM vs full order at unseen parameters: true errors, estimates, effectivities, speed-up");
  auto opts = std::make_shared<ScenarioOptions>();
  auto rom_path = std::make_shared<std::string>();
  auto routes = std::make_shared<std::string>();
  auto samples = std::make_shared<int>(20);
  auto seed = std::make_shared<unsigned>(1);
  auto cache = std::make_shared<std::string>();
  add_scenario_options(*cmd, *opts);
  cmd->add_option("--rom", *rom_path, "ROM file written by aqueous train")->required();
  cmd->add_option("--samples", *samples, "parameter points per route")->capture_default_str();
  cmd->add_option("--seed", *seed, "random seed of the samples")->capture_default_str();
  const auto enrichment = add_enrichment_options(*cmd, "verify");
  cmd->add_option("--routes", *routes, "routes to verify (default: all in the ROM file)");
  add_cache_option(*cmd, *cache);
  cmd->footer(
      "Use the scenario and preset the ROM was trained with (the mesh checksum is checked). Writes DIR/verify.csv\n"
      "(one row per sample) and DIR/verify.json (per route: max errors, effectivity range, the accuracy and speed targets).\n"
      "Example: aqueous verify --rom out/rom.h5 --config paper --preset coarse --samples 20 --seed 1 --out out/verify");
  return {cmd, [=]() {
            if (*samples < 1) throw InputError("--samples must be at least 1");
            const auto sc = opts->load();
            const auto log = opts->logger();
            const rom::FullOrderSetup fo = rom::make_full_order_setup(sc, cache_root(*cache), log);
            const rom::ReducedModel model = rom::read_rom_file(*rom_path, fo.eye.mesh_checksum);
            rom::VerifySettings settings;
            settings.routes = split_comma_list(*routes);
            settings.samples = *samples;
            settings.seed = *seed;
            settings.enrich_field = enrichment->enrich_field;
            settings.enrichment_vectors = enrichment->vectors;
            settings.runs_dir = std::filesystem::path(opts->out_dir) / "runs";
            io::ensure_output_dir(opts->out_dir);
            const rom::VerifyReport report = rom::verify_reduced_model(sc, fo, model, settings, log);
            const nlohmann::json summary =
                rom::write_verify_files(report, *rom_path, std::filesystem::path(opts->out_dir));
            std::printf("%-10s %5s %10s %10s %10s %15s %10s %10s %10s\n", "route", "rank", "max relL2", "max |ret|",
                        "max |CV|", "effectivity", "ROM ms(est)", "speed-up", "cold ms");
            for (const auto& [route, x] : summary["routes"].items())
              std::printf("%-10s %5d %10.2e %10.2e %10.2e %7.2f-%-7.2f %10.3f %10.3g %10.3f\n", route.c_str(),
                          x["rank"].get<int>(), x["max_true_rel_l2"].get<double>(),
                          x["max_abs_retention_error"].get<double>(), x["max_abs_cv_error"].get<double>(),
                          x["effectivity_min"].get<double>(), x["effectivity_max"].get<double>(),
                          x["max_rom_ms"].get<double>(), x["min_speed_up"].get<double>(),
                          x["max_rom_ms_first"].get<double>());
            std::printf("verify: wrote %s/verify.csv and verify.json\n", opts->out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
