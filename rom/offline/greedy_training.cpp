// Greedy training of the reduced models (see greedy_training.hpp).
#include "aqueous/rom/offline/greedy_training.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/io/atomic_file.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/eye/eye_model.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/rom/offline/bolus_transients.hpp"
#include "aqueous/rom/offline/pod.hpp"
#include "aqueous/rom/online/scenario_query.hpp"
#include "aqueous/rom/sources.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <numbers>
#include <random>

namespace aqueous::rom {
namespace fs = std::filesystem;
namespace {

std::vector<double> log_space(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(n == 1 ? std::sqrt(lo * hi) : lo * std::pow(hi / lo, double(i) / (n - 1)));
  return v;
}
std::vector<double> lin_space(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(n == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (n - 1));
  return v;
}
std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}


/// Bounding box of the injection candidates [m].
std::array<Eigen::Vector3d, 2> candidate_box(const std::vector<eye::TransportRequest>& candidates) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& c : candidates) {
    const Eigen::Vector3d x = scenario::parse_point_mm(c.location, "training point");
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  return {lo, hi};
}

/// POD modes of the early transients of `n_boluses` boluses at random points of the box inside the
/// anterior chamber (rom/offline/bolus_transients.hpp), at the reference flow of the first run.
Eigen::MatrixXd injection_transient_modes(const FullOrderSetup& fo, const RouteSources& sources,
                                          const SnapshotRun& first, const std::array<Eigen::Vector3d, 2>& box,
                                          const TrainSettings& s, const Log& log) {
  Stopwatch clock;
  const int n = fo.ops.n_dofs();
  const int ac = fo.eye.mesh().region_tag("anterior_chamber");
  const Eigen::MatrixXd unit = Eigen::VectorXd::Constant(n, 1.0 / std::sqrt(fo.ops.mass.sum()));
  const InjectionProjector projector(fo.mesh, fo.ops.mass, unit, sources.injection_radius_m);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd c0 = Eigen::MatrixXd::Zero(n, s.transient_boluses);
  for (int b = 0, tries = 0; b < s.transient_boluses; ++tries) {
    if (tries > 1000 * s.transient_boluses) throw InputError("train: no bolus point inside the anterior chamber in the training box");
    Eigen::Vector3d x;
    for (int d = 0; d < 3; ++d) x(d) = box[0](d) + u(rng) * (box[1](d) - box[0](d));
    if (projector.locate(x) < 0) continue;
    InjectionProjector::Result r;
    try {
      r = projector.project(x, 1.0);
    } catch (const InputError&) {
      continue;
    }
    if (r.region != ac) continue;
    for (std::size_t m = 0; m < r.dofs.size(); ++m) c0(r.dofs[m], b) = r.values(static_cast<Eigen::Index>(m));
    ++b;
  }
  ReferenceFlow flow{first.velocity_coefficients, first.diffusivity_m2_s, first.form};
  if (first.times_s.size() < 2) throw InputError("train: the injection runs need at least two output times");
  const Eigen::MatrixXd states = bolus_transients(fo.ops, flow, c0, first.times_s[1] - first.times_s[0]);
  PodOptions po;
  po.energy_tolerance = 1e-14;
  po.max_rank = s.transient_modes;
  const PodResult p = pod(states, fo.ops.mass, po);
  char msg[200];
  std::snprintf(msg, sizeof msg, "train injection: %d bolus transients, %d states, %d POD modes (discarded energy %.2e), %.1f s",
                s.transient_boluses, static_cast<int>(states.cols()), p.rank,
                p.total_energy > 0 ? p.discarded_energy / p.total_energy : 0.0, clock.seconds());
  log(msg);
  return p.basis;
}

}  // namespace

std::string run_tag(const eye::TransportRequest& r) {
  std::string tag = r.route + "/";
  if (r.timescale_s) tag += "T" + fmt("%.6e", *r.timescale_s);
  if (!r.location.empty()) {
    std::string loc = r.location;
    std::replace(loc.begin(), loc.end(), ',', '_');
    tag += (r.timescale_s ? "_L" : "L") + loc;
  }
  return tag;
}

