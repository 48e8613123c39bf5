// aqueous heat: steady temperature of eq. (3) on the scenario's mesh.
#include "common_options.hpp"
#include "aqueous/eye/steps.hpp"
#include "reports.hpp"

#include <cstdio>

namespace aqueous::app {

Command add_heat_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("heat", "steady heat, eq. (3), with the scenario's wall temperatures");
  auto opts = std::make_shared<ScenarioOptions>();
  auto reuse = std::make_shared<std::string>();
  add_scenario_options(*cmd, *opts);
  cmd->add_option("--mesh", *reuse, "reuse this mesh.msh instead of meshing again")->check(CLI::ExistingFile);
  cmd->footer(
      "Writes DIR/heat.h5 + DIR/heat.xdmf (open the .xdmf in ParaView), DIR/heat_summary.json,\n"
      "and the mesh files unless --mesh is given.\n"
      "Example: aqueous heat --config physiological --preset tiny --out out/heat-tiny");
  return {cmd, [opts, reuse]() {
            const auto sc = opts->load();
            const auto log = opts->logger();
            const auto mesh = eye::run_mesh_step(sc, opts->out_dir, *reuse, log);
            print_mesh_report(mesh);
            const auto heat = eye::run_heat_step(sc, mesh, opts->out_dir, log);
            print_heat_report(heat);
            std::printf("heat: wrote %s/heat.h5, heat.xdmf and heat_summary.json\n", opts->out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
