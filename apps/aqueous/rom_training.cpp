// Greedy training of the reduced models (see rom_training.hpp).
#include "rom_training.hpp"

#include "common/error.hpp"
#include "common_options.hpp"
#include "fem/point_locator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace aqueous::app {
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

}  // namespace

std::string run_tag(const TransportRequest& r) {
  std::string tag = r.route + "/";
  if (r.timescale_s) tag += "T" + fmt("%.6e", *r.timescale_s);
  if (!r.location.empty()) {
    std::string loc = r.location;
    std::replace(loc.begin(), loc.end(), ',', '_');
    tag += (r.timescale_s ? "_L" : "L") + loc;
  }
  return tag;
}

std::vector<TransportRequest> training_candidates(const FullOrderSetup& fo,
                                                  const std::string& route, const TrainSettings& s) {
  std::vector<TransportRequest> out;
  auto make = [&](std::optional<double> T, std::string loc) {
    TransportRequest r;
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
      const auto loc = locator.locate(x, 1e-9);
      if (!loc || fo.eye.mesh().cell_region[loc->cell] != ac) return;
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

rom::ReducedModel train_reduced_model(const scenario::Scenario& sc, const FullOrderSetup& fo, const TrainSettings& s,
                                      const Log& log, nlohmann::json& report) {
  rom::ReducedModel model;
  model.mesh_checksum = fo.eye.mesh_checksum;
  model.mass = fo.ops.mass;
  model.mesh = fo.mesh;
  for (const auto& route_name : s.routes) {
    const rom::Route route = rom::route_from_string(route_name, "--routes");
    const auto candidates = training_candidates(fo, route_name, s);
    if (candidates.size() < 3) throw InputError("train: fewer than 3 training points for route " + route_name);
    rom::RouteSources sources = route == rom::Route::implant
                                    ? route_sources(route, sc, fo, s.implant_angle_deg[0], s.implant_angle_deg[1], s.implant_grid_step_deg)
                                    : route_sources(route, sc, fo);
    if (route == rom::Route::implant) rom::precompute_implant_sources(sources);
    rom::TrainOptions topt;
    topt.pod.energy_tolerance = s.pod_tolerance;
    topt.build.outputs = fo.outputs;

    // start: centre and two opposite corners of the set
    std::vector<int> chosen;
    if (route == rom::Route::implant) {
      const int nt = s.n_timescales, na = s.n_angles;
      chosen = {(nt / 2) * na + na / 2, 0, nt * na - 1};
    } else {
      chosen = {static_cast<int>(candidates.size()) / 2, 0, static_cast<int>(candidates.size()) - 1};
    }
    rom::SnapshotStore store;
    Stopwatch full_clock_total;
    double full_order_s = 0.0;
    auto run = [&](int index) {
      const TransportRequest& r = candidates[index];
      const fs::path dir = s.work_dir / run_tag(r);
      std::error_code ec;
      if (!fs::is_regular_file(dir / "transport.h5", ec)) {
        log("train " + route_name + ": full-order run " + run_tag(r));
        Stopwatch clock;
        run_transport_step(sc, fo.eye, r, dir.string(), [](const std::string&) {});
        full_order_s += clock.seconds();
      } else {
        log("train " + route_name + ": reusing " + (dir / "transport.h5").string());
      }
      store.add(dir / "transport.h5");
    };
    for (int i : chosen) run(i);

    nlohmann::json steps = nlohmann::json::array();
    rom::RouteModel rm;
    for (;;) {
      rm = rom::train_route(store, route, fo.ops, sources, topt);
      rom::RouteEvaluator ev(rm, &model.mesh, &model.mass);
      double worst = -1.0;
      int worst_i = -1;
      for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
        if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
        ResolvedQuery rq = resolve_query(sc, rm, candidates[i]);
        const rom::QueryResult res = ev.evaluate(rq.query);
        if (res.relative_field_error > worst) worst = res.relative_field_error, worst_i = i;
      }
      char msg[200];
      std::snprintf(msg, sizeof msg, "train %s: %d runs, rank %d, max estimate over the set %.3e%s", route_name.c_str(),
                    store.n_runs(), rm.rank(), worst, worst_i >= 0 ? (" at " + run_tag(candidates[worst_i])).c_str() : "");
      log(msg);
      steps.push_back({{"runs", store.n_runs()}, {"rank", rm.rank()}, {"max_estimate", worst},
                       {"worst", worst_i >= 0 ? run_tag(candidates[worst_i]) : ""}});
      if (worst_i < 0 || worst <= s.tolerance || store.n_runs() >= s.max_runs) break;
      chosen.push_back(worst_i);
      run(worst_i);
    }
    // leave-one-out calibration of the estimator (rom/route_model.hpp): the smallest
    // effectivity on a run left out of training is set to calibration_target
    nlohmann::json cal_json;
    if (s.calibration_target > 0 && store.n_runs() >= 3) {
      log("train " + route_name + ": leave-one-out calibration of the estimator");
      const rom::Calibration cal = rom::leave_one_out(store, route, fo.ops, sources, topt, s.calibration_target);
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
    if (route == rom::Route::injection) {
      log("train injection: adjoint runs of the fluid mass and the " + std::to_string(fo.outputs.size()) + " outputs");
      std::vector<rom::OutputFunctional> functionals;
      const Eigen::VectorXd fluid = fo.ops.mass * Eigen::VectorXd::Ones(fo.ops.n_dofs());
      functionals.push_back({"fluid", fluid, fluid.sum()});
      for (const auto& o : fo.outputs) functionals.push_back(o);
      rm.dual = rom::compute_output_adjoint(fo.ops, rm.reference, functionals, store.run(0).times_s);
      char msg[160];
      std::snprintf(msg, sizeof msg, "train injection: output adjoint rank %d of %d states, %.1f s", rm.dual.rank(),
                    static_cast<int>(functionals.size()) * rm.dual.n_times(), rm.dual.offline_s);
      log(msg);
      adjoint_json = {{"rank", rm.dual.rank()}, {"offline_s", rm.dual.offline_s},
                      {"max_truncation", rm.dual.truncation.maxCoeff()}};
      // the field: per-query enrichment by c0 needs M_eff and A at the reference flow (injection_enrichment.hpp)
      rm.enrichment = rom::make_injection_enrichment(fo.ops, rm.reference);
    }
    // trained ranges: the whole candidate set the estimate was checked on
    if (route == rom::Route::implant) {
      rm.trained.timescale_min_s = s.implant_timescale_s[0], rm.trained.timescale_max_s = s.implant_timescale_s[1];
      rm.trained.location_min_deg = s.implant_angle_deg[0], rm.trained.location_max_deg = s.implant_angle_deg[1];
    } else if (route == rom::Route::lens) {
      rm.trained.timescale_min_s = s.lens_timescale_s[0], rm.trained.timescale_max_s = s.lens_timescale_s[1];
    } else {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
      for (const auto& c : candidates) {
        const Eigen::Vector3d x = scenario::parse_point_mm(c.location, "training point");
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
      }
      rm.trained.location_min_m = lo, rm.trained.location_max_m = hi;
    }
    report["routes"][route_name] = {{"runs", store.n_runs()}, {"rank", rm.rank()}, {"steps", steps}, {"calibration", cal_json},
                                    {"adjoint", adjoint_json}, {"full_order_s", full_order_s},
                                    {"offline_s", full_clock_total.seconds()}, {"candidates", candidates.size()}};
    model.set_route(std::move(rm));
  }
  return model;
}

}  // namespace aqueous::app
