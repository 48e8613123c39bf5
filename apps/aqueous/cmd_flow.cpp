// aqueous flow: steady aqueous-humour flow, eqs. (1)-(2), with its affine basis.
#include "aqueous/common/error.hpp"
#include "common_options.hpp"
#include "aqueous/eye/steps.hpp"
#include "reports.hpp"

#include <cstdio>

namespace aqueous::app {

Command add_flow_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("flow", "steady flow, eqs. (1)-(2): Stokes-Brinkman + Boussinesq, Taylor-Hood P2-P1");
  auto opts = std::make_shared<ScenarioOptions>();
  auto posture = std::make_shared<std::string>();
  auto flow = std::make_shared<eye::FlowOptions>();
  add_scenario_options(*cmd, *opts);
  cmd->add_option("--posture", *posture, "gravity: upright (-x), supine (-z) or gx,gy,gz (sets fluid.posture)");
  cmd->add_flag("--navier-stokes", flow->navier_stokes,
                "also solve Navier-Stokes and report its difference to the superposed Stokes flow");
  cmd->add_option("--ns-solver", flow->ns_solver,
                  "Navier-Stokes iteration: oseen-lu (Picard, UMFPACK per step: ~2e5 unknowns at most), fixed-point\n"
                  "(convection on the right-hand side, Stokes factorisation, Anderson mixing) or auto (fixed-point\n"
                  "unless the Stokes solve is direct)")
      ->check(CLI::IsMember({"auto", "oseen-lu", "fixed-point"}))
      ->capture_default_str();
  cmd->add_flag("--heat-advection", flow->heat_advection,
                "also solve the flow coupled with advected heat, rho c_p u.grad T (Picard; needs\n"
                "thermal.heat_capacity_J_kg_K) and report the Peclet number and its effect (key heat_advection)");
  cmd->add_flag("--calibrate-tm", flow->calibrate_tm,
                "find the TM permeability for which the inlet pressure is fluid.iop_mmHg with the outlet at\n"
                "fluid.episcleral_venous_pressure_mmHg (one factorisation per step; key tm_calibration)");
  cmd->footer(
      "Builds the mesh and the temperature (eq. 3), then the flow. Writes DIR/flow.h5 + flow.xdmf (velocity,\n"
      "pressure, temperature, the four basis fields u_Q, u_b,x, u_b,y, u_b,z; mid-plane samples) and\n"
      "DIR/flow_summary.json; --heat-advection adds the fields velocity_heat_advection and\n"
      "temperature_heat_advection. Figures: /usr/bin/python3 scripts/figures.py DIR\n"
      "Example: aqueous flow --config paper --preset tiny --posture supine --out out/flow-tiny\n"
      "Checks:  aqueous flow --config paper --preset tiny --heat-advection --calibrate-tm --out out/flow-checks");
  return {cmd, [opts, posture, flow]() {
            auto o = *opts;
            if (!posture->empty()) o.overrides.push_back("fluid.posture=\"" + *posture + "\"");
            const auto sc = o.load();
            if (flow->calibrate_tm && !(sc.fluid.episcleral_venous_pressure_Pa < sc.fluid.iop_Pa))  // before any output
              throw InputError("scenario key 'fluid.episcleral_venous_pressure_mmHg' = " +
                               sc.raw.at("fluid.episcleral_venous_pressure_mmHg") +
                               ": --calibrate-tm needs it below fluid.iop_mmHg (" + sc.raw.at("fluid.iop_mmHg") + ")");
            const auto log = o.logger();
            const auto mesh = eye::run_mesh_step(sc, o.out_dir, "", log);
            print_mesh_report(mesh);
            const auto heat = eye::run_heat_step(sc, mesh, o.out_dir, log);
            print_heat_report(heat);
            const auto f = eye::run_flow_step(sc, mesh, heat, *flow, o.out_dir, log);
            print_flow_report(f);
            std::printf("flow: wrote %s/flow.h5, flow.xdmf and flow_summary.json\n", o.out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
