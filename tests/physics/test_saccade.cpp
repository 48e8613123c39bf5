// Saccades, eqs. (8)-(10): the quintic kinematics, the wall shear stress of exact
// flows, rigid co-rotation and the temporal order of the rotating-frame solver.
#include "aqueous/common/error.hpp"
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/mesh/box_mesh.hpp"
#include "aqueous/physics/flow_flux.hpp"
#include "aqueous/physics/rotating_flow.hpp"
#include "aqueous/physics/saccade_kinematics.hpp"
#include "aqueous/physics/wall_shear.hpp"
#include "test_stokes_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace aqueous::physics {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(SaccadeKinematics, QuinticVanishesAtTheEndsAndReachesTheAmplitude) {
  const SaccadeProfile p({50.0 * kDeg, 0.131, 0.02, true});
  const double D = 0.131, A = 50.0 * kDeg;
  for (double t : {0.0, D, D + 0.02, 2 * D + 0.02}) {
    const SaccadeState s = p.at(t);
    EXPECT_NEAR(s.omega_rad_s, 0.0, 1e-12) << t;
    EXPECT_NEAR(s.omega_dot_rad_s2, 0.0, 1e-9) << t;
  }
  EXPECT_NEAR(p.at(0.0).theta_rad, 0.0, 1e-15);
  EXPECT_NEAR(p.at(D).theta_rad, A, 1e-14);
  EXPECT_NEAR(p.at(D + 0.01).theta_rad, A, 1e-14);  // the pause
  EXPECT_NEAR(p.at(2 * D + 0.02).theta_rad, 0.0, 1e-14);
  EXPECT_NEAR(p.end_s(), 2 * D + 0.02, 1e-15);
  // peak omega at mid-leg, 15 A / (8 D); derivatives consistent with theta (central differences)
  EXPECT_NEAR(p.at(0.5 * D).omega_rad_s, 15.0 * A / (8.0 * D), 1e-12);
  EXPECT_NEAR(p.peak_omega_rad_s(), 15.0 * A / (8.0 * D), 1e-12);
  const double h = 1e-6;
  for (double t : {0.2 * D, 0.7 * D, D + 0.02 + 0.3 * D}) {
    EXPECT_NEAR((p.at(t + h).theta_rad - p.at(t - h).theta_rad) / (2 * h), p.at(t).omega_rad_s, 1e-6) << t;
    EXPECT_NEAR((p.at(t + h).omega_rad_s - p.at(t - h).omega_rad_s) / (2 * h), p.at(t).omega_dot_rad_s2, 1e-3) << t;
  }
  // eq. (9): the polynomial coefficients give the same theta
  const auto c = p.coefficients();
  const double t = 0.37 * D;
  double theta = 0.0;
  for (int k = 5; k >= 0; --k) theta = theta * t + c[k];
  EXPECT_NEAR(theta, p.at(t).theta_rad, 1e-14);
}

TEST(SaccadeKinematics, MainSequenceAndBadInput) {
  EXPECT_NEAR(main_sequence_duration_s(6.0, 0.021, 0.0022), 0.0342, 1e-15);
  EXPECT_NEAR(main_sequence_duration_s(50.0, 0.021, 0.0022), 0.131, 1e-15);
  EXPECT_THROW(SaccadeProfile({0.0, 0.1}), InputError);
  EXPECT_THROW(SaccadeProfile({91.0 * kDeg, 0.1}), InputError);
  EXPECT_THROW(SaccadeProfile({10.0 * kDeg, 0.0}), InputError);
  EXPECT_THROW(SaccadeProfile({10.0 * kDeg, 0.1, -0.01}), InputError);
  EXPECT_THROW(main_sequence_duration_s(-1.0, 0.021, 0.0022), InputError);
}

