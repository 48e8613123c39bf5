// Exact trajectories of the tracker: uniform and linear flows, Poiseuille flow, solid-body rotation,
// settling, and the exact-drag integrator against the inertialess limit.
#include "particle_test_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace aqueous {
namespace {

using particles::Inertia;
using particles::Particle;
using particles::TrackerSettings;
using particles::TrackerStats;

TrackerSettings tight(Inertia inertia = Inertia::none) {
  TrackerSettings s;
  s.inertia = inertia;
  s.rtol = 1e-10;
  s.atol_m = 1e-14;
  s.cell_fraction = 0.5;
  return s;
}

TEST(ParticleTracker, UniformFlowGivesTheStraightLine) {
  const Eigen::Vector3d U(2e-5, -1e-5, 0.5e-5);
  const test::ParticleBox box({0, 0, 0}, {1e-3, 1e-3, 1e-3}, 5, [&](const Eigen::Vector3d&) { return U; });
  const auto tracker = box.tracker(tight());
  Particle p;
  const Eigen::Vector3d x0(0.2e-3, 0.7e-3, 0.3e-3);
  ASSERT_TRUE(tracker.release(p, x0, 0.0));
  TrackerStats st;
  for (double t : {5.0, 10.0, 20.0}) {
    tracker.advance(p, t, st);
    ASSERT_EQ(p.status, particles::ParticleStatus::fluid);
    EXPECT_NEAR((p.x - (x0 + U * t)).norm(), 0.0, 1e-17) << "t = " << t;
    EXPECT_DOUBLE_EQ(p.t, t);
  }
  // 20 s at |U| = 2.3e-5 m/s is 0.46 mm, ~2.3 cells of 0.2 mm: the cell limit (0.5 cell per step) sets the steps.
  EXPECT_GE(st.steps, 4);
  EXPECT_EQ(st.rejected, 0);
}

TEST(ParticleTracker, LinearStrainFlowGivesTheExponential) {
  // u = a (x - c, -(y - c), 0): P2 holds it exactly, x - c = (x0 - c) e^{at}.
  const double a = 0.01, c = 0.5e-3;
  const test::ParticleBox box({0, 0, 0}, {1e-3, 1e-3, 1e-3}, 6,
                              [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(a * (x.x() - c), -a * (x.y() - c), 0); });
  const auto tracker = box.tracker(tight());
  Particle p;
  const Eigen::Vector3d x0(0.55e-3, 0.9e-3, 0.4e-3);
  ASSERT_TRUE(tracker.release(p, x0, 0.0));
  TrackerStats st;
  const double t = 100.0;
  tracker.advance(p, t, st);
  const Eigen::Vector3d exact(c + (x0.x() - c) * std::exp(a * t), c + (x0.y() - c) * std::exp(-a * t), x0.z());
  EXPECT_NEAR((p.x - exact).norm() / (exact - x0).norm(), 0.0, 1e-8);
}

TEST(ParticleTracker, PoiseuilleParticleStaysOnItsStreamline) {
  // Pipe flow along z, u_z = U (1 - r^2 / R^2) about the axis (c, c): quadratic, so P2 holds it
  // exactly. A particle stays at its radius and moves at u_z(r0) to the integrator's tolerance,
  // over ~4 cells (many steps, each evaluating the quadratic in a new cell).
  const double U = 1e-4, R = 0.5e-3, c = 0.5e-3;
  const test::ParticleBox box({0, 0, 0}, {1e-3, 1e-3, 4e-3}, 6, [&](const Eigen::Vector3d& x) {
    const double r2 = (x.x() - c) * (x.x() - c) + (x.y() - c) * (x.y() - c);
    return Eigen::Vector3d(0, 0, U * (1.0 - r2 / (R * R)));
  });
  const auto tracker = box.tracker(tight());
  for (const Eigen::Vector3d& x0 : {Eigen::Vector3d(0.5e-3, 0.5e-3, 0.2e-3), Eigen::Vector3d(0.7e-3, 0.35e-3, 0.1e-3),
                                   Eigen::Vector3d(0.2e-3, 0.8e-3, 0.3e-3)}) {
    Particle p;
    ASSERT_TRUE(tracker.release(p, x0, 0.0));
    const double r2 = (x0.x() - c) * (x0.x() - c) + (x0.y() - c) * (x0.y() - c);
    const double w = U * (1.0 - r2 / (R * R));
    const double t = 0.6e-3 / w;  // 0.6 mm downstream
    TrackerStats st;
    tracker.advance(p, t, st);
    ASSERT_EQ(p.status, particles::ParticleStatus::fluid);
    EXPECT_NEAR(std::hypot(p.x.x() - x0.x(), p.x.y() - x0.y()), 0.0, 1e-15) << "radius drift";
    EXPECT_NEAR((p.x.z() - x0.z()) / (w * t), 1.0, 1e-9) << "axial speed u_z(r0)";
    EXPECT_GE(st.steps, 3);
  }
}

TEST(ParticleTracker, SolidBodyRotationClosesItsOrbit) {
  // u = omega e_z x (x - c): closed circles. Radius drift per revolution below 1e-7 relative.
  const double omega = 2 * std::numbers::pi / 100.0;  // one turn in 100 s
  const Eigen::Vector3d c(0.5e-3, 0.5e-3, 0.0);
  const test::ParticleBox box({0, 0, 0}, {1e-3, 1e-3, 0.2e-3}, 8, [&](const Eigen::Vector3d& x) {
    return Eigen::Vector3d(-omega * (x.y() - c.y()), omega * (x.x() - c.x()), 0.0);
  });
  auto settings = tight();
  const auto tracker = box.tracker(settings);
  Particle p;
  const Eigen::Vector3d x0(0.8e-3, 0.5e-3, 0.1e-3);
  ASSERT_TRUE(tracker.release(p, x0, 0.0));
  TrackerStats st;
  tracker.advance(p, 100.0, st);
  const double r0 = 0.3e-3;
  EXPECT_NEAR(((p.x - c).head<2>().norm() - r0) / r0, 0.0, 1e-7);
  EXPECT_NEAR((p.x - x0).norm() / r0, 0.0, 1e-7);
  EXPECT_NEAR(p.x.z(), x0.z(), 1e-18);

  // Observed order of the 5th-order solution with the step fixed by the cell limit (tolerance off):
  // halving the step divides the closing error by ~2^5.
  auto fixed = [&](double fraction) {
    TrackerSettings s = settings;
    s.rtol = 1e10;
    s.atol_m = 1e10;
    s.cell_fraction = fraction;
    const auto t = box.tracker(s);
    Particle q;
    t.release(q, x0, 0.0);
    TrackerStats qs;
    t.advance(q, 100.0, qs);
    return (q.x - x0).norm();
  };
  const double e1 = fixed(1.0), e2 = fixed(0.5);
  const double order = std::log2(e1 / e2);
  EXPECT_NEAR(order, 5.0, 0.6) << "errors " << e1 << ", " << e2;
}

TEST(ParticleTracker, SettlingInStillFluidIsTheStokesVelocityReachedByTheAnalyticExponential) {
  // 200 nm PLGA in water at 34.5 C: v_s = (rho_p - rho_f) d^2 g / (18 mu) ~ 1.0e-8 m/s, tau_p ~ 4 ns.
  const double d = 200e-9, rho_p = 1340, rho_f = 1000, mu = 7.269e-4;
  const Eigen::Vector3d g(0, 0, -9.81);
  const Eigen::Vector3d vs = particles::settling_velocity(d, rho_p, rho_f, mu, g);
  EXPECT_NEAR(vs.z(), -(rho_p - rho_f) * d * d * 9.81 / (18 * mu), 1e-22);
  EXPECT_NEAR(vs.z(), -1.0197e-8, 1e-12);
  EXPECT_NEAR(particles::response_time_s(d, rho_p, mu), 4.096e-9, 1e-12);

  const test::ParticleBox box({0, 0, 0}, {1e-3, 1e-3, 1e-3}, 3, [](const Eigen::Vector3d&) { return Eigen::Vector3d::Zero(); });
  // A heavy particle (tau = 2 s) so that the relaxation is resolved: from rest,
  // z(t) = z0 + v_s (t - tau (1 - e^{-t/tau})), v(t) = v_s (1 - e^{-t/tau}).
  TrackerSettings s = tight(Inertia::exact);
  s.response_time_s = 2.0;
  s.settling_velocity = Eigen::Vector3d(0, 0, -1e-6);
  const auto tracker = box.tracker(s);
  Particle p;
  const Eigen::Vector3d x0(0.5e-3, 0.5e-3, 0.9e-3), rest = Eigen::Vector3d::Zero();
  ASSERT_TRUE(tracker.release(p, x0, 0.0, -1, &rest));
  TrackerStats st;
  for (double t : {0.5, 2.0, 10.0, 60.0}) {
    tracker.advance(p, t, st);
    const double tau = 2.0;
    EXPECT_NEAR(p.x.z(), x0.z() - 1e-6 * (t - tau * (1 - std::exp(-t / tau))), 1e-17) << "t = " << t;
    EXPECT_NEAR(p.v.z(), -1e-6 * (1 - std::exp(-t / tau)), 1e-18) << "t = " << t;
  }
}

TEST(ParticleTracker, ExactDragAndInertialessAgreeToOrderTauOverStep) {
  // Released at rest in a uniform flow U: the exact-drag particle lags the fluid by
  // U tau (1 - e^{-t/tau}); relative to the displacement of a step h that is tau / h.
  const Eigen::Vector3d U(1e-5, 0, 0);
  const test::ParticleBox box({0, 0, 0}, {1e-3, 1e-3, 1e-3}, 4, [&](const Eigen::Vector3d&) { return U; });
  const Eigen::Vector3d x0(0.1e-3, 0.5e-3, 0.5e-3), rest = Eigen::Vector3d::Zero();
  for (double tau : {4e-9, 1e-3, 1e-1}) {
    TrackerSettings se = tight(Inertia::exact), sn = tight(Inertia::none);
    se.response_time_s = sn.response_time_s = tau;
    const auto te = box.tracker(se), tn = box.tracker(sn);
    Particle pe, pn;
    te.release(pe, x0, 0.0, -1, &rest);
    tn.release(pn, x0, 0.0, -1, &rest);
    TrackerStats st;
    const double h = 10.0;  // one step (0.1 mm, half a cell)
    te.advance(pe, h, st);
    tn.advance(pn, h, st);
    const double lag = (pn.x - pe.x).norm(), displacement = (pn.x - x0).norm();
    EXPECT_NEAR(lag / displacement, tau / h * (1 - std::exp(-h / tau)), 1e-9 * tau / h + 1e-15) << "tau = " << tau;
    EXPECT_NEAR((pn.x - (x0 + U * h)).norm(), 0.0, 1e-17);
  }
}

TEST(ParticleTracker, OccupancyIsTheReleaseConvolutionOfThePath) {
  // Uniform flow U along +x through quadrant 4 (x < 0, y > 0) into quadrant 1 (x > 0): a
  // particle of age s is in quadrant 4 for s < s0 = 0.9 mm / U. With release-time density
  // gamma e^{-gamma t}, the expected fraction in quadrant 4 at t is
  //   gamma e^{-gamma t} int_0^t e^{gamma s} 1[s < s0] ds = e^{-gamma t} (e^{gamma min(t, s0)} - 1).
  const double U = 1e-5, s0 = 0.9e-3 / U, gamma = 1.0 / 50.0;
  const test::ParticleBox box({-1e-3, -1e-3, 0}, {1e-3, 1e-3, 0.2e-3}, 10,
                              [&](const Eigen::Vector3d&) { return Eigen::Vector3d(U, 0, 0); });
  particles::Quadrants q;
  q.ac_tag = 1;
  q.volume_m3 = {1, 1, 1, 1};
  TrackerSettings s = tight();
  s.cell_fraction = 0.01;  // the indicator is taken at step ends: the crossing is resolved to one step
  s.occupancy = &q;
  s.occupancy_rate_1_s = gamma;
  const auto tracker = box.tracker(s);
  Particle p;
  ASSERT_TRUE(tracker.release(p, {-0.9e-3, 0.5e-3, 0.1e-3}, 0.0));
  TrackerStats st;
  for (double t : {30.0, 60.0, 120.0, 180.0}) {
    tracker.advance(p, t, st);
    const double expected4 = std::exp(-gamma * t) * (std::exp(gamma * std::min(t, s0)) - 1.0);
    const double expected1 = std::exp(-gamma * t) * (std::exp(gamma * std::min(t, 190.0)) - std::exp(gamma * std::min(t, s0)));
    EXPECT_NEAR(gamma * std::exp(-gamma * t) * p.occupancy[3], expected4, 2e-3) << "t = " << t;
    EXPECT_NEAR(gamma * std::exp(-gamma * t) * p.occupancy[0], expected1, 2e-3) << "t = " << t;
  }
}

TEST(ParticleTracker, BrownianMeanSquareDisplacementIs6Dt) {
  // Still fluid, D of a 200 nm particle at 34.5 C (~3.1e-12 m^2/s): <|x - x0|^2> = 6 D t.
  const double D = particles::stokes_einstein_diffusivity(200e-9, 307.66, 7.269e-4);
  EXPECT_NEAR(D, 1.380649e-23 * 307.66 / (3 * std::numbers::pi * 7.269e-4 * 200e-9), 1e-25);
  EXPECT_NEAR(D, 3.10e-12, 0.01e-12);
  const test::ParticleBox box({0, 0, 0}, {1e-3, 1e-3, 1e-3}, 4, [](const Eigen::Vector3d&) { return Eigen::Vector3d::Zero(); },
                              particles::BoundaryAction::bounce);
  TrackerSettings s = tight();
  s.diffusivity_m2_s = D;
  const auto tracker = box.tracker(s);
  const int n = 4000;
  const double t = 100.0;  // rms 2.4e-5 m, far from the walls 0.5 mm away
  double msd = 0.0;
  TrackerStats st;
  for (int i = 0; i < n; ++i) {
    Particle p;
    const Eigen::Vector3d x0(0.5e-3, 0.5e-3, 0.5e-3);
    tracker.release(p, x0, 0.0);
    p.rng = particles::RandomStream(9, i);
    tracker.advance(p, t, st);
    msd += (p.x - x0).squaredNorm() / n;
  }
  // The sample mean of |dx|^2 (3 squared normals of variance 2 D t) has relative sd sqrt(2/3 / n) = 0.013.
  EXPECT_NEAR(msd / (6 * D * t), 1.0, 0.05);
  EXPECT_EQ(st.reflections, 0);
}

}  // namespace
}  // namespace aqueous
