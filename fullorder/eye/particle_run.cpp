// One nanocarrier run of the eye (see particle_run.hpp): releases, tracking over the
// output intervals (OpenMP over particles), counts, files.
#include "aqueous/eye/particle_run.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/eye/transport_run.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/hdf5_file.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/particles/particle_metrics.hpp"
#include "aqueous/particles/particle_release.hpp"
#include "aqueous/physics/transport_sources.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>

namespace aqueous::eye {
namespace fs = std::filesystem;
using particles::Particle;
using particles::ParticleStatus;

void check_particle_request(const scenario::Scenario& sc, const ParticleRequest& r) {
  TransportRequest t;
  t.route = r.route;
  t.timescale_s = r.timescale_s;
  t.location = r.location;
  check_transport_request(sc, t);
  if (r.n_particles && !(*r.n_particles > 0 && *r.n_particles <= 100000000))
    throw InputError("--n " + std::to_string(*r.n_particles) + ": expected a number of particles in [1, 1e8]");
  if (r.seed && *r.seed < 0) throw InputError("--seed " + std::to_string(*r.seed) + ": expected a seed >= 0");
  if (!r.walls.empty()) particles::parse_wall_behaviour(r.walls, "--walls");
  if (!r.inertia.empty() && r.inertia != "exact" && r.inertia != "none")
    throw InputError("--inertia '" + r.inertia + "': expected exact or none");
  if (r.n_threads < 0) throw InputError("--threads " + std::to_string(r.n_threads) + ": expected >= 0");
}

namespace {

std::string xdmf_text(const std::string& h5_name, long n, const std::vector<double>& times) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < times.size(); ++k) {
    char t[32];
    std::snprintf(t, sizeof t, "%.17g", times[k]);
    x << "   <Grid Name=\"step_" << k << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << t << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\">\n"
      << "     <DataItem Dimensions=\"" << n << " 1\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5_name
      << ":/particles/ids</DataItem>\n    </Topology>\n"
      << "    <Geometry GeometryType=\"XYZ\">\n     <DataItem Dimensions=\"" << n
      << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5_name << ":/particles/positions/" << k
      << "</DataItem>\n    </Geometry>\n"
      << "    <Attribute Name=\"speed\" AttributeType=\"Scalar\" Center=\"Node\">\n     <DataItem Dimensions=\"" << n
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5_name << ":/particles/speed/" << k
      << "</DataItem>\n    </Attribute>\n"
      << "    <Attribute Name=\"status\" AttributeType=\"Scalar\" Center=\"Node\">\n     <DataItem Dimensions=\"" << n
      << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5_name << ":/particles/status/" << k
      << "</DataItem>\n    </Attribute>\n   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  return x.str();
}

/// Spreads the low 10 bits of v to every third bit (Morton code).
std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x030000ff;
  v = (v | (v << 8)) & 0x0300f00f;
  v = (v | (v << 4)) & 0x030c30c3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

/// Particle indices in Morton (Z-curve) order of their positions in the box [lo, hi]. Particles
/// tracked one after another then walk through the same cells, whose geometry and velocity
/// blocks stay in cache (for 1e5 cells they do not fit in it). Each particle has its own
/// random stream, so the order changes the speed only, never the result.
void sort_by_position(const std::vector<Particle>& ps, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                      std::vector<std::pair<std::uint32_t, long>>& keys, std::vector<long>& order) {
  const Eigen::Vector3d scale = 1023.0 * (hi - lo).cwiseInverse();
  keys.resize(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Eigen::Vector3d q = ((ps[i].x - lo).cwiseProduct(scale)).cwiseMax(0.0).cwiseMin(1023.0);
    const auto b = [&](int d) { return spread_bits(static_cast<std::uint32_t>(q(d))); };
    keys[i] = {b(0) | (b(1) << 1) | (b(2) << 2), static_cast<long>(i)};
  }
  std::sort(keys.begin(), keys.end());
  order.resize(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) order[i] = keys[i].second;
}

/// Work counters on their own cache line per thread (every step updates them).
struct alignas(64) ThreadStats {
  particles::TrackerStats stats;
};

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = p * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - i) * (v[j] - v[i]);
}

}  // namespace

