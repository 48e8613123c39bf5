// aqueous run: a scenario end to end: mesh, heat (eq. 3), flow (eqs. 1-2) and
// the three delivery routes with equal dose (eqs. 4-7, Figures 3-5).
#include "aqueous/common/error.hpp"
#include "common_options.hpp"
#include "aqueous/eye/compare_routes.hpp"
#include "aqueous/eye/eye_model.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/eye/steps.hpp"
#include "reports.hpp"

#include <cstdio>
#include <filesystem>

namespace aqueous::app {

Command add_run_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("run", "run a scenario end to end: mesh, steady heat, steady flow, the three delivery routes");
  auto opts = std::make_shared<ScenarioOptions>();
  add_scenario_options(*cmd, *opts);
  cmd->footer(
      "Writes into DIR: mesh.msh, mesh_summary.json, heat.h5/.xdmf, heat_summary.json,\n"
      "flow.h5/.xdmf, flow_summary.json, routes/ (aqueous compare-routes on this mesh and flow:\n"
      "routes/{injection,implant,lens}/, compare_routes.csv/.json), run_summary.json.\n"
      "Figures: /usr/bin/python3 scripts/figures.py DIR\n"
      "Example: aqueous run --config paper --preset tiny --out out/run-tiny");
  return {cmd, [opts]() {
            Stopwatch clock;
            const auto sc = opts->load();
            const auto log = opts->logger();
            std::printf("aqueous run: scenario '%s' (%s), mesh preset '%s'\n", sc.name.c_str(), sc.files.back().c_str(),
                        sc.mesh_preset.c_str());
            nlohmann::json summary = {{"scenario", sc.name}, {"scenario_files", sc.files}, {"parameters", sc.raw}};
            {  // the flow's factorisation is freed before the transport runs
              const auto mesh = eye::run_mesh_step(sc, opts->out_dir, "", log);
              print_mesh_report(mesh);
              const auto heat = eye::run_heat_step(sc, mesh, opts->out_dir, log);
              print_heat_report(heat);
              const auto flow = eye::run_flow_step(sc, mesh, heat, eye::FlowOptions{}, opts->out_dir, log);
              print_flow_report(flow);
              summary["mesh"] = mesh.summary;
              summary["heat"] = heat.summary;
              summary["flow"] = flow.summary;
            }
            const std::filesystem::path out(opts->out_dir);
            const eye::EyeModel eye = eye::load_eye(sc, out / "mesh.msh", out / "flow.h5");
            const auto routes = eye::run_compare_routes(sc, eye, /*snapshots=*/false, (out / "routes").string(), log);
            for (const char* r : {"injection", "implant", "lens"}) {
              const auto& x = routes["routes"][r];
              std::printf("transport %-9s: CV mean %.4f, retention max %.4g at t* = %.3f, mean AC %.4g ng/mL\n", r,
                          x["cv_time_mean"].get<double>(), x["retention_max"].get<double>(),
                          x["t_star_of_retention_max"].get<double>(), x["mean_ac_ng_ml_time_mean"].get<double>());
            }
            summary["routes"] = routes;
            summary["wall_s"] = clock.seconds();
            summary["peak_rss_mb"] = peak_rss_mb();
            io::write_json_atomic(std::filesystem::path(opts->out_dir) / "run_summary.json", summary);
            std::printf("run: %.1f s, peak memory %.0f MB; outputs in %s\n", clock.seconds(), peak_rss_mb(),
                        opts->out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
