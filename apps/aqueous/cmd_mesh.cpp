// aqueous mesh: the Gmsh/OpenCASCADE mesh of a scenario's anterior segment.
#include "common_options.hpp"
#include "aqueous/eye/steps.hpp"
#include "reports.hpp"

#include <cstdio>

namespace aqueous::app {

Command add_mesh_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("mesh", "mesh the anterior segment of Table 1 (Gmsh MSH 4.1, metres)");
  auto opts = std::make_shared<ScenarioOptions>();
  add_scenario_options(*cmd, *opts);
  cmd->footer(
      "Writes DIR/mesh.msh (physical groups anterior_chamber, posterior_chamber, trabecular_meshwork,\n"
      "[implant]; cornea, iris, lens, ciliary_inlet, tm_outlet, [implant_surface]; pupil_interface,\n"
      "tm_interface) and DIR/mesh_summary.json; prints volumes and areas against the analytic ones.\n"
      "Example: aqueous mesh --config paper --preset tiny --out out/mesh-tiny");
  return {cmd, [opts]() {
            const auto sc = opts->load();
            const auto step = eye::run_mesh_step(sc, opts->out_dir, "", opts->logger());
            print_mesh_report(step);
            std::printf("mesh: wrote %s/mesh.msh and mesh_summary.json\n", opts->out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
