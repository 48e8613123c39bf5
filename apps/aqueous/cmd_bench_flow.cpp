// aqueous bench flow: wall time and peak memory of the whole flow pipeline
// (mesh + heat eq. (3) + assembly/factorisation + the four affine basis solves
// + outputs) per mesh preset, against the performance targets (docs/validation.md).
//
// Each preset runs in a child process (`aqueous flow ... --quiet`, stdout
// silenced) so that its peak resident memory is its own (getrusage of the
// child via wait4); dofs, iterations and the step times come from the child's
// DIR/<preset>/{mesh,heat,flow}_summary.json.
#include "aqueous/common/error.hpp"
#include "child_process.hpp"
#include "common_options.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/mesh/mesh_sizing.hpp"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace aqueous::app {
namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("bench flow: the child wrote no " + path);
  return nlohmann::json::parse(in);
}

/// Performance targets (mesh + heat + four basis solves on 2 cores).
struct Target {
  double wall_s, rss_mb;
};
const std::map<std::string, Target> kTargets = {{"normal", {180.0, 8192.0}}, {"fine", {1200.0, 20480.0}}};

}  // namespace

Command add_bench_flow_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "flow", "time and peak memory of 'aqueous flow' (mesh + heat + flow basis) per preset, one child process each");
  struct Options {
    std::string presets = "tiny,coarse,normal";
    std::string config = "paper";
    std::vector<std::string> overrides;
    std::string out_dir = "out/bench";
  };
  auto opts = std::make_shared<Options>();
  cmd->add_option("--presets", opts->presets, "comma-separated mesh presets")->capture_default_str();
  cmd->add_option("--config", opts->config, "scenario name or path")->capture_default_str();
  cmd->add_option("--set", opts->overrides, "scenario override key=value passed to every run (repeatable)");
  cmd->add_option("--out", opts->out_dir, "folder for the runs (DIR/<preset>) and bench_flow.{csv,json}")
      ->capture_default_str();
  cmd->footer(
      "Targets: normal <= 180 s and 8 GB, fine <= 1200 s and 20 GB on 2 cores.\n"
      "Example: aqueous bench flow --presets tiny,coarse,normal --out out/bench");

  Command c;
  c.app = cmd;
  c.run = [opts]() {
    const auto& o = *opts;
    std::vector<std::string> presets;
    std::stringstream ss(o.presets);
    for (std::string item; std::getline(ss, item, ',');)
      if (!item.empty()) presets.push_back(item);
    if (presets.empty()) throw InputError("bench flow: --presets '" + o.presets + "' names no preset");
    for (const auto& p : presets) (void)mesh::mesh_preset(p);  // unknown name: one line, before any run
    io::ensure_output_dir(o.out_dir);

    nlohmann::json rows = nlohmann::json::array();
    io::CsvWriter csv(o.out_dir + "/bench_flow.csv",
                      {"preset", "elements", "dofs", "iterations", "mesh_s", "heat_s", "setup_s", "flow_s", "wall_s",
                       "peak_rss_mb", "load_1min", "ac_mean_velocity_um_s"});
    std::printf("%-7s %9s %9s %5s %7s %7s %8s %8s %8s %9s %5s  %s\n", "preset", "elements", "dofs", "iter", "mesh_s",
                "heat_s", "setup_s", "flow_s", "wall_s", "peak_MB", "load", "target");
    for (const auto& p : presets) {
      const std::string dir = o.out_dir + "/" + p;
      std::vector<std::string> args = {"aqueous", "flow", "--config", o.config, "--preset", p, "--out", dir, "--quiet"};
      for (const auto& s : o.overrides) {
        args.push_back("--set");
        args.push_back(s);
      }
      double load[1] = {0.0};  // machine load before the run: other jobs on the 2 cores distort the times
      getloadavg(load, 1);
      const ChildResult r = run_self_silenced(args);
      if (r.exit_code != 0)
        throw InputError("bench flow: 'aqueous flow --preset " + p + "' failed with exit code " +
                         std::to_string(r.exit_code));
      const nlohmann::json mesh = read_json(dir + "/mesh_summary.json");
      const nlohmann::json heat = read_json(dir + "/heat_summary.json");
      const nlohmann::json flow = read_json(dir + "/flow_summary.json");
      const long elements = flow.at("elements").get<long>(), dofs = flow.at("dofs").get<long>();
      const int iterations = flow.at("solver_iterations").get<int>();
      const double mesh_s = mesh.at("wall_s").get<double>(), heat_s = heat.at("wall_s").get<double>();
      const double setup_s = flow.at("setup_s").get<double>(), flow_s = flow.at("wall_s").get<double>();
      const double ac = flow.at("ac_mean_velocity_um_s").get<double>();
      std::string verdict = "-";
      nlohmann::json target = nullptr;
      if (const auto t = kTargets.find(p); t != kTargets.end()) {
        const bool ok = r.wall_s <= t->second.wall_s && r.peak_rss_mb <= t->second.rss_mb;
        std::ostringstream os;
        os << (ok ? "met" : "MISSED") << " (<= " << t->second.wall_s << " s, " << t->second.rss_mb / 1024 << " GB)";
        verdict = os.str();
        target = {{"wall_s", t->second.wall_s}, {"peak_rss_mb", t->second.rss_mb}, {"met", ok}};
      }
      std::printf("%-7s %9ld %9ld %5d %7.1f %7.1f %8.1f %8.1f %8.1f %9.0f %5.2f  %s\n", p.c_str(), elements, dofs,
                  iterations, mesh_s, heat_s, setup_s, flow_s, r.wall_s, r.peak_rss_mb, load[0], verdict.c_str());
      std::fflush(stdout);
      csv.add_row({io::CsvCell(p), static_cast<double>(elements), static_cast<double>(dofs),
                   static_cast<double>(iterations), mesh_s, heat_s, setup_s, flow_s, r.wall_s, r.peak_rss_mb, load[0],
                   ac});
      rows.push_back({{"preset", p},
                      {"elements", elements},
                      {"dofs", dofs},
                      {"iterations", iterations},
                      {"solver", flow.at("solver")},
                      {"mesh_s", mesh_s},
                      {"heat_s", heat_s},
                      {"setup_s", setup_s},
                      {"flow_s", flow_s},
                      {"wall_s", r.wall_s},
                      {"peak_rss_mb", r.peak_rss_mb},
                      {"load_1min_before", load[0]},
                      {"ac_mean_velocity_um_s", ac},
                      {"target", target}});
    }
    csv.commit();
    io::write_json_atomic(o.out_dir + "/bench_flow.json",
                          nlohmann::json{{"benchmark", "flow"},
                                         {"command", "aqueous flow --config " + o.config + " --preset P --quiet"},
                                         {"overrides", o.overrides},
                                         {"rows", rows}});
    std::printf("bench: wrote %s/bench_flow.csv and .json\n", o.out_dir.c_str());
    return 0;
  };
  return c;
}

}  // namespace aqueous::app
