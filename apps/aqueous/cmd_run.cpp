// aqueous run: a scenario end to end with every stage implemented so far
// (mesh, heat, flow); transport joins when it is built.
#include "common/error.hpp"
#include "common_options.hpp"
#include "io/json_output.hpp"
#include "pipeline.hpp"

#include <cstdio>
#include <filesystem>

namespace aqueous::app {

Command add_run_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("run", "run a scenario end to end (today: mesh, steady heat, steady flow)");
  auto opts = std::make_shared<ScenarioOptions>();
  add_scenario_options(*cmd, *opts);
  cmd->footer(
      "Writes into DIR: mesh.msh, mesh_summary.json, heat.h5/.xdmf, heat_summary.json,\n"
      "flow.h5/.xdmf, flow_summary.json, run_summary.json.\n"
      "Figures: /usr/bin/python3 scripts/figures.py DIR\n"
      "Example: aqueous run --config paper --preset tiny --out out/run-tiny");
  return {cmd, [opts]() {
            Stopwatch clock;
            const auto sc = opts->load();
            const auto log = opts->logger();
            std::printf("aqueous run: scenario '%s' (%s), mesh preset '%s'\n", sc.name.c_str(), sc.files.back().c_str(),
                        sc.mesh_preset.c_str());
            const auto mesh = run_mesh_step(sc, opts->out_dir, "", log);
            print_mesh_report(mesh);
            const auto heat = run_heat_step(sc, mesh, opts->out_dir, log);
            print_heat_report(heat);
            const auto flow = run_flow_step(sc, mesh, heat, FlowOptions{}, opts->out_dir, log);
            print_flow_report(flow);
            nlohmann::json summary = {{"scenario", sc.name},
                                      {"scenario_files", sc.files},
                                      {"parameters", sc.raw},
                                      {"mesh", mesh.summary},
                                      {"heat", heat.summary},
                                      {"flow", flow.summary},
                                      {"wall_s", clock.seconds()},
                                      {"peak_rss_mb", peak_rss_mb()}};
            io::write_json_atomic(std::filesystem::path(opts->out_dir) / "run_summary.json", summary);
            std::printf("run: %.1f s, peak memory %.0f MB; outputs in %s\n", clock.seconds(), peak_rss_mb(),
                        opts->out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