std::vector<eye::TransportRequest> training_candidates(const FullOrderSetup& fo,
                                                  const std::string& route, const TrainSettings& s) {
  std::vector<eye::TransportRequest> out;
  auto make = [&](std::optional<double> T, std::string loc) {
    eye::TransportRequest r;
    r.route = route;
    r.timescale_s = T;
    r.location = std::move(loc);
    return r;
  };
  if (route == "implant") {
    for (double T : log_space(s.implant_timescale_s[0], s.implant_timescale_s[1], s.n_timescales))
      for (double a : lin_space(s.implant_angle_deg[0], s.implant_angle_deg[1], s.n_angles))
        out.push_back(make(T, fmt("%.6g", a)));
  } else if (route == "lens") {
    for (double T : log_space(s.lens_timescale_s[0], s.lens_timescale_s[1], s.n_lens_timescales)) out.push_back(make(T, ""));
  } else {
    const auto& g = fo.eye.geometry;
    const fem::PointLocator locator(fo.eye.mesh());
    const int ac = fo.eye.mesh().region_tag("anterior_chamber");
    auto add_point = [&](double r, double phi) {
      const double bottom = std::max(0.0, r < g.ciliary_radius_m ? g.lens_z(r) : 0.0);
      const double z = 0.5 * (bottom + g.cornea_z(r));
      const Eigen::Vector3d x(-r * std::cos(phi), r * std::sin(phi), z);  // angle from 6 o'clock towards +y
      if (locator.region_at(x) != ac) return;
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.4f,%.4f,%.4f", x.x() * 1e3, x.y() * 1e3, x.z() * 1e3);
      out.push_back(make(std::nullopt, buf));
    };
    add_point(0.0, 0.0);
    for (double r : {1.5e-3, 3.0e-3})
      for (int k = 0; k < 6; ++k) add_point(r, k * std::numbers::pi / 3);
  }
  return out;
}

