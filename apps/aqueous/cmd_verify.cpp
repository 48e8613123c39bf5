// aqueous verify: accuracy of a reduced model against the full order at parameters
// it was not trained on (issue 5 item 6).
//
// For each sample (timescale log-uniform, implant angle uniform over the trained range;
// injection points uniform in the trained box, kept if inside the anterior chamber)
// the full order runs in this process (metrics in DIR/runs/<route>-<k>/, c kept in memory)
// and the ROM is queried at the same output times; rom::true_error gives the relative
// L2(0,T;M) field error, max |retention error|, max |CV error|; the estimate and its
// effectivity (estimate / true) are reported with both wall times and the speed-up.
#include "child_process.hpp"
#include "common/error.hpp"
#include "common_options.hpp"
#include "fem/point_locator.hpp"
#include "io/atomic_file.hpp"
#include "io/json_output.hpp"
#include "rom_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace aqueous::app {

Command add_verify_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("verify", "ROM vs full order at unseen parameters: true errors, estimates, effectivities, speed-up");
  auto opts = std::make_shared<ScenarioOptions>();
  auto rom_path = std::make_shared<std::string>();
  auto routes = std::make_shared<std::string>();
  auto samples = std::make_shared<int>(20);
  auto seed = std::make_shared<unsigned>(1);
  auto cache = std::make_shared<std::string>();
  add_scenario_options(*cmd, *opts);
  cmd->add_option("--rom", *rom_path, "ROM file written by aqueous train")->required();
  cmd->add_option("--samples", *samples, "parameter points per route")->capture_default_str();
  cmd->add_option("--seed", *seed, "random seed of the samples")->capture_default_str();
  const auto enrichment = add_enrichment_options(*cmd, "verify");
  cmd->add_option("--routes", *routes, "routes to verify (default: all in the ROM file)");
  add_cache_option(*cmd, *cache);
  cmd->footer(
      "Use the scenario and preset the ROM was trained with (the mesh checksum is checked). Writes DIR/verify.csv\n"
      "(one row per sample) and DIR/verify.json (per route: max errors, effectivity range, the issue-5 targets).\n"
      "Example: aqueous verify --rom out/rom.h5 --config paper --preset coarse --samples 20 --seed 1 --out out/verify");
  return {cmd, [=]() {
            if (*samples < 1) throw InputError("--samples must be at least 1");
            const auto sc = opts->load();
            const auto log = opts->logger();
            const FullOrderSetup fo =
                make_full_order_setup(sc, cache_root(*cache), log);
            const rom::ReducedModel model = rom::read_rom_file(*rom_path, fo.eye.mesh_checksum);
            std::vector<std::string> route_list = split_comma_list(*routes);
            if (route_list.empty())
              for (const auto& r : model.routes) route_list.emplace_back(rom::to_string(r.route));
            io::ensure_output_dir(opts->out_dir);
            io::CsvWriter csv(std::filesystem::path(opts->out_dir) / "verify.csv",
                              {"route", "sample", "timescale_s", "location", "rank", "true_rel_l2", "estimate_rel_l2",
                               "effectivity", "max_abs_retention_error", "retention_error_estimate", "max_abs_cv_error",
                               "cv_error_estimate", "full_order_s", "rom_ms",
                               "rom_ms_without_estimate", "speed_up", "rom_ms_outputs_only", "speed_up_outputs_only"});
            std::mt19937_64 rng(*seed);
            std::vector<rom::OutputFunctional> cv_functionals(fo.outputs.begin() + 1, fo.outputs.end());  // q1..q4
            const fem::PointLocator locator(fo.eye.mesh());
            const int ac = fo.eye.mesh().region_tag("anterior_chamber");
            nlohmann::json summary;
            for (const auto& route_name : route_list) {
              const rom::Route route = rom::route_from_string(route_name, "--routes");
              const rom::RouteModel& m = model.route(route);
              rom::RouteEvaluator ev = model.evaluator(route);
              double max_rel = 0, max_ret = 0, max_cv = 0, eff_min = 1e300, eff_max = 0, min_speed = 1e300, max_rom_ms = 0;
              double max_rom_ms_outputs = 0, max_rom_ms_outputs_only = 0, min_speed_outputs_only = 1e300;
              int n_under = 0;
              for (int k = 0; k < *samples; ++k) {
                TransportRequest r;
                // redrawn until the injection point is in the anterior chamber (of the full-order mesh)
                for (int tries = 0;; ++tries) {
                  if (tries > 10000) throw InputError("verify: no sample point found in the anterior chamber");
                  r = random_trained_request(route_name, m, rng);
                  if (route != rom::Route::injection) break;
                  const Eigen::Vector3d x = scenario::parse_point_mm(r.location, "--location");
                  const auto loc = locator.locate(x, 1e-9);
                  if (loc && fo.eye.mesh().cell_region[loc->cell] == ac) break;
                }
                r.write_snapshots = false;
                r.keep_states = true;
                Stopwatch full_clock;
                const TransportStep full = run_transport_step(
                    sc, fo.eye, r, (std::filesystem::path(opts->out_dir) / "runs" / (route_name + "-" + std::to_string(k))).string(),
                    [](const std::string&) {});
                const double full_s = full_clock.seconds();
                ResolvedQuery rq = resolve_query(sc, m, r);
                rq.query.keep_states = true;
                enrichment->apply(rq.query);
                const rom::QueryResult res = ev.evaluate(rq.query);
                rom::Query q_timed = rq.query;  // the query of the target: no states kept
                q_timed.keep_states = false;
                const rom::QueryResult timing_only = ev.evaluate(q_timed);
                q_timed.estimate = false;
                const double rom_ms_outputs = ev.evaluate(q_timed).solve_s * 1e3;  // no estimate
                // retention + CV with their bounds, no field (Query::field: the injection skips the trajectory)
                q_timed.estimate = true;
                q_timed.field = false;
                const double outputs_only_s = ev.evaluate(q_timed).solve_s;
                const double speed_outputs_only = full_s / std::max(outputs_only_s, 1e-9);
                max_rom_ms_outputs_only = std::max(max_rom_ms_outputs_only, outputs_only_s * 1e3);
                min_speed_outputs_only = std::min(min_speed_outputs_only, speed_outputs_only);
                const rom::TrueError te = rom::true_error(m, res, full.states, model.mass, rq.query.dose, cv_functionals);
                // output estimates: max over the output times (NaN: CV undefined there; inf: the bound
                // exceeds the mean, i.e. it says nothing, and is reported so)
                auto max_defined = [](const std::vector<double>& v) {
                  double x = 0.0;
                  for (double e : v) x = std::isnan(e) ? x : std::max(x, e);
                  return x;
                };
                const double retention_estimate = max_defined(res.retention_error), cv_estimate = max_defined(res.cv_error);
                const double eff = te.relative_field_error > 0 ? res.relative_field_error / te.relative_field_error : 0.0;
                const double rom_ms = timing_only.solve_s * 1e3;
                const double speed = full_s / std::max(timing_only.solve_s, 1e-9);
                max_rel = std::max(max_rel, te.relative_field_error);
                max_ret = std::max(max_ret, te.max_retention_error);
                max_cv = std::max(max_cv, te.max_cv_error);
                eff_min = std::min(eff_min, eff);
                eff_max = std::max(eff_max, eff);
                if (eff < 1.0) ++n_under;
                min_speed = std::min(min_speed, speed);
                max_rom_ms = std::max(max_rom_ms, rom_ms);
                max_rom_ms_outputs = std::max(max_rom_ms_outputs, rom_ms_outputs);
                csv.add_row({io::CsvCell(route_name), double(k), rq.query.timescale_s, io::CsvCell(rq.location_text),
                             double(m.rank()), te.relative_field_error, res.relative_field_error, eff,
                             te.max_retention_error, retention_estimate, te.max_cv_error, cv_estimate, full_s, rom_ms,
                             rom_ms_outputs, speed, outputs_only_s * 1e3, speed_outputs_only});
                char msg[240];
                std::snprintf(msg, sizeof msg,
                              "verify %s %d/%d (T %.3g s, L %s): rel L2 %.2e, estimate %.2e (eff %.2f), retention %.2e (est %.1e), CV %.2e (est %.1e), %.1f s vs %.3f ms",
                              route_name.c_str(), k + 1, *samples, rq.query.timescale_s, rq.location_text.c_str(),
                              te.relative_field_error, res.relative_field_error, eff, te.max_retention_error, retention_estimate,
                              te.max_cv_error, cv_estimate, full_s, rom_ms);
                log(msg);
              }
              summary["routes"][route_name] = {
                  {"samples", *samples}, {"rank", m.rank()},
                  {"max_true_rel_l2", max_rel}, {"max_abs_retention_error", max_ret}, {"max_abs_cv_error", max_cv},
                  {"effectivity_min", eff_min}, {"effectivity_max", eff_max}, {"samples_estimate_below_true", n_under},
                  {"min_speed_up", min_speed}, {"max_rom_ms", max_rom_ms}, {"max_rom_ms_without_estimate", max_rom_ms_outputs},
                  {"max_rom_ms_outputs_only", max_rom_ms_outputs_only}, {"min_speed_up_outputs_only", min_speed_outputs_only},
                  {"targets", {{"retention_le_0.01", max_ret <= 0.01}, {"cv_le_0.02", max_cv <= 0.02},
                               {"rel_l2_le_0.02", max_rel <= 0.02},
                               {"effectivity_in_[1/1.5,20]", eff_min >= 1 / 1.5 && eff_max <= 20},
                               {"query_le_1ms", max_rom_ms_outputs <= 1.0}, {"query_with_estimate_le_1ms", max_rom_ms <= 1.0}, {"speed_up_ge_1e4", min_speed >= 1e4},
                               {"outputs_only_query_le_1ms", max_rom_ms_outputs_only <= 1.0},
                               {"outputs_only_speed_up_ge_1e4", min_speed_outputs_only >= 1e4}}}};
            }
            csv.commit();
            summary["rom"] = *rom_path;
            summary["seed"] = *seed;
            summary["mesh_preset"] = sc.mesh_preset;
            io::write_json_atomic(std::filesystem::path(opts->out_dir) / "verify.json", summary);
            std::printf("%-10s %5s %10s %10s %10s %15s %10s %10s\n", "route", "rank", "max relL2", "max |ret|", "max |CV|",
                        "effectivity", "ROM ms(est)", "speed-up");
            for (const auto& [route, x] : summary["routes"].items())
              std::printf("%-10s %5d %10.2e %10.2e %10.2e %7.2f-%-7.2f %10.3f %10.3g\n", route.c_str(), x["rank"].get<int>(),
                          x["max_true_rel_l2"].get<double>(), x["max_abs_retention_error"].get<double>(),
                          x["max_abs_cv_error"].get<double>(), x["effectivity_min"].get<double>(),
                          x["effectivity_max"].get<double>(), x["max_rom_ms"].get<double>(), x["min_speed_up"].get<double>());
            std::printf("verify: wrote %s/verify.csv and verify.json\n", opts->out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