TEST(WallShear, CouetteAndPoiseuilleProfilesAreExact) {
  const mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {2e-3, 1e-3, 1e-3}, 4, 2, 3);
  const fem::FESpace V(m, 2);
  const FaceAdjacency adjacency(m);
  const double mu = 7e-4, H = 1e-3;
  const WallShearEvaluator bottom(V, adjacency, {5}, mu), top(V, adjacency, {6}, mu);
  // Couette u = (g z, 0, 0): tau_w = mu g on both plates
  const double g = 3.0;
  const Eigen::VectorXd couette = test::interpolate_velocity(V, [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(g * x.z(), 0, 0); });
  for (const auto* w : {&bottom, &top}) {
    const WallShear s = w->evaluate(couette);
    EXPECT_NEAR(s.max_Pa, mu * g, 1e-12 * mu * g);
    EXPECT_NEAR(s.mean_Pa, mu * g, 1e-12 * mu * g);
    EXPECT_NEAR(s.area_m2, 2e-6, 1e-18);
  }
  // plane Poiseuille u = (6 U z (H - z) / H^2, 0, 0) between z = 0 and H: tau_w = 6 mu U / H
  const double U = 1e-4;
  const Eigen::VectorXd poiseuille = test::interpolate_velocity(
      V, [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(6 * U * x.z() * (H - x.z()) / (H * H), 0, 0); });
  const WallShear s = bottom.evaluate(poiseuille);
  EXPECT_NEAR(s.max_Pa, 6 * mu * U / H, 1e-10 * mu * U / H);
  EXPECT_NEAR(s.mean_Pa, 6 * mu * U / H, 1e-10 * mu * U / H);
  // the side walls y = 0: shear d u_x / d y = 0 there, but u_x varies along z on that wall;
  // tau_w = mu (du_x/dy) = 0 for this profile
  const WallShearEvaluator side(V, adjacency, {3}, mu);
  EXPECT_NEAR(side.evaluate(poiseuille).max_Pa, 0.0, 1e-14);
  EXPECT_THROW(WallShearEvaluator(V, adjacency, {42}, mu), InputError);
}

FlowParams water() {
  FlowParams p;
  p.viscosity_Pa_s = 7e-4;
  p.density_kg_m3 = 1000.0;
  return p;
}

/// A closed box (no slip everywhere) rotating about the x axis through a point 3 mm below it.
struct RotatingBox {
  mesh::Mesh mesh;
  fem::FESpace V, P;
  FlowBoundaries bc;
  explicit RotatingBox(int n)
      : mesh(mesh::box_mesh({0, 0, 0}, {1e-3, 1e-3, 1e-3}, n, n, n)), V(mesh, 2), P(mesh, 1) {
    bc.no_slip = {1, 2, 3, 4, 5, 6};
  }
  RotatingFlowSolver solver(std::function<SaccadeState(double)> motion, RotatingFlowOptions options = {}) const {
    RotatingFrame frame;
    frame.axis = Eigen::Vector3d(1.0, 0.2, 0.0).normalized();
    frame.centre_m = Eigen::Vector3d(0.5e-3, 0.5e-3, -3e-3);
    frame.motion = std::move(motion);
    SteadyState steady;
    steady.velocity_m_s = Eigen::VectorXd::Zero(3 * V.n_dofs());
    steady.pressure_Pa = Eigen::VectorXd::Zero(P.n_dofs());
    options.solver.kind = FlowSolverKind::direct;
    return RotatingFlowSolver(V, P, water(), bc, frame, steady, options);
  }
};

TEST(RotatingFlow, RigidCoRotationAtConstantOmegaStaysAtRest) {
  const RotatingBox box(2);
  const double omega = 8.0;  // rad/s, ~460 deg/s
  RotatingFlowSolver s = box.solver([&](double t) { return SaccadeState{omega * t, omega, 0.0}; });
  for (int k = 0; k < 5; ++k) {
    const RotatingStepReport r = s.step(1e-3);
    EXPECT_GE(r.corrections, 1);
  }
  // centrifugal force balanced by the reduced pressure, no Euler force, Coriolis of u = 0
  EXPECT_NEAR(s.velocity().cwiseAbs().maxCoeff(), 0.0, 1e-15);
  EXPECT_EQ(s.n_factorisations(), 1);
}

