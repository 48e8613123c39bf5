#pragma once
// Accuracy of a reduced model against the full order at parameters it was not trained on.
//
// For each sample (timescale log-uniform, implant angle uniform over the trained range;
// injection points uniform in the trained box, kept if inside the anterior chamber) the
// full order runs (metrics in <runs_dir>/<route>-<k>/, c kept in memory) and the ROM is
// queried at the same output times; true_error gives the relative L2(0,T;M) field error,
// max |retention error|, max |CV error|; the estimate and its effectivity (estimate / true)
// are reported with both wall times and the speed-up, for the full query, the query
// without estimate and the outputs-only query.
#include "aqueous/common/progress.hpp"
#include "aqueous/eye/transport_run.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/rom/offline/full_order_setup.hpp"
#include "aqueous/rom/storage/rom_file.hpp"
#include "aqueous/rom/offline/route_training.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace aqueous::rom {

struct VerifySettings {
  std::vector<std::string> routes;   ///< empty: every route of the model
  int samples = 20;                  ///< per route
  unsigned seed = 1;
  bool enrich_field = false;         ///< injection: Query::enrich_field
  int enrichment_vectors = 1;
  std::filesystem::path runs_dir;    ///< the full-order runs' metrics go to <runs_dir>/<route>-<k>/
};

/// One sample (one row of verify.csv).
struct VerifySample {
  std::string route;
  int sample = 0;
  double timescale_s = 0.0;
  std::string location;
  int rank = 0;
  double true_rel_l2 = 0, estimate_rel_l2 = 0, effectivity = 0;
  double max_abs_retention_error = 0, retention_error_estimate = 0;
  double max_abs_cv_error = 0, cv_error_estimate = 0;
  double full_order_s = 0, rom_ms = 0, rom_ms_without_estimate = 0, speed_up = 0;
  double rom_ms_outputs_only = 0, speed_up_outputs_only = 0;
  double rom_ms_first = 0;  ///< the same query as rom_ms, run first after the full order (cold caches)
};

struct VerifyReport {
  std::vector<VerifySample> samples;
  nlohmann::json summary;            ///< per route: maxima, effectivity range, speed-ups, targets (verify.json)
};

/// @throws InputError for a route the model lacks, samples < 1, or no sample point in the AC
VerifyReport verify_reduced_model(const scenario::Scenario& sc, const FullOrderSetup& fo, const ReducedModel& model,
                                  const VerifySettings& settings, const Log& log);

/// Writes out_dir/verify.csv (one row per sample) and out_dir/verify.json (the summary with
/// "rom": rom_path), each atomically. Returns the JSON written.
nlohmann::json write_verify_files(const VerifyReport& report, const std::string& rom_path,
                                  const std::filesystem::path& out_dir);

/// A request at random trained parameters of a route model: timescale log-uniform,
/// implant angle uniform, injection point uniform in the box of the training points
/// (the caller rejects points outside the anterior chamber).
eye::TransportRequest random_trained_request(const std::string& route_name, const RouteModel& model,
                                             std::mt19937_64& rng);

/// A verification sample: random_trained_request, with injection points redrawn until the
/// full order takes them (inside the "anterior_chamber" of the locator's mesh, the bolus of
/// radius injection_radius_m, and of the model's own radius, clear of its walls:
/// physics::check_injection_point).
/// @throws InputError if 10 000 draws find no such point
eye::TransportRequest verify_sample(const std::string& route_name, const RouteModel& model,
                                    const fem::PointLocator& locator, double injection_radius_m, std::mt19937_64& rng);

}  // namespace aqueous::rom
