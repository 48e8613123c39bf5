// Scenario <-> reduced-model glue (see rom_session.hpp).
#include "rom_session.hpp"

#include "common/error.hpp"
#include "physics/transport_sources.hpp"
#include "rom/transport_adapter.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>

namespace aqueous::app {

FullOrderSetup make_full_order_setup(const scenario::Scenario& sc, const std::filesystem::path& cache_root,
                                     const Log& log) {
  FullOrderSetup fo;
  fo.eye = load_or_build_eye(sc, cache_root, log);
  fo.transport = make_scenario_transport(sc, fo.eye);
  fo.ops = rom::full_order_operators(*fo.transport.op);
  fo.mesh = rom::mesh_data(fo.eye.mesh());
  const auto& w = fo.transport.outputs;
  fo.outputs.push_back({"ac", w.ac, w.ac_volume_m3});
  for (int k = 0; k < 4; ++k) fo.outputs.push_back({"q" + std::to_string(k + 1), w.quadrant[k], w.quadrant_volume_m3[k]});
  return fo;
}

rom::RouteSources route_sources(rom::Route route, const scenario::Scenario& sc, const FullOrderSetup& fo,
                                double angle_min_deg, double angle_max_deg, double step) {
  rom::RouteSources s;
  const auto& op = *fo.transport.op;
  if (route == rom::Route::injection) s.injection_radius_m = sc.transport.injection_radius_m;
  if (route == rom::Route::lens)
    s.lens_distribution =
        physics::lens_release(op, {fo.eye.mesh().boundary_tag("cornea")}, 1.0, 1.0).source.distribution;
  if (route == rom::Route::implant) {
    // A grid with one extra node beyond each end, so that the cubic stencils stay
    // centred over the whole trained range. The rod's indicator is sharp (smoothing
    // 0.05 mm = 0.6 deg of arc at the rod's radius), so the step must be small for
    // the interpolated source to look like the rod at the angles in between.
    const double lo = std::floor(angle_min_deg / step) * step - step, hi = std::ceil(angle_max_deg / step) * step + step;
    for (double a = lo; a <= hi + 1e-9; a += step) s.implant_angles_deg.push_back(a);
    s.implant_distribution = rom::implant_distribution(op, sc.geometry, sc.transport.implant_smoothing_m);
  }
  return s;
}

ResolvedQuery resolve_query(const scenario::Scenario& sc, const rom::RouteModel& model, const TransportRequest& request) {
  check_transport_request(sc, request);
  ResolvedQuery rq;
  rq.route = rom::route_from_string(request.route, "--route");
  if (rq.route != model.route) throw InputError("--route " + request.route + ": the model is of another route");
  rom::Query& q = rq.query;
  q.dose = sc.drug.dose_kg / sc.drug.molecular_weight_kg_mol;
  const auto& tr = sc.transport;
  if (rq.route == rom::Route::injection) {
    q.location_m = request.location.empty() ? tr.injection_location_m : scenario::parse_point_mm(request.location, "--location");
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.4g,%.4g,%.4g", q.location_m.x() * 1e3, q.location_m.y() * 1e3, q.location_m.z() * 1e3);
    rq.location_text = buf;
    double ac_volume = 0.0;
    for (const auto& o : model.outputs)
      if (o.name == "ac") ac_volume = o.volume_m3;
    if (!(ac_volume > 0.0)) throw InputError("the injection model has no 'ac' output (volume for t_char = V_AC / Q)");
    rq.t_char_s = ac_volume / sc.fluid.inflow_m3_s;
  } else {
    q.timescale_s = request.timescale_s.value_or(rq.route == rom::Route::implant ? tr.implant_timescale_s : tr.lens_timescale_s);
    rq.t_char_s = q.timescale_s;
    if (rq.route == rom::Route::implant) {
      q.location_deg = request.location.empty() ? sc.geometry.implant_angle_deg : std::stod(request.location);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.6g", q.location_deg);
      rq.location_text = buf;
    }
  }
  q.times_s = transport_output_times(sc, rq.t_char_s);
  return rq;
}

std::vector<std::array<double, 12>> rom_metrics(const scenario::Scenario& sc, const rom::QueryResult& r, double t_char_s,
                                               double dose_mol) {
  const double to_ng_ml = ng_ml_per_mol_m3(sc);
  auto mean_of = [&](const std::string& name, std::size_t k) {
    for (const auto& o : r.outputs)
      if (o.name == name) return o.mean[k] * to_ng_ml;
    return std::nan("");
  };
  std::vector<std::array<double, 12>> rows;
  for (std::size_t k = 0; k < r.times_s.size(); ++k) {
    const double est = r.estimated && k < r.field_error.size() ? r.field_error[k] : std::nan("");
    rows.push_back({r.times_s[k], r.times_s[k] / t_char_s, r.retention[k], r.cleared[k] / dose_mol,
                    r.in_source[k] / dose_mol, mean_of("ac", k), mean_of("q1", k), mean_of("q2", k), mean_of("q3", k),
                    mean_of("q4", k), r.cv[k], est});
  }
  return rows;
}

mesh::Mesh mesh_from_rom(const rom::MeshData& data) {
  mesh::Mesh m;
  m.vertices = data.vertices;
  m.cells = data.cells;
  m.cell_region = data.cell_region;
  for (std::size_t k = 0; k < data.region_names.size(); ++k) m.regions.push_back({data.region_names[k], data.region_tags[k]});
  return m;
}

TransportRequest random_trained_request(const std::string& route_name, const rom::RouteModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const rom::TrainedRange& t = m.trained;
  TransportRequest r;
  r.route = route_name;
  char b[96];
  if (m.route != rom::Route::injection)
    r.timescale_s = t.timescale_min_s * std::pow(t.timescale_max_s / t.timescale_min_s, u(rng));
  if (m.route == rom::Route::implant) {
    std::snprintf(b, sizeof b, "%.4f", t.location_min_deg + (t.location_max_deg - t.location_min_deg) * u(rng));
    r.location = b;
  }
  if (m.route == rom::Route::injection) {
    Eigen::Vector3d x;
    for (int d = 0; d < 3; ++d) x(d) = t.location_min_m(d) + (t.location_max_m(d) - t.location_min_m(d)) * u(rng);
    std::snprintf(b, sizeof b, "%.4f,%.4f,%.4f", x.x() * 1e3, x.y() * 1e3, x.z() * 1e3);
    r.location = b;
  }
  return r;
}

std::shared_ptr<EnrichmentFlags> add_enrichment_options(CLI::App& cmd, const std::string& what) {
  auto f = std::make_shared<EnrichmentFlags>();
  cmd.add_flag("--enrich-field", f->enrich_field, "injection: " + what + " the field in span(basis, c0) (docs/rom.md)");
  cmd.add_option("--enrichment-vectors", f->vectors, "with --enrich-field: c0 and the next local Krylov vectors")
      ->capture_default_str()
      ->check(CLI::Range(1, 20));
  return f;
}

std::array<double, 2> parse_range(const std::string& text, const std::string& key) {
  const auto colon = text.find(':');
  try {
    if (colon != std::string::npos) {
      std::size_t u1 = 0, u2 = 0;
      const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
      const double lo = std::stod(a, &u1), hi = std::stod(b, &u2);
      if (u1 == a.size() && u2 == b.size() && std::isfinite(lo) && std::isfinite(hi) && lo < hi) return {lo, hi};
    }
  } catch (const std::logic_error&) {
  }
  throw InputError(key + " '" + text + "': expected lo:hi with lo < hi");
}

}  // namespace aqueous::app