ParticleRun run_particles(const scenario::Scenario& sc, const EyeModel& eye, const ParticleRequest& request,
                          const std::string& out_dir, const Log& log) {
  check_particle_request(sc, request);
  Stopwatch clock;
  if (request.write_outputs) io::ensure_output_dir(out_dir);
  const auto& mesh = eye.mesh();
  const auto& pp = sc.particles;
  const long n = request.n_particles.value_or(pp.n_particles);
  const long seed = request.seed.value_or(pp.seed);
  const std::string walls = request.walls.empty() ? pp.walls : request.walls;
  const std::string inertia = request.inertia.empty() ? pp.inertia : request.inertia;
  // Not omp_get_max_threads(): Gmsh (which read the mesh) sets the OpenMP threads to its own default of 1.
  const char* env_threads = std::getenv("OMP_NUM_THREADS");
  const int n_threads = request.n_threads > 0                          ? request.n_threads
                        : env_threads && std::atoi(env_threads) > 0 ? std::atoi(env_threads)
                                                                       : omp_get_num_procs();
  const int ac_tag = mesh.region_tag("anterior_chamber");

  // Flow: the scenario's combination of the basis, interstitial in the porous regions.
  const Eigen::VectorXd a = eye.coefficients(sc);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(eye.velocity_terms.front().size());
  for (std::size_t i = 0; i < eye.velocity_terms.size(); ++i) u += a(i) * eye.velocity_terms[i];
  std::map<int, double> porosity{{mesh.region_tag("trabecular_meshwork"), pp.tm_porosity}};
  if (mesh.has_region("implant")) porosity[mesh.region_tag("implant")] = sc.implant_porosity;
  const particles::ParticleFlow flow(*eye.velocity_space, u, porosity);
  const particles::TetWalk walk(mesh);
  const fem::PointLocator locator(mesh);

  const particles::BoundaryAction wall = particles::parse_wall_behaviour(walls, "--walls");
  particles::BoundaryRules rules(wall);
  for (const char* name : {"cornea", "iris", "lens"})
    if (mesh.has_boundary(name)) rules.set(mesh.boundary_tag(name), wall);
  rules.set(mesh.boundary_tag("tm_outlet"), particles::BoundaryAction::clear);
  if (mesh.has_boundary("ciliary_inlet")) rules.set(mesh.boundary_tag("ciliary_inlet"), particles::BoundaryAction::bounce);

  particles::TrackerSettings settings;
  settings.inertia = inertia == "none" ? particles::Inertia::none : particles::Inertia::exact;
  settings.response_time_s = particles::response_time_s(pp.diameter_m, pp.density_kg_m3, sc.fluid.viscosity_Pa_s);
  settings.settling_velocity = particles::settling_velocity(pp.diameter_m, pp.density_kg_m3, sc.fluid.density_kg_m3,
                                                            sc.fluid.viscosity_Pa_s,
                                                            sc.fluid.gravity_m_s2 * sc.fluid.gravity_direction);
  if (request.brownian)
    settings.diffusivity_m2_s = particles::stokes_einstein_diffusivity(pp.diameter_m, sc.drug.temperature_K, sc.fluid.viscosity_Pa_s);
  settings.cell_fraction = pp.cell_fraction;
  settings.rtol = pp.rtol;
  settings.atol_m = pp.atol_m;
  const particles::ParticleTracker tracker(walk, flow, rules, locator, settings);
  const particles::Quadrants quadrants =
      particles::make_quadrants(mesh, ac_tag, sc.transport.quadrant_rotation_deg * std::numbers::pi / 180.0);
  const double ac_volume = quadrants.volume_m3[0] + quadrants.volume_m3[1] + quadrants.volume_m3[2] + quadrants.volume_m3[3];

  // Route: release points and times, t_char as for the dissolved drug.
  std::vector<particles::ReleasePoint> release(n);
  double t_char = 0.0, timescale = 0.0;
  std::string location_text;
  std::unique_ptr<particles::SurfaceSource> lens;
  physics::Rod rod;
  Eigen::Vector3d centre = sc.transport.injection_location_m;
  if (request.route == "injection") {
    if (!request.location.empty()) centre = scenario::parse_point_mm(request.location, "--location");
    location_text = location_text_mm(centre);
    physics::check_injection_point(
        [&](const Eigen::Vector3d& x) { return locator.region_at(x); },
        ac_tag, centre, sc.transport.injection_radius_m, location_text);
    t_char = ac_volume / sc.fluid.inflow_m3_s;
  } else if (request.route == "implant") {
    timescale = request.timescale_s.value_or(sc.transport.implant_timescale_s);
    const double angle = request.location.empty() ? sc.geometry.implant_angle_deg : parse_implant_angle_deg(request.location);
    location_text = location_text_deg(angle);
    rod = physics::implant_rod(sc.geometry, angle);
    physics::check_rod_in_mesh(*eye.velocity_space, rod, "--location " + location_text);
    t_char = timescale;
  } else {
    timescale = request.timescale_s.value_or(sc.transport.lens_timescale_s);
    lens = std::make_unique<particles::SurfaceSource>(walk, std::vector<int>{mesh.boundary_tag("cornea")}, "lens route");
    t_char = timescale;
  }
  const std::vector<double> times = transport_output_times(sc, t_char);
  const double t_end = times.back();

  std::vector<Particle> ps(n);
  {
    std::vector<int> failed(n_threads, 0);
    std::string error;
#pragma omp parallel for schedule(static) num_threads(n_threads)
    for (long i = 0; i < n; ++i) {
      particles::RandomStream rng(static_cast<std::uint64_t>(seed), static_cast<std::uint64_t>(i));
      try {
        for (int attempt = 0;; ++attempt) {
          particles::ReleasePoint r;
          if (request.route == "injection")
            r = particles::sample_bolus(walk, locator, centre, sc.transport.injection_radius_m, {ac_tag}, rng, "--location");
          else if (request.route == "implant")
            r = particles::sample_rod(rod, timescale, rng);
          else
            r = lens->sample(timescale, rng);
          // Keep the point only if it is in the fluid (a rod point on a facetted wall may not be).
          Particle probe;
          if (tracker.release(probe, r.x, r.t_s, r.cell)) {
            r.cell = probe.cell;
            release[i] = r;
            ps[i].rng = rng;  // the rest of the stream: Brownian increments
            ps[i].x = r.x;
            ps[i].cell = r.cell;
            ps[i].t_release = r.t_s;
            break;
          }
          if (attempt > 100) throw InputError("--location " + location_text + ": release points fall outside the fluid");
        }
      } catch (const std::exception& e) {
#pragma omp critical
        error = e.what();
      }
    }
    if (!error.empty()) throw InputError(error);
  }
  {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "particles: %ld %s, d = %.0f nm, tau_p = %.3g s, |v_s| = %.3g m/s, walls %s, inertia %s, %d threads",
                  n, request.route.c_str(), pp.diameter_m * 1e9, settings.response_time_s,
                  settings.settling_velocity.norm(), walls.c_str(), inertia.c_str(), n_threads);
    log(msg);
  }

  // Outputs as the output times come.
  const fs::path h5_path = fs::path(out_dir) / "particles.h5";
  std::unique_ptr<io::Hdf5Writer> h5;
  if (request.write_outputs) {
    h5 = std::make_unique<io::Hdf5Writer>(h5_path);
    std::vector<std::int32_t> ids(n);
    for (long i = 0; i < n; ++i) ids[i] = static_cast<std::int32_t>(i);
    h5->write("/particles/ids", ids, static_cast<std::size_t>(n), 1);
    std::vector<double> rx(3 * n), rt(n);
    for (long i = 0; i < n; ++i) {
      for (int d = 0; d < 3; ++d) rx[3 * i + d] = release[i].x(d);
      rt[i] = release[i].t_s;
    }
    h5->write("/release/x", rx, n, 3);
    h5->write("/release/t_s", std::span<const double>(rt));
  }
  // Paths of the first n_traj particles for Figure 7, by age since release on the injection's
  // time grid (the residence-time scale ac_volume / inflow), 10 samples per interval: a
  // released nanocarrier lives minutes to hours in the AC, while the release routes' output
  // interval is days, so sampling in absolute time would see each path once or not at all.
  // The paths are copies tracked apart, so the population counts are not touched.
  constexpr int kTrajectorySubsteps = 10;
  const int n_traj = static_cast<int>(std::min<long>(pp.n_trajectories, n));
  const std::vector<double> age_grid = transport_output_times(sc, ac_volume / sc.fluid.inflow_m3_s);
  const std::size_t n_samples = (age_grid.size() - 1) * kTrajectorySubsteps + 1;
  std::vector<double> traj(static_cast<std::size_t>(n_traj) * n_samples * 3, std::nan(""));
  std::vector<double> traj_speed(static_cast<std::size_t>(n_traj) * n_samples, std::nan(""));
  std::vector<double> traj_age(n_samples);
  for (std::size_t m = 0; m < n_samples; ++m) {
    const std::size_t k = m / kTrajectorySubsteps, s = m % kTrajectorySubsteps;
    traj_age[m] = s == 0 ? age_grid[k] - age_grid[0]
                         : age_grid[k] - age_grid[0] + (age_grid[k + 1] - age_grid[k]) * s / kTrajectorySubsteps;
  }
  auto step_to = [&](long i, double t, particles::TrackerStats& st) {
    Particle& p = ps[i];
    if (p.status == ParticleStatus::unreleased) {
      if (p.t_release > t) return;
      tracker.release(p, release[i].x, release[i].t_s, release[i].cell);
    }
    tracker.advance(p, t, st);
  };

  if (request.write_outputs && n_traj > 0) {
#pragma omp parallel for schedule(dynamic, 4) num_threads(n_threads)
    for (long i = 0; i < n_traj; ++i) {
      Particle p = ps[i];
      particles::TrackerStats unused;
      for (std::size_t m = 0; m < n_samples; ++m) {
        const double t = release[i].t_s + traj_age[m];
        if (t > t_end) break;
        if (m == 0) tracker.release(p, release[i].x, release[i].t_s, release[i].cell);
        else tracker.advance(p, t, unused);
        for (int d = 0; d < 3; ++d) traj[(static_cast<std::size_t>(i) * n_samples + m) * 3 + d] = p.x(d);
        traj_speed[static_cast<std::size_t>(i) * n_samples + m] = p.v.norm();
        if (p.status == ParticleStatus::cleared || p.status == ParticleStatus::disappeared) break;
      }
    }
  }

  ParticleRun run;
  std::vector<ThreadStats> thread_stats(n_threads);
  Eigen::Vector3d box_lo = mesh.vertices.front(), box_hi = mesh.vertices.front();
  for (const auto& v : mesh.vertices) box_lo = box_lo.cwiseMin(v), box_hi = box_hi.cwiseMax(v);
  std::vector<std::pair<std::uint32_t, long>> sort_keys;
  std::vector<long> order;
  std::vector<double> pos(3 * n), speed(n);
  std::vector<std::int32_t> status(n);
  const Stopwatch tracking_clock;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double t = times[k];
    sort_by_position(ps, box_lo, box_hi, sort_keys, order);
