// Route comparison (see compare_routes.hpp). The paper's claims checked here
// (../shared/paper.md §3.3): CV lens < injection < implant (Figure 4);
// retention highest for the injection at t* ~ 0 then decaying, the lens rising
// to an early maximum then declining, the implant a small fraction of the dose
// throughout (Figure 5).
#include "aqueous/eye/compare_routes.hpp"

#include "aqueous/io/json_output.hpp"

#include <algorithm>
#include <filesystem>

namespace aqueous::eye {
namespace fs = std::filesystem;
namespace {

using Column = double MetricsRow::*;
constexpr Column kRetention = &MetricsRow::retention, kMeanAc = &MetricsRow::mean_ac_ng_ml, kCv = &MetricsRow::cv;

/// Time mean of a metric over t* (time_mean_after_first).
double time_mean(const std::vector<MetricsRow>& m, Column col) {
  std::vector<double> t, y;
  for (const auto& row : m) t.push_back(row.t_star), y.push_back(row.*col);
  return time_mean_after_first(t, y);
}

/// The metric at the output time nearest to t*.
double value_at(const std::vector<MetricsRow>& m, Column col, double t_star) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (std::abs(m[i].t_star - t_star) < std::abs(m[best].t_star - t_star)) best = i;
  return m[best].*col;
}

}  // namespace

nlohmann::json run_compare_routes(const scenario::Scenario& sc, const EyeModel& eye, bool snapshots,
                                  const std::string& out_dir, const Log& log) {
  io::ensure_output_dir(out_dir);
  const std::vector<std::string> routes = {"injection", "implant", "lens"};
  std::vector<TransportRun> runs;
  for (const auto& route : routes) {
    log("route " + route);
    TransportRequest r;
    r.route = route;
    r.write_snapshots = snapshots;
    runs.push_back(run_transport(sc, eye, r, (fs::path(out_dir) / route).string(), log));
  }
  const std::size_t n = runs.front().metrics.size();

  std::vector<std::string> header = {"t_star"};
  for (const char* what : {"retention", "cv", "mean_ac_ng_ml"})
    for (const auto& route : routes) header.push_back(std::string(what) + "_" + route);
  io::CsvWriter csv(fs::path(out_dir) / "compare_routes.csv", header, 10);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> row = {runs[0].metrics[i].t_star};
    for (Column col : {kRetention, kCv, kMeanAc})
      for (const auto& run : runs) row.push_back(run.metrics[i].*col);
    csv.add_row(std::span<const double>(row));
  }

  nlohmann::json j;
  j["scenario"] = sc.name;
  j["mesh_preset"] = sc.mesh_preset;
  j["dose_ug"] = sc.drug.dose_kg * 1e9;
  for (std::size_t k = 0; k < routes.size(); ++k) {
    const auto& m = runs[k].metrics;
    std::size_t peak = 0;
    for (std::size_t i = 0; i < m.size(); ++i)
      if (m[i].retention > m[peak].retention * (1 + 1e-9)) peak = i;  // round-off must not move the peak
    j["routes"][routes[k]] = {
        {"t_char_s", runs[k].params.t_char_s},
        {"timescale_s", runs[k].params.timescale_s},
        {"location", runs[k].params.location_text},
        {"cv_time_mean", time_mean(m, kCv)},
        {"cv_at_t_star", {{"0.1", value_at(m, kCv, 0.1)}, {"0.5", value_at(m, kCv, 0.5)}, {"1", value_at(m, kCv, 1.0)}}},
        {"retention_at_t_star", {{"0", m.front().retention}, {"0.5", value_at(m, kRetention, 0.5)},
                                 {"1", value_at(m, kRetention, 1.0)}, {"2", m.back().retention}}},
        {"retention_max", m[peak].retention},
        {"t_star_of_retention_max", m[peak].t_star},
        {"mean_ac_ng_ml_time_mean", time_mean(m, kMeanAc)},
        {"mass_balance_max_rel_error", runs[k].summary["mass_balance_max_rel_error"]},
        {"wall_s", runs[k].summary["wall_s"]}};
  }
  const auto& R = j["routes"];
  const double cv_inj = R["injection"]["cv_time_mean"], cv_imp = R["implant"]["cv_time_mean"],
               cv_lens = R["lens"]["cv_time_mean"];
  const double t_lens_max = R["lens"]["t_star_of_retention_max"];
  const double lens_max = R["lens"]["retention_max"], lens_end = R["lens"]["retention_at_t_star"]["2"];
  const double inj0 = R["injection"]["retention_at_t_star"]["0"], inj_end = R["injection"]["retention_at_t_star"]["2"];
  const double imp_max = R["implant"]["retention_max"];
  j["paper_checks"] = {
      {"cv_lens_lt_injection_lt_implant", cv_lens < cv_inj && cv_inj < cv_imp},
      {"injection_highest_at_t0_then_decays",
       inj0 >= R["implant"]["retention_at_t_star"]["0"].get<double>() &&
           inj0 >= R["lens"]["retention_at_t_star"]["0"].get<double>() && inj_end < inj0},
      {"lens_early_maximum_then_declines", t_lens_max > 0 && t_lens_max < 1.0 && lens_end < lens_max},
      {"implant_small_fraction", imp_max < 0.1},
      {"definition",
       "CV compared by its time mean over t* in (0, t*_end]; 'small fraction' = max retention < 0.1 of the dose; "
       "'early maximum' = at t* < 1"}};
  csv.commit();
  io::write_json_atomic(fs::path(out_dir) / "compare_routes.json", j);
  return j;
}

}  // namespace aqueous::eye
