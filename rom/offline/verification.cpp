// Verification of reduced models against the full order (see verification.hpp).
#include "aqueous/rom/offline/verification.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/io/atomic_file.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/physics/transport_sources.hpp"
#include "aqueous/rom/online/scenario_query.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace aqueous::rom {
namespace {

/// Max over the output times, NaN skipped (CV undefined there; inf: the bound exceeds the
/// mean, i.e. it says nothing, and is reported so).
double max_defined(const std::vector<double>& v) {
  double x = 0.0;
  for (double e : v) x = std::isnan(e) ? x : std::max(x, e);
  return x;
}

}  // namespace

eye::TransportRequest verify_sample(const std::string& route_name, const RouteModel& m, const fem::PointLocator& locator,
                                    double injection_radius_m, std::mt19937_64& rng) {
  const int ac = m.route == Route::injection ? locator.mesh().region_tag("anterior_chamber") : -1;
  const auto region_at = [&](const Eigen::Vector3d& x) { return locator.region_at(x); };
  // the full order checks the scenario's bolus radius, the reduced model's query its own
  std::vector<double> radii = {injection_radius_m};
  if (m.injection && m.injection->radius_m != injection_radius_m) radii.push_back(m.injection->radius_m);
  for (int tries = 0; tries < 10000; ++tries) {
    eye::TransportRequest r = random_trained_request(route_name, m, rng);
    if (m.route != Route::injection) return r;
    const Eigen::Vector3d x = scenario::parse_point_mm(r.location, "--location");
    if (region_at(x) != ac) continue;  // the common miss, without building an error message
    try {
      for (double radius : radii) physics::check_injection_point(region_at, ac, x, radius, r.location);
      return r;
    } catch (const InputError&) {  // the bolus would reach out of the chamber: another point
    }
  }
  throw InputError("verify: no sample point found in the anterior chamber (10 000 draws in the training box)");
}

eye::TransportRequest random_trained_request(const std::string& route_name, const RouteModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const TrainedRange& t = m.trained;
  eye::TransportRequest r;
  r.route = route_name;
  char b[96];
  if (m.route != Route::injection)
    r.timescale_s = t.timescale_min_s * std::pow(t.timescale_max_s / t.timescale_min_s, u(rng));
  if (m.route == Route::implant) {
    std::snprintf(b, sizeof b, "%.4f", t.location_min_deg + (t.location_max_deg - t.location_min_deg) * u(rng));
    r.location = b;
  }
  if (m.route == Route::injection) {
    Eigen::Vector3d x;
    for (int d = 0; d < 3; ++d) x(d) = t.location_min_m(d) + (t.location_max_m(d) - t.location_min_m(d)) * u(rng);
    std::snprintf(b, sizeof b, "%.4f,%.4f,%.4f", x.x() * 1e3, x.y() * 1e3, x.z() * 1e3);
    r.location = b;
  }
  return r;
}

