// aqueous explore: a reduced model over a grid of release timescale x source location
//, each point with its outputs and estimated errors; CSV + heat maps.
//
// Grid spec: comma-separated axes "name=lo:hi:n[:log]", names timescale_s, location
// (implant angle, deg), x_mm / y_mm / z_mm (injection point; unset coordinates from the
// scenario's point). Per point: time-mean CV over t* in (0, t*_end], peak AC mean
// concentration and its t*, the time the AC mean stays above --target-ng-ml, the
// retention maximum, and the estimates (relative L2 field error, max retention error).
// Two threads, one evaluator each (an evaluator caches per flow and is not thread-safe).
#include "aqueous/common/error.hpp"
#include "common_options.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/eye/transport_run.hpp"
#include "aqueous/rom/online/scenario_query.hpp"
#include "aqueous/rom/rom_file.hpp"

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace aqueous::app {
namespace {

struct Axis {
  std::string name;
  double lo = 0, hi = 0;
  int n = 1;
  bool log = false;
  double value(int i) const {
    if (n == 1) return lo;
    const double f = double(i) / (n - 1);
    return log ? lo * std::pow(hi / lo, f) : lo + (hi - lo) * f;
  }
};

std::vector<Axis> parse_grid(const std::string& spec, rom::Route route) {
  std::vector<Axis> axes;
  std::stringstream ss(spec);
  for (std::string item; std::getline(ss, item, ',');) {
    const auto eq = item.find('=');
    auto bad = [&](const std::string& why) { return InputError("--grid '" + item + "': " + why); };
    if (eq == std::string::npos) throw bad("expected name=lo:hi:n[:log]");
    Axis a;
    a.name = item.substr(0, eq);
    std::vector<std::string> f;
    std::stringstream fs(item.substr(eq + 1));
    for (std::string x; std::getline(fs, x, ':');) f.push_back(x);
    if (f.size() < 3 || f.size() > 4 || (f.size() == 4 && f[3] != "log" && f[3] != "lin"))
      throw bad("expected name=lo:hi:n[:log]");
    try {
      a.lo = std::stod(f[0]);
      a.hi = std::stod(f[1]);
      a.n = std::stoi(f[2]);
    } catch (const std::logic_error&) {
      throw bad("lo, hi must be numbers and n a whole number");
    }
    a.log = f.size() == 4 && f[3] == "log";
    if (a.n < 1 || a.n > 100000 || !(a.lo <= a.hi) || (a.log && !(a.lo > 0)))
      throw bad("expected 1 <= n, lo <= hi, and lo > 0 on a log axis");
    const bool ok = (a.name == "timescale_s" && route != rom::Route::injection) ||
                    (a.name == "location" && route == rom::Route::implant) ||
                    ((a.name == "x_mm" || a.name == "y_mm" || a.name == "z_mm") && route == rom::Route::injection);
    if (!ok) throw bad("axis '" + a.name + "' does not apply to this route (timescale_s, location for implant; x_mm, y_mm, z_mm for injection)");
    axes.push_back(a);
  }
  if (axes.empty() || axes.size() > 3) throw InputError("--grid '" + spec + "': expected one to three axes");
  return axes;
}

}  // namespace

Command add_explore_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("explore", "evaluate a reduced model over a parameter grid: CSV + heat maps with error estimates");
  auto opts = std::make_shared<ScenarioOptions>();
  auto rom_path = std::make_shared<std::string>();
  auto route_name = std::make_shared<std::string>("implant");
  auto grid = std::make_shared<std::string>();
  auto target = std::make_shared<double>(1.0);
  auto no_figures = std::make_shared<bool>(false);
  auto outputs_only = std::make_shared<bool>(false);
  add_scenario_options(*cmd, *opts);
  cmd->add_option("--rom", *rom_path, "ROM file written by aqueous train")->required();
  cmd->add_option("--route", *route_name, "delivery route")->capture_default_str();
  cmd->add_option("--grid", *grid, "axes name=lo:hi:n[:log], e.g. \"timescale_s=1e6:1e8:40:log,location=-60:60:25\"")
      ->required();
  cmd->add_option("--target-ng-ml", *target, "concentration whose time above it is reported [ng/mL]")->capture_default_str();
  cmd->add_flag("--no-figures", *no_figures, "do not call scripts/figures.py for the heat maps");
  cmd->add_flag("--outputs-only", *outputs_only,
                "the outputs and their bounds only: the injection (output adjoint) skips the field; estimate_rel_l2 is NaN");
  cmd->footer(
      "Writes DIR/explore.csv (one row per grid point: parameters, cv_time_mean, peak_mean_ac_ng_ml, t_star_of_peak,\n"
      "time_above_target_s, retention_max, estimated relative L2 field error and max retention error, warnings)\n"
      "and DIR/explore.json; heat maps DIR/figures/explore_*.png via /usr/bin/python3 scripts/figures.py DIR.\n"
      "Example: aqueous explore --rom out/rom.h5 --route implant --grid \"timescale_s=1e6:1e8:40:log,location=-60:60:25\" --out out/explore");
  return {cmd, [=]() {
            const rom::ReducedModel model = rom::read_rom_file(*rom_path);
            const rom::Route route = rom::route_from_string(*route_name, "--route");
            const rom::RouteModel& m = model.route(route);
            const auto axes = parse_grid(*grid, route);
            const auto sc = opts->load();
            long n_points = 1;
            for (const auto& a : axes) n_points *= a.n;
            if (n_points > 2000000) throw InputError("--grid: " + std::to_string(n_points) + " points, at most 2e6");
            if (route != rom::Route::injection)
              for (const auto& a : axes)
                if (a.name == "timescale_s" && (a.lo < m.trained.timescale_min_s / 10 || a.hi > m.trained.timescale_max_s * 10))
                  throw InputError("--grid timescale_s " + std::to_string(a.lo) + ":" + std::to_string(a.hi) +
                                   " leaves the hard range of the model (a factor 10 around the trained [" +
                                   std::to_string(m.trained.timescale_min_s) + ", " + std::to_string(m.trained.timescale_max_s) + "] s)");
            io::ensure_output_dir(opts->out_dir);
            struct Row {
              std::vector<double> params;
              double cv = 0, peak = 0, t_peak = 0, above = 0, ret_max = 0, est = 0, est_ret = 0;
              int warnings = 0;
            };
            std::vector<Row> rows(n_points);
            const double to_ng_ml = eye::ng_ml_per_mol_m3(sc);
            const int n_threads = std::min(2, omp_get_max_threads());
            std::vector<rom::RouteEvaluator> evaluators;
            for (int t = 0; t < n_threads; ++t) evaluators.push_back(model.evaluator(route));
            Stopwatch clock;
#pragma omp parallel for num_threads(n_threads) schedule(dynamic, 16)
            for (long p = 0; p < n_points; ++p) {
              rom::RouteEvaluator& ev = evaluators[omp_get_thread_num()];
              Row& row = rows[p];
              eye::TransportRequest r;
              r.route = *route_name;
              Eigen::Vector3d x = sc.transport.injection_location_m * 1e3;
              long rest = p;
              for (const auto& a : axes) {
                const double v = a.value(static_cast<int>(rest % a.n));
                rest /= a.n;
                row.params.push_back(v);
                if (a.name == "timescale_s") r.timescale_s = v;
                if (a.name == "location") r.location = std::to_string(v);
                if (a.name == "x_mm") x.x() = v;
                if (a.name == "y_mm") x.y() = v;
                if (a.name == "z_mm") x.z() = v;
              }
              if (route == rom::Route::injection) r.location = std::to_string(x.x()) + "," + std::to_string(x.y()) + "," + std::to_string(x.z());
              try {
                rom::ResolvedQuery rq = rom::resolve_query(sc, m, r);
                rq.query.field = !*outputs_only;
                const rom::QueryResult res = ev.evaluate(rq.query);
                for (std::size_t k = 0; k < res.times_s.size(); ++k) {
                  double mean_ac = 0;
                  for (const auto& o : res.outputs)
                    if (o.name == "ac") mean_ac = o.mean[k] * to_ng_ml;
                  if (mean_ac > row.peak) row.peak = mean_ac, row.t_peak = res.times_s[k] / rq.t_char_s;
                  row.ret_max = std::max(row.ret_max, res.retention[k]);
                  if (k >= 1) {
                    const double dt = res.times_s[k] - res.times_s[k - 1];
                    double prev = 0;
                    for (const auto& o : res.outputs)
                      if (o.name == "ac") prev = o.mean[k - 1] * to_ng_ml;
                    if (mean_ac >= *target && prev >= *target) row.above += dt;
                  }
                }
                row.cv = eye::time_mean_after_first(res.times_s, res.cv);
                row.est = res.relative_field_error;
                for (double e : res.retention_error) row.est_ret = std::max(row.est_ret, e);
                row.warnings = static_cast<int>(res.warnings.size());
              } catch (const InputError&) {  // e.g. an injection point outside the anterior chamber
                row.cv = row.peak = row.t_peak = row.above = row.ret_max = row.est = row.est_ret = std::nan("");
                row.warnings = -1;
              }
            }
            const double wall = clock.seconds();
            std::vector<std::string> header;
            for (const auto& a : axes) header.push_back(a.name);
            for (const char* h : {"cv_time_mean", "peak_mean_ac_ng_ml", "t_star_of_peak", "time_above_target_s",
                                  "retention_max", "estimate_rel_l2", "estimate_max_retention_error", "warnings"})
              header.push_back(h);
            io::CsvWriter csv(std::filesystem::path(opts->out_dir) / "explore.csv", header, 8);
            long n_warn = 0, n_invalid = 0;
            for (const auto& row : rows) {
              std::vector<double> v = row.params;
              for (double x : {row.cv, row.peak, row.t_peak, row.above, row.ret_max, row.est, row.est_ret, double(row.warnings)})
                v.push_back(x);
              csv.add_row(std::span<const double>(v));
              n_warn += row.warnings > 0;
              n_invalid += row.warnings < 0;
            }
            csv.commit();
            nlohmann::json axes_json = nlohmann::json::array();
            for (const auto& a : axes) axes_json.push_back({{"name", a.name}, {"lo", a.lo}, {"hi", a.hi}, {"n", a.n}, {"log", a.log}});
            const nlohmann::json j = {{"rom", *rom_path}, {"route", *route_name}, {"axes", axes_json},
                                      {"points", n_points}, {"wall_s", wall}, {"threads", n_threads},
                                      {"target_ng_ml", *target}, {"points_with_warnings", n_warn},
                                      {"points_invalid", n_invalid}, {"rank", m.rank()}};
            io::write_json_atomic(std::filesystem::path(opts->out_dir) / "explore.json", j);
            std::printf("explore %s: %ld points in %.2f s (%.3f ms per point, %d threads), %ld outside the trained range, %ld invalid\n",
                        route_name->c_str(), n_points, wall, wall / n_points * 1e3 * n_threads, n_threads, n_warn, n_invalid);
            std::printf("  wrote %s/explore.csv and explore.json\n", opts->out_dir.c_str());
            if (!*no_figures) {
              const std::string script = std::string(AQUEOUS_SOURCE_DIR) + "/scripts/figures.py";
              const std::string call = "/usr/bin/python3 '" + script + "' '" + opts->out_dir + "'";
              if (std::system(call.c_str()) != 0) std::fprintf(stderr, "aqueous explore: figures skipped (%s failed)\n", call.c_str());
            }
            return 0;
          }};
}

}  // namespace aqueous::app
