// aqueous bench transport: wall time and peak memory of one full-order
// transport run per route (eq. 4 to t* = 2 with 200 snapshot times) on a named
// preset, against the issue-4 target (normal: < 2 min and 4 GB on 2 cores).
//
// The mesh and flow basis are built (or found) in the cache first, outside the
// measurement: they are shared by every transport run of a scenario. Each route
// then runs in a child process (`aqueous transport ... --quiet`), so its peak
// resident memory is its own; dofs, steps and the integration time come from
// the child's DIR/<route>/transport_summary.json.
#include "child_process.hpp"
#include "aqueous/common/error.hpp"
#include "common_options.hpp"
#include "aqueous/eye/eye_model.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/eye/transport_run.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>

namespace aqueous::app {
namespace {

struct Target {
  double wall_s, rss_mb;
};
const std::map<std::string, Target> kTargets = {{"normal", {120.0, 4096.0}}};

}  // namespace

Command add_bench_transport_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("transport", "time and peak memory of 'aqueous transport' per route on one preset");
  auto opts = std::make_shared<ScenarioOptions>();
  auto routes = std::make_shared<std::string>("injection,implant,lens");
  auto cache = std::make_shared<std::string>();
  opts->preset = "normal";
  opts->out_dir = "out/bench-transport";
  add_scenario_options(*cmd, *opts, /*out_required=*/false);
  cmd->add_option("--routes", *routes, "comma-separated routes")->capture_default_str();
  add_cache_option(*cmd, *cache);
  cmd->footer(
      "Runs t* in [0, transport.t_star_end] with transport.n_times snapshot times (default 2 and 201) for each\n"
      "route in a child process; writes DIR/<route>/ and DIR/bench_transport.{csv,json}.\n"
      "Target: normal < 120 s and 4 GB per route on 2 cores.\n"
      "Example: aqueous bench transport --preset normal --out out/bench-transport");
  return {cmd, [=]() {
            const auto sc = opts->load();
            const auto route_list = split_comma_list(*routes);
            if (route_list.empty()) throw InputError("bench transport: --routes '" + *routes + "' names no route");
            for (const auto& route : route_list) {
              eye::TransportRequest r;
              r.route = route;
              eye::check_transport_request(sc, r);
            }
            const std::filesystem::path root = cache_root(*cache);
            {
              Stopwatch clock;
              const eye::EyeModel eye = eye::load_or_build_eye(sc, root, opts->logger());
              std::printf("mesh + flow basis (%s): %s in %.1f s\n", sc.mesh_preset.c_str(),
                          eye.from_cache ? "from the cache" : "built", clock.seconds());
            }
            io::ensure_output_dir(opts->out_dir);
            io::CsvWriter csv(opts->out_dir + "/bench_transport.csv",
                              {"route", "preset", "dofs", "n_times", "steps", "newton_iterations", "factorisations",
                               "integration_s", "wall_s", "peak_rss_mb", "load_1min", "mass_balance_max_rel_error"});
            nlohmann::json rows = nlohmann::json::array();
            std::printf("%-10s %8s %7s %6s %7s %6s %8s %8s %9s %5s  %s\n", "route", "dofs", "times", "steps", "newton",
                        "facts", "integr_s", "wall_s", "peak_MB", "load", "target");
            for (const auto& route : route_list) {
              const std::string dir = opts->out_dir + "/" + route;
              std::vector<std::string> args = {"aqueous", "transport", "--config", opts->config, "--preset",
                                               sc.mesh_preset, "--route", route, "--cache", root.string(),
                                               "--out", dir, "--quiet"};
              for (const auto& s : opts->overrides) {
                args.push_back("--set");
                args.push_back(s);
              }
              double load[1] = {0.0};
              getloadavg(load, 1);
              const ChildResult r = run_self_silenced(args);
              if (r.exit_code != 0)
                throw InputError("bench transport: 'aqueous transport --route " + route + "' failed with exit code " +
                                 std::to_string(r.exit_code));
              std::ifstream in(dir + "/transport_summary.json");
              const nlohmann::json s = nlohmann::json::parse(in);
              std::string verdict = "-";
              nlohmann::json target = nullptr;
              if (const auto t = kTargets.find(sc.mesh_preset); t != kTargets.end()) {
                const bool ok = r.wall_s <= t->second.wall_s && r.peak_rss_mb <= t->second.rss_mb;
                char buf[96];
                std::snprintf(buf, sizeof buf, "%s (<= %.0f s, %.0f GB)", ok ? "met" : "MISSED", t->second.wall_s,
                              t->second.rss_mb / 1024);
                verdict = buf;
                target = {{"wall_s", t->second.wall_s}, {"peak_rss_mb", t->second.rss_mb}, {"met", ok}};
              }
              std::printf("%-10s %8d %7d %6ld %7ld %6ld %8.1f %8.1f %9.0f %5.2f  %s\n", route.c_str(),
                          s["n_dofs"].get<int>(), s["n_times"].get<int>(), s["steps"].get<long>(),
                          s["newton_iterations"].get<long>(), s["factorisations"].get<long>(),
                          s["integration_s"].get<double>(), r.wall_s, r.peak_rss_mb, load[0], verdict.c_str());
              std::fflush(stdout);
              csv.add_row({io::CsvCell(route), io::CsvCell(sc.mesh_preset), s["n_dofs"].get<double>(),
                           s["n_times"].get<double>(), s["steps"].get<double>(), s["newton_iterations"].get<double>(),
                           s["factorisations"].get<double>(), s["integration_s"].get<double>(), r.wall_s,
                           r.peak_rss_mb, load[0], s["mass_balance_max_rel_error"].get<double>()});
              rows.push_back({{"route", route}, {"summary", s}, {"wall_s", r.wall_s}, {"peak_rss_mb", r.peak_rss_mb},
                              {"load_1min_before", load[0]}, {"target", target}});
            }
            csv.commit();
            io::write_json_atomic(opts->out_dir + "/bench_transport.json",
                                  nlohmann::json{{"benchmark", "transport"}, {"preset", sc.mesh_preset},
                                                 {"overrides", opts->overrides}, {"rows", rows}});
            std::printf("bench: wrote %s/bench_transport.csv and .json\n", opts->out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
