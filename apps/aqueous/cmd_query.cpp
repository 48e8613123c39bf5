// aqueous query: one online evaluation of a reduced model (issue 5 item 8), or --info.
#include "common/error.hpp"
#include "common_options.hpp"
#include "io/atomic_file.hpp"
#include "io/field_output.hpp"
#include "io/json_output.hpp"
#include "rom_session.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

namespace aqueous::app {

/// Refuses parameters far outside the trained range (hard limit: a factor 10 in the
/// timescale); within that, outside the trained range, the evaluator warns.
void check_hard_range(const rom::RouteModel& m, const rom::Query& q) {
  if (m.route == rom::Route::injection) return;
  const double lo = m.trained.timescale_min_s, hi = m.trained.timescale_max_s;
  if (lo > 0 && (q.timescale_s < lo / 10 || q.timescale_s > hi * 10))
    throw InputError("--timescale-s " + std::to_string(q.timescale_s) + ": outside the hard range [" +
                     std::to_string(lo / 10) + ", " + std::to_string(hi * 10) + "] s of this model (trained on [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "])");
}

Command add_query_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("query", "evaluate a reduced model at one parameter point (milliseconds), or print its --info");
  auto opts = std::make_shared<ScenarioOptions>();
  auto rom_path = std::make_shared<std::string>();
  auto request = std::make_shared<TransportRequest>();
  auto timescale = std::make_shared<double>(-1.0);
  auto info = std::make_shared<bool>(false);
  auto no_estimate = std::make_shared<bool>(false);
  auto fields = std::make_shared<bool>(false);
  auto outputs_only = std::make_shared<bool>(false);
  add_scenario_options(*cmd, *opts, /*out_required=*/false);
  cmd->add_option("--rom", *rom_path, "ROM file written by aqueous train")->required();
  cmd->add_flag("--info", *info, "print the trained routes, ranges and provenance as JSON and exit");
  cmd->add_option("--route", request->route, "delivery route: injection, implant or lens");
  cmd->add_option("--timescale-s", *timescale, "release timescale [s]: 1/gamma (implant) or tau (lens)");
  cmd->add_option("--location", request->location,
                  "implant angle [deg] (0 = inferior, + nasal) or injection point X,Y,Z [mm]");
  cmd->add_flag("--no-estimate", *no_estimate, "skip the a posteriori error estimate");
  cmd->add_flag("--outputs-only", *outputs_only,
                "the outputs and their bounds only: the injection (output adjoint) skips the field and its estimate");
  const auto enrichment = add_enrichment_options(*cmd, "solve");
  cmd->add_flag("--fields", *fields, "with --out: also write the reconstructed c = Phi a(t) as DIR/rom_fields.h5 + .xdmf");
  cmd->footer(
      "The same --route, --timescale-s, --location and scenario options (--config, --set: dose, output times\n"
      "transport.n_times / t_star_end, defaults) as aqueous transport. Prints the outputs as JSON; with --out DIR\n"
      "also writes DIR/metrics.csv (the full order's columns + error_estimate = estimated |retention error|,\n"
      "cv_error_estimate) and DIR/query.json; --fields adds DIR/rom_fields.h5 + .xdmf (c = Phi a(t) in ng/mL).\n"
      "Example: aqueous query --rom out/rom.h5 --route implant --timescale-s 5e6 --location 30 --out out/q");
  return {cmd, [=]() {
            const rom::ReducedModel model = rom::read_rom_file(*rom_path);
            if (*info) {
              std::cout << rom::rom_info(model).dump(2) << std::endl;
              return 0;
            }
            if (request->route.empty()) throw InputError("--route is required (or --info)");
            TransportRequest r = *request;
            if (*timescale != -1.0) r.timescale_s = *timescale;
            const auto sc = opts->load();
            const rom::Route route = rom::route_from_string(r.route, "--route");
            const rom::RouteModel& m = model.route(route);
            ResolvedQuery rq = resolve_query(sc, m, r);
            check_hard_range(m, rq.query);
            rq.query.estimate = !*no_estimate;
            enrichment->apply(rq.query);
            if (*fields && opts->out_dir.empty()) throw InputError("--fields needs --out");
            if (*fields && *outputs_only) throw InputError("--fields needs the field: drop --outputs-only");
            rq.query.field = !*outputs_only;
            rq.query.keep_states = *fields;
            rom::RouteEvaluator ev = model.evaluator(route);
            const rom::QueryResult res = ev.evaluate(rq.query);
            const auto rows = rom_metrics(sc, res, rq.t_char_s, rq.query.dose);
            std::size_t peak = 0;
            for (std::size_t k = 0; k < rows.size(); ++k)
              if (rows[k][5] > rows[peak][5]) peak = k;
            nlohmann::json j = {{"route", r.route},
                                {"timescale_s", rq.query.timescale_s},
                                {"location", rq.location_text},
                                {"t_char_s", rq.t_char_s},
                                {"rank", m.rank()},
                                {"solve_ms", res.solve_s * 1e3},
                                {"peak_mean_ac_ng_ml", rows[peak][5]},
                                {"t_star_of_peak", rows[peak][1]},
                                {"cv_time_mean", time_mean_after_first(res.times_s, res.cv)},
                                {"final", {{"retention", rows.back()[2]}, {"cleared", rows.back()[3]},
                                           {"in_source", rows.back()[4]}, {"cv", rows.back()[10]}}},
                                {"mass_balance_error", res.mass_balance_error},
                                {"warnings", res.warnings}};
            if (res.estimated) {
              double ret_err = 0, cv_err = 0;
              for (double e : res.retention_error) ret_err = std::max(ret_err, e);
              for (double e : res.cv_error) cv_err = std::max(cv_err, e);
              j["error_estimate"] = {{"relative_l2_field", res.relative_field_error},
                                     {"max_retention", ret_err},
                                     {"max_cv", cv_err},
                                     {"initial_field", res.initial_error}};
            }
            for (const auto& w : res.warnings) std::fprintf(stderr, "aqueous query: warning: %s\n", w.c_str());
            if (!opts->out_dir.empty()) {
              io::ensure_output_dir(opts->out_dir);
              std::vector<std::string> header = kMetricsHeader;
              header.push_back("error_estimate");
              header.push_back("cv_error_estimate");
              io::CsvWriter csv(std::filesystem::path(opts->out_dir) / "metrics.csv", header, 10);
              for (std::size_t k = 0; k < rows.size(); ++k) {
                std::vector<double> row(rows[k].begin(), rows[k].end() - 1);
                row.push_back(res.estimated ? res.retention_error[k] : std::nan(""));
                row.push_back(res.estimated ? res.cv_error[k] : std::nan(""));
                csv.add_row(std::span<const double>(row));
              }
              csv.commit();
              io::write_json_atomic(std::filesystem::path(opts->out_dir) / "query.json", j);
              if (*fields) {  // the reduced solution on the mesh, for ParaView
                const mesh::Mesh mesh = mesh_from_rom(model.mesh);
                const Eigen::MatrixXd c = ev.reconstruct(res);
                const double to_ng_ml = ng_ml_per_mol_m3(sc);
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
