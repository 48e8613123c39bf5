#pragma once
// Greedy training of the reduced models: full-order snapshot runs
// over a training set of parameters, the next run where the error estimate is
// largest, until the estimate meets the tolerance.
//
// Training set per route (trained ranges stored in the ROM file):
//   implant    timescale log-spaced x angle uniform (default 1e6..1e8 s x -60..60 deg)
//   lens       timescale log-spaced (default 3.6e3..3.6e5 s)
//   injection  points in the anterior chamber: the optical axis and rings at 1.5 and
//              3.0 mm (every 60 deg), at mid-depth between iris (or lens) and cornea
// Start: the centre of the set and two opposite corners (injection: the scenario's
// point and two ring points). Each step trains POD + Galerkin on all runs so far,
// evaluates the estimate at every candidate not yet run (reduced cost) and runs the
// full order at the worst one. Runs are folders work/<route>/<tag>/ with the files of
// `aqueous transport`; a folder whose transport.h5 exists is reused, so a killed
// `train` restarts where it stopped (transport.h5 appears only when complete).
// Optionally (--calibrate T) the estimator is scaled by leave-one-out over the runs
// (rom/offline/route_training.hpp) so that its smallest effectivity on a left-out run is T.
// Injection, optionally (--transient-boluses B): before the greedy, the first output
// intervals of B boluses at random points of the training box (one Crank-Nicolson block
// run, rom/offline/bolus_transients.hpp), POD-compressed and prescribed to the basis.
#include "aqueous/common/progress.hpp"
#include "aqueous/eye/transport_run.hpp"
#include "aqueous/rom/offline/full_order_setup.hpp"
#include "aqueous/rom/storage/rom_file.hpp"
#include "aqueous/rom/offline/route_training.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace aqueous::rom {

/// The greedy's stop, the POD truncation and the estimator calibration of one route.
struct RouteTraining {
  double tolerance = 1e-3;          ///< greedy stop: max estimated relative L2 field error over the set
  int max_runs = 7;                 ///< full-order runs at most
  double pod_tolerance = 1e-5;      ///< discarded / total POD energy
  double calibration_target = 1.5;  ///< > 0: leave-one-out calibration, min effectivity on left-out runs
};

/// The defaults are the settings whose models meet the accuracy, effectivity and speed
/// targets on the coarse eye with the fewest modes (measured by verify, docs/rom.md):
/// every route calibrated by leave-one-out; the implant POD at 3e-5 on a 3 deg source
/// grid (rank ~70, where 1e-6 on 1 deg gave rank 162 and a 40x pessimistic estimate);
/// the lens at 1e-10 with runs to 1e-6 (the CV at short tau needs them); the injection
/// with the early transients of 200 boluses (field error ~1 %, 0.3-0.5 without them).
struct TrainSettings {
  std::vector<std::string> routes = {"injection", "implant", "lens"};
  RouteTraining implant{1e-3, 7, 3e-5, 1.5};
  RouteTraining lens{1e-6, 7, 1e-10, 1.5};
  RouteTraining injection{1e-3, 7, 1e-5, 1.5};
  RouteTraining& of(Route route) { return route == Route::implant ? implant : route == Route::lens ? lens : injection; }
  const RouteTraining& of(Route route) const {
    return route == Route::implant ? implant : route == Route::lens ? lens : injection;
  }
  std::array<double, 2> implant_timescale_s = {1e6, 1e8};
  std::array<double, 2> implant_angle_deg = {-60, 60};
  std::array<double, 2> lens_timescale_s = {3.6e3, 3.6e5};
  int n_timescales = 5, n_angles = 7;
  int n_lens_timescales = 9;          ///< the lens set is one-dimensional: denser
  double implant_grid_step_deg = 3.0;  ///< angle step of the interpolated implant source
  /// injection: early transients of this many boluses at random points of the training box
  /// (rom/offline/bolus_transients.hpp), POD-compressed to at most transient_modes prescribed vectors
  /// (250: a rank of ~270 on the coarse eye, whose field query meets 1e4 speed-up and 1 % error;
  /// 400 cuts the error by a quarter at 1.6x the query time, docs/rom.md)
  int transient_boluses = 200;
  int transient_modes = 250;
  std::filesystem::path work_dir;   ///< run folders
};

/// Every setting in range (finite, positive where it must be, routes known, angles within
/// [-180, 180] deg, lo < hi), so that a bad setting fails before any full-order work.
/// @throws InputError naming the setting (CLI spelling: --tol, --pod-tol, ...)
void check_train_settings(const TrainSettings& settings);

/// Trains every route and returns the model (not yet written). Checks the settings first.
ReducedModel train_reduced_model(const scenario::Scenario& sc, const FullOrderSetup& fo,
                                      const TrainSettings& settings, const Log& log, nlohmann::json& report);

/// Training-set candidates of a route (TransportRequest with timescale / location set).
/// Writes the ROM file `out`, <out>.singular_values.csv (POD decay per route: route, k,
/// singular_value, relative) and <out>.train.json (the training report), each atomically.
void write_trained_model(const std::filesystem::path& out, const ReducedModel& model, const nlohmann::json& report);

std::vector<eye::TransportRequest> training_candidates(const FullOrderSetup& fo,
                                                  const std::string& route, const TrainSettings& settings);

/// Folder name of a run's parameters, e.g. implant/T1e+07_a-30.
std::string run_tag(const eye::TransportRequest& r);

}  // namespace aqueous::rom
