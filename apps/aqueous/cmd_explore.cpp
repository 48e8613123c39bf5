// aqueous explore: a reduced model over a grid of release timescale x source location
// (rom/online/explore.hpp), each point with its outputs and estimated errors; CSV + heat maps.
#include "aqueous/common/error.hpp"
#include "common_options.hpp"
#include "figure_process.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/rom/online/explore.hpp"
#include "aqueous/rom/online/scenario_query.hpp"
#include "aqueous/rom/storage/rom_file.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

namespace aqueous::app {

Command add_explore_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("explore", "evaluate a reduced model over a parameter grid: CSV + heat maps with error estimates");
  auto opts = std::make_shared<ScenarioOptions>();
  auto rom_path = std::make_shared<std::string>();
  auto route_name = std::make_shared<std::string>("implant");
  auto grid = std::make_shared<std::string>();
  auto target = std::make_shared<double>(1.0);
  auto no_figures = std::make_shared<bool>(false);
  auto outputs_only = std::make_shared<bool>(false);
  add_scenario_options(*cmd, *opts);
  cmd->add_option("--rom", *rom_path, "ROM file written by aqueous train")->required();
  cmd->add_option("--route", *route_name, "delivery route")->capture_default_str();
  cmd->add_option("--grid", *grid, "axes name=lo:hi:n[:log], e.g. \"timescale_s=1e6:1e8:40:log,location=-60:60:25\"")
      ->required();
  cmd->add_option("--target-ng-ml", *target, "concentration whose time above it is reported [ng/mL]")->capture_default_str();
  cmd->add_flag("--no-figures", *no_figures, "do not call scripts/figures.py for the heat maps");
  cmd->add_flag("--outputs-only", *outputs_only,
                "the outputs and their bounds only: the injection (output adjoint) skips the field; estimate_rel_l2 is NaN");
  cmd->footer(
      "Writes DIR/explore.csv (one row per grid point: parameters, cv_time_mean, peak_mean_ac_ng_ml, t_star_of_peak,\n"
      "time_above_target_s, retention_max, estimated relative L2 field error and max retention error, warnings)\n"
      "and DIR/explore.json; heat maps DIR/figures/explore_*.png via /usr/bin/python3 scripts/figures.py DIR.\n"
      "Example: aqueous explore --rom out/rom.h5 --route implant --grid \"timescale_s=1e6:1e8:40:log,location=-60:60:25\" --out out/explore");
  return {cmd, [=]() {
            const rom::Route route = rom::route_from_string(*route_name, "--route");
            const rom::ReducedModel model = rom::read_rom_file(*rom_path, "", {route});
            (void)model.route(route);  // throws, naming the file, if it holds no model of the route
            const auto axes = rom::parse_grid(*grid, route, "--grid");
            if (!std::isfinite(*target) || *target < 0.0)
              throw InputError("--target-ng-ml " + std::to_string(*target) + ": expected a finite concentration >= 0");
            const auto sc = opts->load();
            for (const auto& w : rom::check_eye_inputs(model.trained_eye_inputs, sc, rom::given_keys(opts->overrides, opts->preset)))
              std::fprintf(stderr, "aqueous explore: warning: %s\n", w.c_str());
            io::ensure_output_dir(opts->out_dir);
            std::optional<FigureProcess> figures;  // loads matplotlib while the points are computed
            if (!*no_figures) figures.emplace(opts->out_dir, "explore");
            const rom::ExploreResult ex =
                rom::explore_grid(sc, model, route, axes, {.target_ng_ml = *target, .outputs_only = *outputs_only});
            rom::write_explore_files(ex, model, route, *rom_path, *target, std::filesystem::path(opts->out_dir));
            const long n_points = static_cast<long>(ex.points.size());
            std::printf("explore %s: %ld points in %.2f s (%.3f ms per point, %d threads), %ld outside the trained range, %ld invalid\n",
                        route_name->c_str(), n_points, ex.wall_s, ex.wall_s / n_points * 1e3 * ex.threads, ex.threads,
                        ex.points_with_warnings, ex.points_invalid);
            std::printf("  wrote %s/explore.csv and explore.json\n", opts->out_dir.c_str());
            if (figures) figures->draw();
            return 0;
          }};
}

}  // namespace aqueous::app