TEST(RotatingFlow, EulerForceDrivesARelativeFlowThatDecaysAfterTheSaccade) {
  const RotatingBox box(2);
  const SaccadeProfile leg({10.0 * kDeg, 0.05, 0.0, false});
  RotatingFlowSolver s = box.solver([&](double t) { return leg.at(t); });
  double ke_peak = 0.0;
  for (int k = 0; k < 25; ++k) {
    s.step(0.002);
    ke_peak = std::max(ke_peak, s.perturbation_kinetic_energy_J());
  }
  EXPECT_GT(ke_peak, 0.0);
  for (int k = 0; k < 40; ++k) s.step(0.02);  // 0.8 s >> h^2 / nu ~ 0.4 s for this 1 mm box
  EXPECT_LT(s.perturbation_kinetic_energy_J(), 1e-3 * ke_peak);
  EXPECT_THROW(s.step(0.0), InputError);
}

/// Velocity at t = 0.1 s after one leg of a 20 deg saccade in n equal steps.
Eigen::VectorXd one_leg(const RotatingBox& box, int n, RotatingFlowOptions o) {
  const SaccadeProfile leg({20.0 * kDeg, 0.1, 0.0, false});
  o.coriolis_tolerance = 1e-12;
  RotatingFlowSolver s = box.solver([&](double t) { return leg.at(t); }, o);
  for (int k = 0; k < n; ++k) s.step(0.1 / n);
  EXPECT_NEAR(s.time_s(), 0.1, 1e-12);
  return s.velocity();
}

TEST(RotatingFlow, TemporalOrderTwoByStepHalving) {
  // Coriolis and convection on; the velocity at t = 0.1 s for 10, 20, 40 and 80 steps:
  // successive differences fall by 2^p, p ~ 2, with either Coriolis treatment.
  const RotatingBox box(2);
  for (CoriolisTreatment c : {CoriolisTreatment::implicit, CoriolisTreatment::extrapolated}) {
    RotatingFlowOptions o;
    o.coriolis = c;
    std::vector<Eigen::VectorXd> u;
    for (int n : {10, 20, 40, 80}) u.push_back(one_leg(box, n, o));
    const double e1 = (u[0] - u[1]).norm(), e2 = (u[1] - u[2]).norm(), e3 = (u[2] - u[3]).norm();
    std::printf("step halving (%s Coriolis): differences %.3e %.3e %.3e, orders %.3f %.3f\n",
                c == CoriolisTreatment::implicit ? "implicit" : "extrapolated", e1, e2, e3, std::log2(e1 / e2),
                std::log2(e2 / e3));
    EXPECT_NEAR(std::log2(e2 / e3), 2.0, 0.25);
  }
}

TEST(RotatingFlow, ExtrapolatedCoriolisDiffersFromImplicitAtSecondOrder) {
  // Both are second order; their difference is O(dt^2) and falls by ~4 per halving,
  // small against the Coriolis-driven part of the flow.
  const RotatingBox box(2);
  RotatingFlowOptions implicit, extrapolated;
  implicit.coriolis = CoriolisTreatment::implicit;
  extrapolated.coriolis = CoriolisTreatment::extrapolated;
  std::vector<double> d;
  for (int n : {20, 40, 80}) d.push_back((one_leg(box, n, implicit) - one_leg(box, n, extrapolated)).norm());
  const double scale = one_leg(box, 80, implicit).norm();
  std::printf("implicit - extrapolated Coriolis: %.3e %.3e %.3e (|u| %.3e), orders %.3f %.3f\n", d[0], d[1], d[2],
              scale, std::log2(d[0] / d[1]), std::log2(d[1] / d[2]));
  EXPECT_GT(d[2], 0.0);
  EXPECT_LT(d[0], 1e-2 * scale);
  EXPECT_NEAR(std::log2(d[1] / d[2]), 2.0, 0.3);
}

/// Steps of 2, 4 and 8 ms (five each) through one 10 deg leg of 60 ms and after it.
Eigen::VectorXd growing_steps(const RotatingBox& box, RotatingFlowOptions o, int* factorisations) {
  const SaccadeProfile leg({10.0 * kDeg, 0.06, 0.0, false});
  o.coriolis_tolerance = 1e-12;
  RotatingFlowSolver s = box.solver([&](double t) { return leg.at(t); }, o);
  for (double dt : {0.002, 0.004, 0.008})
    for (int k = 0; k < 5; ++k) s.step(dt);
  *factorisations = s.n_factorisations();
  return s.velocity();
}

