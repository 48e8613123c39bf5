#pragma once
// Glue between the scenario / command-line parameters of a transport run and the
// reduced models of rom/ (issue 5): the same --route, --timescale-s, --location and
// scenario keys mean the same for `aqueous transport` and `aqueous query/explore/verify`.
#include "eye_cache.hpp"
#include "rom/rom_file.hpp"
#include "rom/route_model.hpp"
#include "scenario/scenario.hpp"
#include "transport_step.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace aqueous::app {

/// What the reduced models need of the full order of a scenario (offline: train, verify).
struct FullOrderSetup {
  EyeModel eye;
  ScenarioTransport transport;
  rom::FullOrderOperators ops;
  rom::MeshData mesh;
  std::vector<rom::OutputFunctional> outputs;     ///< ac, q1..q4 (the full order's metrics)
};
FullOrderSetup make_full_order_setup(const scenario::Scenario& sc, const std::filesystem::path& cache_root, const Log& log);

/// The full-order source data of a route (implant grid: every angle_step_deg over the range, padded).
rom::RouteSources route_sources(rom::Route route, const scenario::Scenario& sc, const FullOrderSetup& fo,
                                double angle_min_deg = -60.0, double angle_max_deg = 60.0, double angle_step_deg = 1.0);

/// A resolved query: the route's parameters and output times, as `aqueous transport` would use them.
struct ResolvedQuery {
  rom::Route route = rom::Route::injection;
  rom::Query query;
  double t_char_s = 0.0;
  std::string location_text;
};
/// @throws InputError naming --route / --timescale-s / --location
ResolvedQuery resolve_query(const scenario::Scenario& sc, const rom::RouteModel& model, const TransportRequest& request);

/// metrics.csv rows (kMetricsHeader + error_estimate) of a reduced result, in the full order's units.
std::vector<std::array<double, 12>> rom_metrics(const scenario::Scenario& sc, const rom::QueryResult& r, double t_char_s,
                                               double dose_mol);

/// The mesh stored in a ROM file as a mesh::Mesh (cells and regions; no faces), for field output.
mesh::Mesh mesh_from_rom(const rom::MeshData& data);

/// A request at random trained parameters of a route model (verify, bench rom): timescale
/// log-uniform, implant angle uniform, injection point uniform in the box of the training
/// points (the caller rejects points outside the anterior chamber).
TransportRequest random_trained_request(const std::string& route_name, const rom::RouteModel& model,
                                        std::mt19937_64& rng);

/// --enrich-field and the enrichment vectors (query, verify, bench rom; injection_enrichment.hpp).
struct EnrichmentFlags {
  bool enrich_field = false;
  int vectors = 1;
  void apply(rom::Query& q) const { q.enrich_field = enrich_field, q.enrichment_vectors = vectors; }
};
/// Adds --enrich-field and --enrichment-vectors; `what` completes the flag's help.
std::shared_ptr<EnrichmentFlags> add_enrichment_options(CLI::App& cmd, const std::string& what);

/// "lo:hi" -> {lo, hi}. @throws InputError naming key.
std::array<double, 2> parse_range(const std::string& text, const std::string& key);

}  // namespace aqueous::app
