// aqueous flow: steady aqueous-humour flow, eqs. (1)-(2), with its affine basis.
#include "common_options.hpp"
#include "pipeline.hpp"

#include <cstdio>

namespace aqueous::app {

Command add_flow_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("flow", "steady flow, eqs. (1)-(2): Stokes-Brinkman + Boussinesq, Taylor-Hood P2-P1");
  auto opts = std::make_shared<ScenarioOptions>();
  auto posture = std::make_shared<std::string>();
  auto flow = std::make_shared<FlowOptions>();
  add_scenario_options(*cmd, *opts);
  cmd->add_option("--posture", *posture, "gravity: upright (-x), supine (-z) or gx,gy,gz (sets fluid.posture)");
  cmd->add_flag("--navier-stokes", flow->navier_stokes,
                "also solve Navier-Stokes (Picard, direct LU: small meshes) and report its difference");
  cmd->footer(
      "Builds the mesh and the temperature (eq. 3), then the flow. Writes DIR/flow.h5 + flow.xdmf (velocity,\n"
      "pressure, temperature, the four basis fields u_Q, u_b,x, u_b,y, u_b,z; mid-plane samples) and\n"
      "DIR/flow_summary.json. Figures: /usr/bin/python3 scripts/figures.py DIR\n"
      "Example: aqueous flow --config paper --preset tiny --posture supine --out out/flow-tiny");
  return {cmd, [opts, posture, flow]() {
            auto o = *opts;
            if (!posture->empty()) o.overrides.push_back("fluid.posture=\"" + *posture + "\"");
            const auto sc = o.load();
            const auto log = o.logger();
            const auto mesh = run_mesh_step(sc, o.out_dir, "", log);
            print_mesh_report(mesh);
            const auto heat = run_heat_step(sc, mesh, o.out_dir, log);
            print_heat_report(heat);
            const auto f = run_flow_step(sc, mesh, heat, *flow, o.out_dir, log);
            print_flow_report(f);
            std::printf("flow: wrote %s/flow.h5, flow.xdmf and flow_summary.json\n", o.out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
