#pragma once
// One nanocarrier run of the eye (paper §2.2 "Nanocarrier transport", §3.4, Figures 7-8):
// N particles released by a route with the dissolved drug's dose timing
// (particles/particle_release.hpp), tracked in the scenario's steady flow (P2 basis
// combination for the posture, interstitial velocity u / eps in the TM) with the
// tracker of particles/particle_tracker.hpp, counted at the dissolved run's output times
// (t* in [0, transport.t_star_end]). Walls cornea, iris, lens: the run's wall behaviour;
// tm_outlet: cleared; ciliary_inlet: bounce (a particle reaching the inflow face by
// settling is returned into the fluid); any other boundary group: the wall behaviour.
// Particles are independent and each has its own random stream, so the result does not
// depend on the number of threads (OpenMP over particles within each output interval).
//
// particles.h5 (float64 unless noted; root attrs format="aqueous-particles", format_version=1,
// route, t_char_s, n_particles, mesh_checksum, status_codes):
//   /times [K]                        output times [s]
//   /particles/ids [N,1] int32        0..N-1 (the XDMF Polyvertex connectivity)
//   /particles/positions/<k> [N,3]    position at output k [m] (unreleased: the release point)
//   /particles/speed/<k> [N]          |v| [m/s] (0 before release)
//   /particles/status/<k> [N] int32   0 unreleased, 1 fluid, 2 wall, 3 cleared, 4 disappeared
//   /release/x [N,3], /release/t_s [N]
//   /trajectories/age_s [M], /trajectories/release_t_s [n_traj], /trajectories/positions [n_traj,M,3],
//   /trajectories/speed [n_traj,M]: paths of particles 0..n_traj-1 by age since release, on the
//       injection's output grid (t_char = AC volume / inflow) at 10 samples per interval; NaN after
//       clearance or past the run's end
//   /metrics [K,14]                   the columns of particle_metrics.csv, cv_standard_error, and the
//                                     release-convolution CV and its error (release routes; 0 for the injection)
// particles.xdmf: a Temporal collection of Polyvertex grids (speed, status), for ParaView.
#include "aqueous/common/progress.hpp"
#include "aqueous/eye/eye_model.hpp"
#include "aqueous/particles/particle_tracker.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace aqueous::eye {

/// What a particle run asks for (empty / unset: the scenario's [particles] defaults).
struct ParticleRequest {
  std::string route;                  ///< "injection", "implant" or "lens"
  std::optional<double> timescale_s;  ///< 1/gamma (implant) or tau (lens) [s]
  std::string location;               ///< implant: angle [deg]; injection: "X,Y,Z" [mm]
  std::optional<long> n_particles;
  std::optional<long> seed;
  std::string walls;                  ///< freeze, stick, bounce, disappear
  std::string inertia;                ///< exact, none
  bool brownian = false;              ///< Brownian motion, D from Stokes-Einstein at drug.temperature_C
  int n_threads = 0;                  ///< 0: $OMP_NUM_THREADS, else all processors
  bool write_outputs = true;          ///< particles.h5/.xdmf, particle_metrics.csv, particle_summary.json
};

/// The columns of particle_metrics.csv, in order.
inline const std::vector<std::string> kParticleMetricsHeader = {
    "t_s", "t_star", "released", "in_fluid", "on_walls", "cleared", "q1", "q2", "q3", "q4", "cv"};

/// One output time (one row of particle_metrics.csv; q_k in particles per mm^3).
struct ParticleMetricsRow {
  double t_s = 0, t_star = 0;
  long released = 0, in_fluid = 0, on_walls = 0, cleared = 0;
  std::array<double, 4> quadrant_per_mm3{};
  double cv = 0, cv_standard_error = 0;
  std::array<double, 11> columns() const {
    return {t_s, t_star, double(released), double(in_fluid), double(on_walls), double(cleared),
            quadrant_per_mm3[0], quadrant_per_mm3[1], quadrant_per_mm3[2], quadrant_per_mm3[3], cv};
  }
};

struct ParticleRun {
  std::vector<ParticleMetricsRow> metrics;   ///< one per output time
  std::vector<particles::Particle> final_state;
  particles::TrackerStats stats;
  nlohmann::json summary;                    ///< as written to particle_summary.json
};

/// Validates the request (route, timescale, location, N, walls, inertia) without the mesh.
/// @throws InputError naming the option
void check_particle_request(const scenario::Scenario& sc, const ParticleRequest& request);

/// Runs the particles and (write_outputs) writes out_dir/{particles.h5, particles.xdmf,
/// particle_metrics.csv, particle_summary.json}, each atomically.
ParticleRun run_particles(const scenario::Scenario& sc, const EyeModel& eye, const ParticleRequest& request,
                          const std::string& out_dir, const Log& log);

}  // namespace aqueous::eye