void check_train_settings(const TrainSettings& s) {
  if (s.routes.empty()) throw InputError("--routes: no route to train");
  for (const auto& r : s.routes) route_from_string(r, "--routes");
  for (Route r : {Route::implant, Route::lens, Route::injection}) {
    const RouteTraining& t = s.of(r);
    const std::string name(to_string(r));
    if (!(t.tolerance > 0) || !std::isfinite(t.tolerance)) throw InputError("--tol (" + name + "): must be positive and finite");
    if (!(t.pod_tolerance > 0 && t.pod_tolerance < 1)) throw InputError("--pod-tol (" + name + "): must be in (0, 1)");
    if (!(t.calibration_target >= 0) || !std::isfinite(t.calibration_target))
      throw InputError("--calibrate (" + name + "): must be >= 0 and finite");
    if (t.max_runs < 3) throw InputError("--max-runs " + std::to_string(t.max_runs) + ": at least 3 runs per route");
  }
  auto range = [](const std::array<double, 2>& r, const char* key, double lo, double hi) {
    if (!(std::isfinite(r[0]) && std::isfinite(r[1]) && r[0] < r[1] && r[0] >= lo && r[1] <= hi))
      throw InputError(std::string(key) + " " + std::to_string(r[0]) + ":" + std::to_string(r[1]) + ": expected lo < hi within [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  range(s.implant_timescale_s, "--implant-timescale-s", std::numeric_limits<double>::min(), std::numeric_limits<double>::max());
  range(s.lens_timescale_s, "--lens-timescale-s", std::numeric_limits<double>::min(), std::numeric_limits<double>::max());
  range(s.implant_angle_deg, "--implant-location-deg", -180.0, 180.0);
  if (s.n_timescales < 2 || s.n_angles < 4 || s.n_lens_timescales < 3)
    throw InputError("--n-timescales >= 2, --n-angles >= 4 and --n-lens-timescales >= 3 are needed");
  if (!(s.implant_grid_step_deg > 0) || !std::isfinite(s.implant_grid_step_deg))
    throw InputError("--implant-grid-step-deg: must be positive and finite");
  if (s.transient_boluses < 0 || s.transient_modes < 0) throw InputError("--transient-boluses / --transient-modes: must be >= 0");
}

ReducedModel train_reduced_model(const scenario::Scenario& sc, const FullOrderSetup& fo, const TrainSettings& s,
                                      const Log& log, nlohmann::json& report) {
  check_train_settings(s);
  ReducedModel model;
  model.mesh_checksum = fo.eye.mesh_checksum;
  model.mass = fo.ops.mass;
  model.mesh = fo.mesh;
  model.trained_eye_inputs = eye::eye_inputs(sc);
  for (const auto& route_name : s.routes) {
    const Route route = route_from_string(route_name, "--routes");
    const auto candidates = training_candidates(fo, route_name, s);
    if (candidates.size() < 3) throw InputError("train: fewer than 3 training points for route " + route_name);
    RouteSources sources = route == Route::implant
                                    ? route_sources(route, sc, fo, s.implant_angle_deg[0], s.implant_angle_deg[1], s.implant_grid_step_deg)
                                    : route_sources(route, sc, fo);
    if (route == Route::implant) precompute_implant_sources(sources);
    TrainOptions topt;
    const RouteTraining& rt = s.of(route);
    topt.pod.energy_tolerance = rt.pod_tolerance;
    topt.build.outputs = fo.outputs;
    topt.injection_handover = route == Route::injection && s.transient_boluses > 0;

    // start: centre and two opposite corners of the set
    std::vector<int> chosen;
    if (route == Route::implant) {
      const int nt = s.n_timescales, na = s.n_angles;
      chosen = {(nt / 2) * na + na / 2, 0, nt * na - 1};
    } else {
      chosen = {static_cast<int>(candidates.size()) / 2, 0, static_cast<int>(candidates.size()) - 1};
    }
    SnapshotStore store;
    Stopwatch full_clock_total;
    double full_order_s = 0.0;
    auto run = [&](int index) {
      const eye::TransportRequest& r = candidates[index];
      const fs::path dir = s.work_dir / run_tag(r);
      std::error_code ec;
      if (!fs::is_regular_file(dir / "transport.h5", ec)) {
        log("train " + route_name + ": full-order run " + run_tag(r));
        Stopwatch clock;
        eye::run_transport(sc, fo.eye, r, dir.string(), no_log);
        full_order_s += clock.seconds();
      } else {
        log("train " + route_name + ": reusing " + (dir / "transport.h5").string());
      }
      store.add(dir / "transport.h5");
    };
    for (int i : chosen) run(i);
    if (route == Route::injection && s.transient_boluses > 0)
      sources.injection_transient_modes =
          injection_transient_modes(fo, sources, store.run(0), candidate_box(candidates), s, log);

    nlohmann::json steps = nlohmann::json::array();
    RouteModel rm;
    for (;;) {
      rm = train_route(store, route, fo.ops, sources, topt);
      RouteEvaluator ev(rm, &model.mesh, &model.mass);
      double worst = -1.0;
      int worst_i = -1;
      for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
        if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
        ResolvedQuery rq = resolve_query(sc, rm, candidates[i]);
        const QueryResult res = ev.evaluate(rq.query);
        if (res.relative_field_error > worst) worst = res.relative_field_error, worst_i = i;
      }
      char msg[200];
      std::snprintf(msg, sizeof msg, "train %s: %d runs, rank %d, max estimate over the set %.3e%s", route_name.c_str(),
                    store.n_runs(), rm.rank(), worst, worst_i >= 0 ? (" at " + run_tag(candidates[worst_i])).c_str() : "");
      log(msg);
      steps.push_back({{"runs", store.n_runs()}, {"rank", rm.rank()}, {"max_estimate", worst},
                       {"worst", worst_i >= 0 ? run_tag(candidates[worst_i]) : ""}});
      if (worst_i < 0 || worst <= rt.tolerance || store.n_runs() >= rt.max_runs) break;
      chosen.push_back(worst_i);
      run(worst_i);
    }
    // leave-one-out calibration of the estimator (rom/offline/route_training.hpp): the smallest
    // effectivity on a run left out of training is set to the route's calibration_target
    nlohmann::json cal_json;
    if (rt.calibration_target > 0 && store.n_runs() >= 3) {
      log("train " + route_name + ": leave-one-out calibration of the estimator");
      const Calibration cal = leave_one_out(store, route, fo.ops, sources, topt, rt.calibration_target);
      rm.estimator.calibration = cal.factor;
      rm.estimator.enriched_calibration = cal.enriched_factor;
      cal_json = {{"factor", cal.factor}, {"true_errors", cal.true_errors}, {"estimates", cal.estimates},
                  {"effectivities", cal.effectivities}};
      if (!cal.enriched_effectivities.empty())
        cal_json["enriched"] = {{"factor", cal.enriched_factor}, {"true_errors", cal.enriched_true_errors},
                                {"estimates", cal.enriched_estimates}, {"effectivities", cal.enriched_effectivities}};
    }
    // injection: outputs for any point from the adjoint of each output (rom/output_adjoint.hpp)
    nlohmann::json adjoint_json;
    if (route == Route::injection) {
      log("train injection: adjoint runs of the fluid mass and the " + std::to_string(fo.outputs.size()) + " outputs");
      std::vector<OutputFunctional> functionals;
      const Eigen::VectorXd fluid = fo.ops.mass * Eigen::VectorXd::Ones(fo.ops.n_dofs());
      functionals.push_back({"fluid", fluid, fluid.sum()});
      for (const auto& o : fo.outputs) functionals.push_back(o);
      rm.injection->dual = compute_output_adjoint(fo.ops, rm.reference, functionals, store.run(0).times_s);
      char msg[160];
      std::snprintf(msg, sizeof msg, "train injection: output adjoint rank %d of %d states, %.1f s", rm.injection->dual.rank(),
                    static_cast<int>(functionals.size()) * rm.injection->dual.n_times(), rm.injection->dual.offline_s);
      log(msg);
      adjoint_json = {{"rank", rm.injection->dual.rank()}, {"offline_s", rm.injection->dual.offline_s},
                      {"max_truncation", rm.injection->dual.truncation.maxCoeff()}};
      // with the bolus transients: the exact projection of c(t_1) from the adjoint of the basis
      // coefficients (rom/route_model.hpp InjectionModel::handover)
      if (s.transient_boluses > 0) {
        const std::vector<double>& t = store.run(0).times_s;
        std::vector<OutputFunctional> phi;
        for (int i = 0; i < rm.rank(); ++i)
          phi.push_back({"phi" + std::to_string(i), Eigen::VectorXd(fo.ops.mass * rm.basis.col(i)), 1.0});
        log("train injection: adjoint of the " + std::to_string(rm.rank()) + " basis coefficients over the first output interval");
        // Crank-Nicolson block (one LU, all r functionals): CVODE on the stacked n x r system
        // did not finish in 35 min on coarse at r = 412 (docs/rom.md)
        AdjointOptions handover_options;
        handover_options.integrator = AdjointOptions::Integrator::crank_nicolson;
        rm.injection->handover = compute_output_adjoint(fo.ops, rm.reference, phi, {t[1]}, handover_options);
        std::snprintf(msg, sizeof msg, "train injection: handover adjoint rank %d of %d states, %.1f s", rm.injection->handover.rank(),
                      rm.rank(), rm.injection->handover.offline_s);
        log(msg);
        adjoint_json["handover"] = {{"rank", rm.injection->handover.rank()}, {"offline_s", rm.injection->handover.offline_s},
                                    {"max_truncation", rm.injection->handover.truncation.maxCoeff()}};
      }
      // the field: per-query enrichment by c0 needs M_eff and A at the reference flow (injection_enrichment.hpp)
      rm.injection->enrichment = make_injection_enrichment(fo.ops, rm.reference);
    }
    // trained ranges: the whole candidate set the estimate was checked on
    if (route == Route::implant) {
      rm.trained.timescale_min_s = s.implant_timescale_s[0], rm.trained.timescale_max_s = s.implant_timescale_s[1];
      rm.trained.location_min_deg = s.implant_angle_deg[0], rm.trained.location_max_deg = s.implant_angle_deg[1];
    } else if (route == Route::lens) {
      rm.trained.timescale_min_s = s.lens_timescale_s[0], rm.trained.timescale_max_s = s.lens_timescale_s[1];
    } else {
      const auto box = candidate_box(candidates);
      rm.trained.location_min_m = box[0], rm.trained.location_max_m = box[1];
    }
    report["routes"][route_name] = {{"runs", store.n_runs()}, {"rank", rm.rank()}, {"steps", steps}, {"calibration", cal_json},
                                    {"adjoint", adjoint_json}, {"full_order_s", full_order_s},
                                    {"offline_s", full_clock_total.seconds()}, {"candidates", candidates.size()}};
    model.set_route(std::move(rm));
  }
  return model;
}

void write_trained_model(const std::filesystem::path& out, const ReducedModel& model, const nlohmann::json& report) {
  if (out.has_parent_path()) io::ensure_output_dir(out.parent_path());
  write_rom_file(out, model);
  io::CsvWriter sv(out.string() + ".singular_values.csv", {"route", "k", "singular_value", "relative"}, 10);
  for (const auto& r : model.routes) {
    const auto& s = r.pod.singular_values;
    for (Eigen::Index k = 0; k < s.size(); ++k)
      sv.add_row({io::CsvCell(std::string(to_string(r.route))), double(k + 1), s(k), s(k) / s(0)});
  }
  sv.commit();
  io::write_json_atomic(out.string() + ".train.json", report);
}

}  // namespace aqueous::rom