#pragma omp parallel for schedule(dynamic, 64) num_threads(n_threads)
    for (long j = 0; j < n; ++j) {
      const long i = order[j];
      particles::TrackerStats& st = thread_stats[omp_get_thread_num()].stats;
      step_to(i, t, st);
    }
    const particles::ParticleCounts c = particles::count_particles(ps, mesh, quadrants, pp.n_batches);
    ParticleMetricsRow row;
    row.t_s = t;
    row.t_star = t / t_char;
    row.released = c.released;
    row.in_fluid = c.in_fluid;
    row.on_walls = c.on_walls;
    row.cleared = c.cleared;
    for (int q = 0; q < 4; ++q) row.quadrant_per_mm3[q] = c.density[q] * 1e-9;
    row.cv = c.cv;
    row.cv_standard_error = c.cv_standard_error;
    if (row.released != row.in_fluid + row.on_walls + row.cleared)
      throw std::logic_error("particles: count conservation violated");  // cannot happen: one state per particle
    run.metrics.push_back(row);
    for (long i = 0; i < n; ++i) {
      const Particle& p = ps[i];
      for (int d = 0; d < 3; ++d) pos[3 * i + d] = p.x(d);
      speed[i] = p.status == ParticleStatus::unreleased ? 0.0 : p.v.norm();
      status[i] = static_cast<std::int32_t>(p.status);
    }
    if (h5) {
      h5->write("/particles/positions/" + std::to_string(k), pos, n, 3);
      h5->write("/particles/speed/" + std::to_string(k), std::span<const double>(speed));
      h5->write("/particles/status/" + std::to_string(k), std::span<const std::int32_t>(status));
    }
    if (k > 0 && (k % std::max<std::size_t>(1, times.size() / 10) == 0 || k + 1 == times.size())) {
      char msg[200];
      std::snprintf(msg, sizeof msg, "t* = %.3f (%zu/%zu outputs): %ld in fluid, %ld on walls, %ld cleared, CV %.3f, %.1f s",
                    row.t_star, k + 1, times.size(), row.in_fluid, row.on_walls, row.cleared, row.cv,
                    tracking_clock.seconds());
      log(msg);
    }
  }
  const double tracking_s = tracking_clock.seconds();
  for (const auto& s : thread_stats) run.stats.add(s.stats);

  // Release-convolution estimator (release routes). In a steady flow the expected number in
  // AC quadrant k at t is N int_0^t f(t - s) P(X(s) in Q_k) ds, f(t) = gamma e^{-gamma t} the
  // density of the release times (eqs. 5-7) and X(s) the position at age s. Tracking every
  // particle from age 0, n_k(t) = gamma e^{-gamma t} sum_i int_0^t e^{gamma s} 1[X_i(s) in Q_k] ds
  // is unbiased and uses each whole path, where the snapshot count sees only the particles in
  // the fluid at t (for the implant, whose particles live minutes in a release of months, none).
  std::vector<double> conv_cv(times.size(), 0.0), conv_se(times.size(), 0.0);
  particles::TrackerStats conv_stats;
  if (request.route != "injection") {
    particles::TrackerSettings conv_settings = settings;
    conv_settings.occupancy = &quadrants;
    conv_settings.occupancy_rate_1_s = 1.0 / timescale;
    const particles::ParticleTracker conv_tracker(walk, flow, rules, locator, conv_settings);
    std::vector<Particle> aged(n);
    std::vector<ThreadStats> conv_thread_stats(n_threads);
#pragma omp parallel for schedule(static) num_threads(n_threads)
    for (long i = 0; i < n; ++i) {
      aged[i].rng = particles::RandomStream(static_cast<std::uint64_t>(seed) ^ 0xA5A5A5A5A5A5A5A5ull, static_cast<std::uint64_t>(i));
      conv_tracker.release(aged[i], release[i].x, 0.0, release[i].cell);
    }
    for (std::size_t k = 0; k < times.size(); ++k) {
      sort_by_position(aged, box_lo, box_hi, sort_keys, order);
#pragma omp parallel for schedule(dynamic, 64) num_threads(n_threads)
      for (long j = 0; j < n; ++j) conv_tracker.advance(aged[order[j]], times[k], conv_thread_stats[omp_get_thread_num()].stats);
      const double gamma = conv_settings.occupancy_rate_1_s;
      std::vector<std::array<double, 4>> batches(pp.n_batches, std::array<double, 4>{});
      for (long i = 0; i < n; ++i)
        for (int q = 0; q < 4; ++q) batches[i % pp.n_batches][q] += gamma * std::exp(-gamma * times[k]) * aged[i].occupancy[q];
      const particles::CvEstimate e = particles::batched_cv(batches, quadrants);
      conv_cv[k] = e.cv;
      conv_se[k] = e.standard_error;
    }
    for (const auto& s : conv_thread_stats) conv_stats.add(s.stats);
  }

  // Summary: counts, wall fractions per group, residence times, CV time mean and its error.
  std::map<int, std::string> tag_name;
  for (const auto& b : mesh.boundaries) tag_name[b.tag] = b.name;
  std::map<std::string, long> on_group;
  std::vector<double> residence;
  for (const Particle& p : ps) {
    if (p.status == ParticleStatus::cleared) residence.push_back(p.t_event - p.t_release);
    if (p.status == ParticleStatus::wall || p.status == ParticleStatus::disappeared)
      ++on_group[p.boundary_tag == -2 ? "stuck" : tag_name.count(p.boundary_tag) ? tag_name[p.boundary_tag] : "untagged"];
  }
  const ParticleMetricsRow& last = run.metrics.back();
  std::vector<double> ts, cvs, ses;
  for (const auto& r : run.metrics) ts.push_back(r.t_s), cvs.push_back(r.cv), ses.push_back(r.cv_standard_error);
  const double cv_mean = time_mean_after_first(ts, cvs);
  const double cv_se_mean = time_mean_after_first(ts, ses);
  nlohmann::json& j = run.summary;
  j["scenario"] = sc.name;
  j["mesh_preset"] = sc.mesh_preset;
  j["mesh_checksum"] = eye.mesh_checksum;
  j["route"] = request.route;
  j["timescale_s"] = timescale;
  j["location"] = location_text;
  j["t_char_s"] = t_char;
  j["t_end_s"] = t_end;
  j["n_particles"] = n;
  j["seed"] = seed;
  j["walls"] = walls;
  j["inertia"] = request.brownian ? std::string("none (Brownian: Euler-Maruyama on the inertialess equation)") : inertia;
  j["brownian"] = request.brownian;
  j["brownian_diffusivity_m2_s"] = settings.diffusivity_m2_s;
  j["threads"] = n_threads;
  j["particle"] = {{"diameter_m", pp.diameter_m}, {"density_kg_m3", pp.density_kg_m3},
                   {"response_time_s", settings.response_time_s},
                   {"settling_velocity_m_s", {settings.settling_velocity(0), settings.settling_velocity(1), settings.settling_velocity(2)}},
                   {"settling_speed_m_s", settings.settling_velocity.norm()}, {"tm_porosity", pp.tm_porosity}};
  j["final"] = {{"released", last.released}, {"in_fluid", last.in_fluid}, {"on_walls", last.on_walls},
                {"cleared", last.cleared}, {"cv", last.cv}, {"cv_standard_error", last.cv_standard_error}};
  nlohmann::json fractions = nlohmann::json::object();
  for (const auto& [name, count] : on_group)
    fractions[name] = last.released > 0 ? static_cast<double>(count) / last.released : 0.0;
  j["wall_fractions"] = fractions;
  j["cleared_fraction"] = last.released > 0 ? static_cast<double>(last.cleared) / last.released : 0.0;
  j["residence_time_s"] = {{"definition", "time from release to clearance through tm_outlet, cleared particles"},
                           {"n", residence.size()}, {"median", quantile(residence, 0.5)}, {"p90", quantile(residence, 0.9)}};
  j["cv_time_mean"] = cv_mean;
  j["cv_time_mean_standard_error"] = cv_se_mean;
  if (request.route != "injection") {
    j["cv_convolution_time_mean"] = time_mean_after_first(ts, conv_cv);
    j["cv_convolution_time_mean_standard_error"] = time_mean_after_first(ts, conv_se);
    j["cv_convolution_final"] = conv_cv.back();
    j["cv_convolution_method"] =
        "release-convolution estimator: every particle tracked from age 0, its AC-quadrant occupancy weighted by the "
        "release-time density f(t - s) = gamma exp(-gamma (t - s)); unbiased in a steady flow";
    j["convolution_steps"] = conv_stats.steps;
  }
  j["cv_standard_error_method"] = "batching: " + std::to_string(pp.n_batches) + " batches by particle id, sd of batch CVs / sqrt(batches)";
  j["steps"] = run.stats.steps;
  j["rejected_steps"] = run.stats.rejected;
  j["steps_per_particle"] = static_cast<double>(run.stats.steps) / n;
  j["walk_cells"] = run.stats.walk_cells;
  j["global_locates"] = run.stats.global_locates;
  j["put_back"] = run.stats.put_back;
  j["reflections"] = run.stats.reflections;
  j["stuck"] = run.stats.stuck;
  j["tracking_s"] = tracking_s;
  j["particle_steps_per_s"] = tracking_s > 0 ? run.stats.steps / tracking_s : 0.0;
  j["quadrant_unit"] = "particles per mm^3";
  j["flow_cache"] = eye.source_dir.string();
  j["wall_s"] = clock.seconds();
  j["peak_rss_mb"] = peak_rss_mb();

  if (request.write_outputs) {
    h5->write("/times", std::span<const double>(times));
    if (n_traj > 0) {
      std::vector<double> rt_traj(n_traj);
      for (int i = 0; i < n_traj; ++i) rt_traj[i] = release[i].t_s;
      h5->write("/trajectories/positions", traj, io::Shape{static_cast<std::size_t>(n_traj), n_samples, 3});
      h5->write("/trajectories/speed", traj_speed, static_cast<std::size_t>(n_traj), n_samples);
      h5->write("/trajectories/age_s", std::span<const double>(traj_age));
      h5->write("/trajectories/release_t_s", std::span<const double>(rt_traj));
    }
    std::vector<double> table;
    for (std::size_t k = 0; k < run.metrics.size(); ++k) {
      const auto c = run.metrics[k].columns();
      table.insert(table.end(), c.begin(), c.end());
      table.push_back(run.metrics[k].cv_standard_error);
      table.push_back(conv_cv[k]);
      table.push_back(conv_se[k]);
    }
    h5->write("/metrics", table, run.metrics.size(), kParticleMetricsHeader.size() + 3);
    h5->set_attribute("/", "format", "aqueous-particles");
    h5->set_attribute("/", "format_version", 1);
    h5->set_attribute("/", "route", request.route);
    h5->set_attribute("/", "t_char_s", t_char);
    h5->set_attribute("/", "n_particles", n);
    h5->set_attribute("/", "mesh_checksum", eye.mesh_checksum);
    h5->set_attribute("/", "status_codes", "0 unreleased, 1 fluid, 2 wall, 3 cleared, 4 disappeared");
    h5->set_attribute("/metrics", "columns", "t_s,t_star,released,in_fluid,on_walls,cleared,q1,q2,q3,q4,cv,cv_standard_error,cv_convolution,"
                      "cv_convolution_standard_error");
    io::CsvWriter csv(fs::path(out_dir) / "particle_metrics.csv", kParticleMetricsHeader, 10);
    for (const auto& r : run.metrics) {
      const auto c = r.columns();
      csv.add_row(std::span<const double>(c.data(), c.size()));
    }
    h5->commit();
    io::write_text_atomic(fs::path(out_dir) / "particles.xdmf", xdmf_text("particles.h5", n, times));
    csv.commit();
    io::write_json_atomic(fs::path(out_dir) / "particle_summary.json", j);
  }
  run.final_state = std::move(ps);
  return run;
}

}  // namespace aqueous::eye
