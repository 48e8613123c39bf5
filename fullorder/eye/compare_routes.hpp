#pragma once
// The three delivery routes with equal dose on one mesh and flow (paper
// Figures 3-5, §3.3): runs, the merged table and the paper's rankings.
#include "aqueous/common/progress.hpp"
#include "aqueous/eye/eye_model.hpp"
#include "aqueous/eye/transport_run.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace aqueous::eye {

/// Runs injection, implant and lens into out_dir/<route>/ and writes
/// out_dir/compare_routes.csv (t*, retention, CV and AC mean per route) and
/// out_dir/compare_routes.json (per-route key numbers and the checks of the
/// paper's rankings). Returns the JSON.
nlohmann::json run_compare_routes(const scenario::Scenario& sc, const EyeModel& eye, bool snapshots,
                                  const std::string& out_dir, const Log& log);

}  // namespace aqueous::eye