TEST(RotatingFlow, OneFactorisationPerStepSizeMatchesTheExactStepRatioOperators) {
  // The first step of each new dt (ratio q = 2) solves its a0 = 5/3 by defect correction
  // on the a0 = 3/2 factorisation; the reference factorises every distinct a0.
  const RotatingBox box(2);
  for (CoriolisTreatment c : {CoriolisTreatment::implicit, CoriolisTreatment::extrapolated}) {
    RotatingFlowOptions reuse, exact;
    reuse.coriolis = exact.coriolis = c;
    exact.reuse_factorisation = false;
    int n_reuse = 0, n_exact = 0;
    const Eigen::VectorXd a = growing_steps(box, reuse, &n_reuse), b = growing_steps(box, exact, &n_exact);
    EXPECT_EQ(n_reuse, 3);
    EXPECT_EQ(n_exact, 5);
    EXPECT_GT(b.norm(), 0.0);
    EXPECT_LT((a - b).norm(), 1e-9 * b.norm());
  }
}

TEST(RotatingFlow, TwoKeptFactorisationsServeAlternatingStepSizes) {
  // A saccade train alternates two step sizes (saccade, fixation): with two kept
  // factorisations neither is made twice; with one, every switch refactorises. Same velocity.
  const RotatingBox box(2);
  const SaccadeProfile leg({10.0 * kDeg, 0.02, 0.0, false});
  std::vector<Eigen::VectorXd> u;
  for (int kept : {1, 2}) {
    RotatingFlowOptions o;
    o.kept_factorisations = kept;
    o.coriolis_tolerance = 1e-12;
    RotatingFlowSolver s = box.solver([&](double t) { return leg.at(std::fmod(t, 0.04)); }, o);
    for (int cycle = 0; cycle < 3; ++cycle) {
      for (int k = 0; k < 10; ++k) s.step(0.002);
      for (int k = 0; k < 5; ++k) s.step(0.004);
    }
    EXPECT_EQ(s.n_factorisations(), kept == 2 ? 2 : 6);
    u.push_back(s.velocity());
  }
  EXPECT_GT(u[0].norm(), 0.0);
  EXPECT_LT((u[0] - u[1]).norm(), 1e-9 * u[0].norm());
}

TEST(RotatingFlow, SchurCgAgreesWithTheDirectSolverToItsTolerance) {
  const RotatingBox box(2);
  const SaccadeProfile leg({20.0 * kDeg, 0.05, 0.0, false});
  auto run = [&](FlowSolverKind kind) {
    RotatingFrame frame;
    frame.axis = Eigen::Vector3d(1.0, 0.2, 0.0).normalized();
    frame.centre_m = Eigen::Vector3d(0.5e-3, 0.5e-3, -3e-3);
    frame.motion = [&](double t) { return leg.at(t); };
    SteadyState steady;
    steady.velocity_m_s = Eigen::VectorXd::Zero(3 * box.V.n_dofs());
    steady.pressure_Pa = Eigen::VectorXd::Zero(box.P.n_dofs());
    RotatingFlowOptions o;
    o.solver.kind = kind;
    o.solver.relative_tolerance = 1e-12;
    RotatingFlowSolver s(box.V, box.P, water(), box.bc, frame, steady, o);
    int iterations = 0;
    for (int k = 0; k < 20; ++k) iterations += s.step(0.0025).cg_iterations;
    return std::make_pair(Eigen::VectorXd(s.velocity()), iterations);
  };
  const auto [direct, it_direct] = run(FlowSolverKind::direct);
  const auto [schur, it_schur] = run(FlowSolverKind::schur_cg);
  EXPECT_EQ(it_direct, 0);
  EXPECT_GT(it_schur, 0);
  EXPECT_GT(direct.norm(), 0.0);
  EXPECT_LT((schur - direct).norm(), 1e-8 * direct.norm());
}

}  // namespace
}  // namespace aqueous::physics
