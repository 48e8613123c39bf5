// aqueous compare-routes: the three delivery routes with equal dose (Figures 3-5).
#include "aqueous/common/error.hpp"
#include "common_options.hpp"
#include "aqueous/eye/compare_routes.hpp"

#include <cstdio>

namespace aqueous::app {

Command add_compare_routes_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("compare-routes", "injection, implant and lens with equal dose: retention and CV vs t* (Figures 3-5)");
  auto opts = std::make_shared<ScenarioOptions>();
  auto cache = std::make_shared<std::string>();
  auto snapshots = std::make_shared<bool>(false);
  add_scenario_options(*cmd, *opts);
  add_cache_option(*cmd, *cache);
  cmd->add_flag("--snapshots", *snapshots, "also store c at every output time in each route's transport.h5");
  cmd->footer(
      "Runs the three routes of aqueous transport with the scenario's defaults (transport.*, implant.angle_deg)\n"
      "into DIR/injection, DIR/implant, DIR/lens, then writes DIR/compare_routes.csv (t*, retention, CV and\n"
      "AC mean per route) and DIR/compare_routes.json (key numbers and the paper's rankings checked).\n"
      "Figures: /usr/bin/python3 scripts/figures.py DIR\n"
      "Example: aqueous compare-routes --config paper --preset coarse --out out/routes");
  return {cmd, [=]() {
            const auto sc = opts->load();
            const auto log = opts->logger();
            const eye::EyeModel eye =
                eye::load_or_build_eye(sc, cache_root(*cache), log);
            const auto j = eye::run_compare_routes(sc, eye, *snapshots, opts->out_dir, log);
            std::printf("compare-routes (%s, preset %s, dose %.3g ug):\n", sc.name.c_str(), sc.mesh_preset.c_str(),
                        j["dose_ug"].get<double>());
            std::printf("  %-10s %12s %12s %14s %14s %12s\n", "route", "CV mean", "CV(t*=1)", "retention max",
                        "at t*", "ret.(t*=2)");
            for (const char* r : {"injection", "implant", "lens"}) {
              const auto& x = j["routes"][r];
              std::printf("  %-10s %12.4f %12.4f %14.4g %14.3f %12.4g\n", r, x["cv_time_mean"].get<double>(),
                          x["cv_at_t_star"]["1"].get<double>(), x["retention_max"].get<double>(),
                          x["t_star_of_retention_max"].get<double>(), x["retention_at_t_star"]["2"].get<double>());
            }
            const auto& c = j["paper_checks"];
            std::printf("  paper: CV lens < injection < implant: %s; injection highest at t*=0 then decays: %s;\n"
                        "         lens early maximum then declines: %s; implant a small fraction: %s\n",
                        c["cv_lens_lt_injection_lt_implant"].get<bool>() ? "agrees" : "DIFFERS",
                        c["injection_highest_at_t0_then_decays"].get<bool>() ? "agrees" : "DIFFERS",
                        c["lens_early_maximum_then_declines"].get<bool>() ? "agrees" : "DIFFERS",
                        c["implant_small_fraction"].get<bool>() ? "agrees" : "DIFFERS");
            std::printf("  wrote %s/compare_routes.csv, compare_routes.json and the three route folders\n",
                        opts->out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