VerifyReport verify_reduced_model(const scenario::Scenario& sc, const FullOrderSetup& fo, const ReducedModel& model,
                                  const VerifySettings& settings, const Log& log) {
  if (settings.samples < 1) throw InputError("--samples must be at least 1");
  std::vector<std::string> route_list = settings.routes;
  if (route_list.empty())
    for (const auto& r : model.routes) route_list.emplace_back(to_string(r.route));
  VerifyReport report;
  nlohmann::json& summary = report.summary;
  std::mt19937_64 rng(settings.seed);
  const std::vector<OutputFunctional> cv_functionals(fo.outputs.begin() + 1, fo.outputs.end());  // q1..q4
  const fem::PointLocator locator(fo.eye.mesh());
  for (const auto& route_name : route_list) {
    const Route route = route_from_string(route_name, "--routes");
    const RouteModel& m = model.route(route);
    RouteEvaluator ev = model.evaluator(route);
    double max_rel = 0, max_ret = 0, max_cv = 0, eff_min = 1e300, eff_max = 0, min_speed = 1e300, max_rom_ms = 0;
    double max_rom_ms_outputs = 0, max_rom_ms_outputs_only = 0, min_speed_outputs_only = 1e300, max_rom_ms_first = 0;
    int n_under = 0;
    std::vector<Query> lean_queries;  // per sample, for the timed batch below
    const std::size_t first_sample = report.samples.size();
    for (int k = 0; k < settings.samples; ++k) {
      eye::TransportRequest r = verify_sample(route_name, m, locator, sc.transport.injection_radius_m, rng);
      r.write_snapshots = false;
      r.keep_states = true;
      Stopwatch full_clock;
      const eye::TransportRun full =
          eye::run_transport(sc, fo.eye, r, (settings.runs_dir / (route_name + "-" + std::to_string(k))).string(), no_log);
      const double full_s = full_clock.seconds();
      ResolvedQuery rq = resolve_query(sc, m, r);
      rq.query.keep_states = true;
      rq.query.enrich_field = settings.enrich_field;
      rq.query.enrichment_vectors = settings.enrichment_vectors;
      const QueryResult res = ev.evaluate(rq.query);
      Query q_timed = rq.query;  // the timed query keeps no states
      q_timed.keep_states = false;
      // right after the full-order run, which has pushed the model's data out of the caches
      const double rom_ms_first = ev.evaluate(q_timed).solve_s * 1e3;
      lean_queries.push_back(q_timed);
      const TrueError te = true_error(m, res, full.states, model.mass, rq.query.dose, cv_functionals);
      const double retention_estimate = max_defined(res.retention_error), cv_estimate = max_defined(res.cv_error);
      const double eff = te.relative_field_error > 0 ? res.relative_field_error / te.relative_field_error : 0.0;
      max_rel = std::max(max_rel, te.relative_field_error);
      max_ret = std::max(max_ret, te.max_retention_error);
      max_cv = std::max(max_cv, te.max_cv_error);
      eff_min = std::min(eff_min, eff);
      eff_max = std::max(eff_max, eff);
      if (eff < 1.0) ++n_under;
      max_rom_ms_first = std::max(max_rom_ms_first, rom_ms_first);
      VerifySample s;
      s.route = route_name;
      s.sample = k;
      s.timescale_s = rq.query.timescale_s;
      s.location = rq.location_text;
      s.rank = m.rank();
      s.true_rel_l2 = te.relative_field_error;
      s.estimate_rel_l2 = res.relative_field_error;
      s.effectivity = eff;
      s.max_abs_retention_error = te.max_retention_error;
      s.retention_error_estimate = retention_estimate;
      s.max_abs_cv_error = te.max_cv_error;
      s.cv_error_estimate = cv_estimate;
      s.full_order_s = full_s;
      s.rom_ms_first = rom_ms_first;
      report.samples.push_back(s);
      char msg[240];
      std::snprintf(msg, sizeof msg,
                    "verify %s %d/%d (T %.3g s, L %s): rel L2 %.2e, estimate %.2e (eff %.2f), retention %.2e (est %.1e), CV %.2e (est %.1e), %.1f s vs %.3f ms (first query)",
                    route_name.c_str(), k + 1, settings.samples, rq.query.timescale_s, rq.location_text.c_str(),
                    te.relative_field_error, res.relative_field_error, eff, te.max_retention_error, retention_estimate,
                    te.max_cv_error, cv_estimate, full_s, rom_ms_first);
      log(msg);
    }
    // The speed-up is of a query among others, as in an exploration or bench rom: the samples'
    // queries as one batch after the full-order runs, one untimed pass and one timed. Right
    // after its full-order run (rom_ms_first) a query finds little of the model's data in the
    // caches (docs/rom.md measures both).
    for (const Query& q : lean_queries) (void)ev.evaluate(q);
    for (std::size_t k = 0; k < lean_queries.size(); ++k) {
      VerifySample& s = report.samples[first_sample + k];
      Query q_timed = lean_queries[k];
      const double rom_s = ev.evaluate(q_timed).solve_s;
      q_timed.estimate = false;
      const double rom_ms_outputs = ev.evaluate(q_timed).solve_s * 1e3;  // no estimate
      // retention + CV with their bounds, no field (Query::field: the injection skips the trajectory)
      q_timed.estimate = true;
      q_timed.field = false;
      const double outputs_only_s = ev.evaluate(q_timed).solve_s;
      s.rom_ms = rom_s * 1e3;
      s.rom_ms_without_estimate = rom_ms_outputs;
      s.speed_up = s.full_order_s / std::max(rom_s, 1e-9);
      s.rom_ms_outputs_only = outputs_only_s * 1e3;
      s.speed_up_outputs_only = s.full_order_s / std::max(outputs_only_s, 1e-9);
      min_speed = std::min(min_speed, s.speed_up);
      max_rom_ms = std::max(max_rom_ms, s.rom_ms);
      max_rom_ms_outputs = std::max(max_rom_ms_outputs, rom_ms_outputs);
      max_rom_ms_outputs_only = std::max(max_rom_ms_outputs_only, s.rom_ms_outputs_only);
      min_speed_outputs_only = std::min(min_speed_outputs_only, s.speed_up_outputs_only);
    }
    summary["routes"][route_name] = {
        {"samples", settings.samples}, {"rank", m.rank()},
        {"max_true_rel_l2", max_rel}, {"max_abs_retention_error", max_ret}, {"max_abs_cv_error", max_cv},
        {"effectivity_min", eff_min}, {"effectivity_max", eff_max}, {"samples_estimate_below_true", n_under},
        {"min_speed_up", min_speed}, {"max_rom_ms", max_rom_ms}, {"max_rom_ms_first", max_rom_ms_first}, {"max_rom_ms_without_estimate", max_rom_ms_outputs},
        {"max_rom_ms_outputs_only", max_rom_ms_outputs_only}, {"min_speed_up_outputs_only", min_speed_outputs_only},
        {"targets", {{"retention_le_0.01", max_ret <= 0.01}, {"cv_le_0.02", max_cv <= 0.02},
                     {"rel_l2_le_0.02", max_rel <= 0.02},
                     {"effectivity_in_[1/1.5,20]", eff_min >= 1 / 1.5 && eff_max <= 20},
                     {"query_le_1ms", max_rom_ms_outputs <= 1.0}, {"query_with_estimate_le_1ms", max_rom_ms <= 1.0},
                     {"speed_up_ge_1e4", min_speed >= 1e4},
                     {"outputs_only_query_le_1ms", max_rom_ms_outputs_only <= 1.0},
                     {"outputs_only_speed_up_ge_1e4", min_speed_outputs_only >= 1e4}}}};
  }
  summary["seed"] = settings.seed;
  summary["mesh_preset"] = sc.mesh_preset;
  return report;
}

