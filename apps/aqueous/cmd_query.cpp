// aqueous query: one online evaluation of a reduced model, or --info.
#include "aqueous/common/error.hpp"
#include "common_options.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/field_output.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/eye/transport_run.hpp"
#include "aqueous/rom/online/scenario_query.hpp"
#include "aqueous/rom/storage/rom_file.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

namespace aqueous::app {

Command add_query_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("query", "evaluate a reduced model at one parameter point (milliseconds), or print its --info");
  auto opts = std::make_shared<ScenarioOptions>();
  auto rom_path = std::make_shared<std::string>();
  auto request = std::make_shared<eye::TransportRequest>();
  auto info = std::make_shared<bool>(false);
  auto no_estimate = std::make_shared<bool>(false);
  auto fields = std::make_shared<bool>(false);
  auto outputs_only = std::make_shared<bool>(false);
  add_scenario_options(*cmd, *opts, /*out_required=*/false);
  cmd->add_option("--rom", *rom_path, "ROM file written by aqueous train")->required();
  auto* info_flag = cmd->add_flag("--info", *info, "print the trained routes, ranges and provenance as JSON and exit");
  cmd->add_option("--route", request->route, "delivery route: injection, implant or lens");
  cmd->add_option("--timescale-s", request->timescale_s, "release timescale [s]: 1/gamma (implant) or tau (lens)");
  cmd->add_option("--location", request->location,
                  "implant angle [deg] (0 = inferior, + nasal) or injection point X,Y,Z [mm]");
  cmd->add_flag("--no-estimate", *no_estimate, "skip the a posteriori error estimate");
  cmd->add_flag("--outputs-only", *outputs_only,
                "the outputs and their bounds only: the injection (output adjoint) skips the field and its estimate");
  const auto enrichment = add_enrichment_options(*cmd, "solve");
  cmd->add_flag("--fields", *fields, "with --out: also write the reconstructed c = Phi a(t) as DIR/rom_fields.h5 + .xdmf");
  // --info reads no scenario and evaluates nothing: a query option beside it would be ignored
  for (const char* name : {"--route", "--timescale-s", "--location", "--no-estimate", "--outputs-only", "--fields",
                           "--out", "--set", "--preset", "--config", "--enrich-field", "--enrichment-vectors"})
    info_flag->excludes(cmd->get_option(name));
  cmd->footer(
      "The same --route, --timescale-s, --location and scenario options (--config, --set: dose, output times\n"
      "transport.n_times / t_star_end, defaults) as aqueous transport. Prints the outputs as JSON; with --out DIR\n"
      "also writes DIR/metrics.csv (the full order's columns + error_estimate = estimated |retention error|,\n"
      "cv_error_estimate) and DIR/query.json; --fields adds DIR/rom_fields.h5 + .xdmf (c = Phi a(t) in ng/mL).\n"
      "Example: aqueous query --rom out/rom.h5 --route implant --timescale-s 5e6 --location 30 --out out/q");
  return {cmd, [=]() {
            if (*info) {
              std::cout << rom::rom_info(rom::read_rom_file(*rom_path)).dump(2) << std::endl;
              return 0;
            }
            if (request->route.empty()) throw InputError("--route is required (or --info)");
            eye::TransportRequest r = *request;
            const auto sc = opts->load();
            const rom::Route route = rom::route_from_string(r.route, "--route");
            const rom::ReducedModel model = rom::read_rom_file(*rom_path, "", {route});
            for (const auto& w : rom::check_eye_inputs(model.trained_eye_inputs, sc, rom::given_keys(opts->overrides, opts->preset)))
              std::fprintf(stderr, "aqueous query: warning: %s\n", w.c_str());
            const rom::RouteModel& m = model.route(route);
            rom::ResolvedQuery rq = rom::resolve_query(sc, m, r);
            rom::check_hard_range(m, rq.query);
            rq.query.estimate = !*no_estimate;
            enrichment->apply(rq.query);
            if (*fields && opts->out_dir.empty()) throw InputError("--fields needs --out");
            if (*fields && *outputs_only) throw InputError("--fields needs the field: drop --outputs-only");
            rq.query.field = !*outputs_only;
            rq.query.keep_states = *fields;
            rom::RouteEvaluator ev = model.evaluator(route);
            const rom::QueryResult res = ev.evaluate(rq.query);
            const rom::QueryMetrics metrics = rom::query_metrics(sc, res, rq.t_char_s, rq.query.dose);
            const nlohmann::json j = rom::query_summary(m, r, rq, res, metrics);
            for (const auto& w : res.warnings) std::fprintf(stderr, "aqueous query: warning: %s\n", w.c_str());
            if (!opts->out_dir.empty()) {
              io::ensure_output_dir(opts->out_dir);
              std::vector<std::string> header = eye::kMetricsHeader;
              header.push_back("error_estimate");
              header.push_back("cv_error_estimate");
              io::CsvWriter csv(std::filesystem::path(opts->out_dir) / "metrics.csv", header, 10);
              for (std::size_t k = 0; k < metrics.rows.size(); ++k) {
                const auto columns = metrics.rows[k].columns();
                std::vector<double> row(columns.begin(), columns.end());
                row.push_back(metrics.retention_error[k]);
                row.push_back(metrics.cv_error[k]);
                csv.add_row(std::span<const double>(row));
              }
              csv.commit();
              io::write_json_atomic(std::filesystem::path(opts->out_dir) / "query.json", j);
              if (*fields) {  // the reduced solution on the mesh, for ParaView
                const mesh::Mesh mesh = rom::mesh_from_rom(model.mesh);
                const Eigen::MatrixXd c = ev.reconstruct(res);
                const double to_ng_ml = eye::ng_ml_per_mol_m3(sc);
                io::FieldWriter out(std::filesystem::path(opts->out_dir) / "rom_fields", mesh);
                out.add_series({"concentration_ng_ml", "ng/mL", io::FieldLocation::vertices, 1});
                for (Eigen::Index k = 0; k < c.cols(); ++k) {
                  const Eigen::VectorXd ck = c.col(k) * to_ng_ml;
                  out.append_step(res.times_s[k], "concentration_ng_ml", std::span<const double>(ck.data(), ck.size()));
                }
                out.hdf5().set_attribute("/", "kind", "rom-reconstruction");
                out.hdf5().set_attribute("/", "mesh_checksum", model.mesh_checksum);
                out.commit();
              }
            }
            std::cout << j.dump(2) << std::endl;
            return 0;
          }};
}

}  // namespace aqueous::app
