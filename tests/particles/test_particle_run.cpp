// Particle runs on the tiny eye: exact count conservation with each wall behaviour, seeded
// reproducibility and identical results with 1 and 2 threads.
#include "aqueous/common/error.hpp"
#include "aqueous/eye/eye_model.hpp"
#include "aqueous/eye/particle_run.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

namespace aqueous {
namespace {

struct TinyEye {
  scenario::Scenario sc;
  eye::EyeModel eye;
  TinyEye()
      : sc(scenario::load_scenario(scenario::resolve_scenario_path("paper"),
                                   {"mesh.preset=\"tiny\"", "transport.n_times=11"})),
        eye(eye::load_or_build_eye(sc, std::filesystem::path(AQUEOUS_TEST_OUTPUT_DIR) / "particle_cache", no_log)) {}
};

const TinyEye& tiny() {
  static const TinyEye t;
  return t;
}

eye::ParticleRun run(const std::string& route, const std::string& walls, int threads, long seed = 5, long n = 300,
                     bool brownian = false) {
  eye::ParticleRequest r;
  r.brownian = brownian;
  r.route = route;
  r.walls = walls;
  r.n_threads = threads;
  r.seed = seed;
  r.n_particles = n;
  r.write_outputs = false;
  return eye::run_particles(tiny().sc, tiny().eye, r, "", no_log);
}

void expect_conserved(const eye::ParticleRun& r, long n) {
  ASSERT_EQ(r.metrics.size(), 11u);
  for (const auto& m : r.metrics) {
    EXPECT_EQ(m.released, m.in_fluid + m.on_walls + m.cleared) << "t* = " << m.t_star;
    EXPECT_LE(m.released, n);
  }
}

TEST(ParticleRun, CountsAreConservedWithEachWallBehaviour) {
  for (const char* walls : {"freeze", "stick", "bounce", "disappear"}) {
    SCOPED_TRACE(walls);
    const eye::ParticleRun r = run("lens", walls, 2);
    expect_conserved(r, 300);
    EXPECT_EQ(r.stats.stuck, 0);
    const auto& last = r.metrics.back();
    EXPECT_GT(last.released, 0);
    if (std::strcmp(walls, "bounce") == 0) {
      EXPECT_EQ(last.on_walls, 0);  // only the outlet removes particles
    }
  }
  const eye::ParticleRun inj = run("injection", "freeze", 2);
  expect_conserved(inj, 300);
  EXPECT_EQ(inj.metrics.front().released, 300);  // the bolus is released at t = 0
  EXPECT_EQ(inj.metrics.front().in_fluid, 300);
}

TEST(ParticleRun, SeededRunsAreReproducibleAndIndependentOfThreads) {
  const eye::ParticleRun a = run("implant", "freeze", 1, 11, 300);
  const eye::ParticleRun b = run("implant", "freeze", 2, 11, 300);
  const eye::ParticleRun c = run("implant", "freeze", 2, 12, 300);
  ASSERT_EQ(a.final_state.size(), b.final_state.size());
  int same_as_other_seed = 0;
  for (std::size_t i = 0; i < a.final_state.size(); ++i) {
    EXPECT_EQ(a.final_state[i].x, b.final_state[i].x) << "particle " << i;  // bitwise
    EXPECT_EQ(a.final_state[i].status, b.final_state[i].status);
    EXPECT_EQ(a.final_state[i].t_release, b.final_state[i].t_release);
    same_as_other_seed += a.final_state[i].x == c.final_state[i].x;
  }
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  EXPECT_EQ(same_as_other_seed, 0);
  for (std::size_t k = 0; k < a.metrics.size(); ++k) EXPECT_EQ(a.metrics[k].cv, b.metrics[k].cv);
  // Brownian increments come from each particle's own stream: also thread-independent.
  const eye::ParticleRun ba = run("injection", "bounce", 1, 3, 100, true), bb = run("injection", "bounce", 2, 3, 100, true);
  for (std::size_t i = 0; i < ba.final_state.size(); ++i) EXPECT_EQ(ba.final_state[i].x, bb.final_state[i].x) << i;
  expect_conserved(ba, 100);
  EXPECT_EQ(ba.metrics.back().on_walls, 0);  // bounce keeps the diffusing particles in the fluid
}

TEST(ParticleRun, BadRequestsNameTheOption) {
  eye::ParticleRequest r;
  r.route = "lens";
  r.walls = "glue";
  EXPECT_THROW(eye::check_particle_request(tiny().sc, r), InputError);
  r.walls = "";
  r.n_particles = 0;
  EXPECT_THROW(eye::check_particle_request(tiny().sc, r), InputError);
  r.n_particles = 10;
  r.inertia = "heavy";
  EXPECT_THROW(eye::check_particle_request(tiny().sc, r), InputError);
}

}  // namespace
}  // namespace aqueous