nlohmann::json write_verify_files(const VerifyReport& report, const std::string& rom_path,
                                  const std::filesystem::path& out_dir) {
  io::ensure_output_dir(out_dir);
  io::CsvWriter csv(out_dir / "verify.csv",
                    {"route", "sample", "timescale_s", "location", "rank", "true_rel_l2", "estimate_rel_l2",
                     "effectivity", "max_abs_retention_error", "retention_error_estimate", "max_abs_cv_error",
                     "cv_error_estimate", "full_order_s", "rom_ms", "rom_ms_without_estimate", "speed_up",
                     "rom_ms_outputs_only", "speed_up_outputs_only", "rom_ms_first"});
  for (const VerifySample& x : report.samples)
    csv.add_row({io::CsvCell(x.route), double(x.sample), x.timescale_s, io::CsvCell(x.location), double(x.rank),
                 x.true_rel_l2, x.estimate_rel_l2, x.effectivity, x.max_abs_retention_error, x.retention_error_estimate,
                 x.max_abs_cv_error, x.cv_error_estimate, x.full_order_s, x.rom_ms, x.rom_ms_without_estimate,
                 x.speed_up, x.rom_ms_outputs_only, x.speed_up_outputs_only, x.rom_ms_first});
  nlohmann::json summary = report.summary;
  csv.commit();
  summary["rom"] = rom_path;
  io::write_json_atomic(out_dir / "verify.json", summary);
  return summary;
}

}  // namespace aqueous::rom
