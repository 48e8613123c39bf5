// Eq. (8) against the inertial frame: a fluid-filled ball spun up about an axis e through
// its centre, solved twice.
//
//  - Rotating frame (RotatingFlowSolver): walls at rest, the relative velocity w driven by
//    the Euler force -rho Omega' e x r, with convection (w.grad) w, Coriolis 2 rho Omega e x w
//    and the centrifugal force in the modified pressure P = p - (rho/2) |Omega e x r|^2.
//  - Inertial frame (the reference below): Navier-Stokes for U with the wall velocity
//    Omega(t) e x x, by the same BDF2 with extrapolated convection on the same mesh.
//
// For an axisymmetric flow the two are the same flow, U = w + Omega e x x and p = P +
// (rho/2) Omega^2 s^2 (s the distance from the axis): the inertial convection
// ((w + Omega e x x).grad)(w + Omega e x x) = (w.grad) w + 2 Omega e x w + Omega^2 e x (e x x)
// exactly when ((e x x).grad) w = e x w, which is axisymmetry. The discrete w of a mesh that
// is not axisymmetric breaks it at O(h^2), and the two schemes differ at O(dt^2), so the
// two solutions must meet at order 2 under refinement. At Re = Omega a^2 / nu ~ 7 the spin-up
// drives a meridional (Ekman-like) circulation; in the rotating frame it is the Coriolis force
// 2 Omega e x w that drives it, so a wrong Coriolis factor or sign would show as a difference
// of the size of that circulation.
//
// Second test: a manufactured solution of the transient Stokes-Coriolis system about an
// oblique axis, u = g(t) phi(x) with phi divergence-free and zero on the walls: the error
// against the exact u, and order 2 in time for both Coriolis treatments.
#include "aqueous/fem/assembly.hpp"
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/mesh/box_mesh.hpp"
#include "aqueous/physics/navier_stokes_fixed_point.hpp"
#include "aqueous/physics/rotating_flow.hpp"
#include "ball_mesh.hpp"
#include "test_stokes_utils.hpp"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace aqueous::physics {
namespace {

constexpr double kRho = 1000.0;  // kg/m^3
constexpr double kMu = 7e-4;     // Pa s

FlowParams water() {
  FlowParams p;
  p.viscosity_Pa_s = kMu;
  p.density_kg_m3 = kRho;
  return p;
}

/// Block-diagonal scalar mass applied per velocity component.
Eigen::VectorXd mass_apply(const Eigen::SparseMatrix<double>& mass, const Eigen::VectorXd& u) {
  const auto n = mass.rows();
  Eigen::VectorXd out(u.size());
  for (int i = 0; i < 3; ++i) out.segment(i * n, n) = mass * u.segment(i * n, n);
  return out;
}

double mass_norm(const Eigen::SparseMatrix<double>& mass, const Eigen::VectorXd& u) {
  return std::sqrt(u.dot(mass_apply(mass, u)));
}

Eigen::Vector3d dof_vector(const Eigen::VectorXd& u, int n, int k) { return {u(k), u(n + k), u(2 * n + k)}; }

// ---------------------------------------------------------------------------------------
// Spin-up of a ball: rotating frame against the inertial frame.

constexpr double kRadius = 1e-3;                   // a [m]
constexpr double kSigma = 2.0 * std::numbers::pi;  // rad/s
constexpr double kOmega0 = 5.0;                    // rad/s: Re = Omega0 a^2 / nu = 7.1
constexpr double kSpinUpEnd = 0.25;                // s: omega = Omega0, omega' at its peak
const Eigen::Vector3d kAxis = Eigen::Vector3d(1.0, 2.0, 2.0) / 3.0;  // oblique to the mesh

double spin_omega(double t) { return kOmega0 * (1.0 - std::cos(kSigma * t)); }

struct FrameRuns {
  double velocity_difference = 0.0;  ///< ||U - Omega e x x - w|| / ||w|| at the end
  double pressure_difference = 0.0;  ///< ||(p - P - (rho/2) Omega^2 s^2) - mean|| / ||p - mean||
  double meridional_fraction = 0.0;  ///< ||w - (w.e_phi) e_phi|| / ||w|| of the rotating-frame run
};

FrameRuns spin_up_in_both_frames(int n, int steps) {
  const mesh::Mesh mesh = aqueous::test::ball_mesh(n, kRadius);
  const fem::FESpace V(mesh, 2), P(mesh, 1);
  const int n2 = V.n_dofs();
  const double dt = kSpinUpEnd / steps;
  const std::vector<int> walls = {1, 2, 3, 4, 5, 6};
  const Eigen::SparseMatrix<double> mass = fem::assemble_mass(V, 1.0);

  // rotating frame
  FlowBoundaries no_slip;
  no_slip.no_slip = walls;
  RotatingFrame frame;
  frame.axis = kAxis;
  frame.motion = [](double t) {
    return SaccadeState{kOmega0 * (t - std::sin(kSigma * t) / kSigma), spin_omega(t),
                        kOmega0 * kSigma * std::sin(kSigma * t)};
  };
  SteadyState rest;
  rest.velocity_m_s = Eigen::VectorXd::Zero(3 * n2);
  rest.pressure_Pa = Eigen::VectorXd::Zero(P.n_dofs());
  RotatingFlowOptions options;
  options.solver.kind = FlowSolverKind::direct;
  RotatingFlowSolver rotating(V, P, water(), no_slip, frame, rest, options);
  for (int k = 0; k < steps; ++k) rotating.step(dt);

  // inertial frame: constant-step BDF2, (3 u^(n+1) - 4 u^n + u^(n-1)) / (2 dt), history u^(-1) = u^0 = 0,
  // convection at u* = 2 u^n - u^(n-1), the wall moving with Omega(t^(n+1)) e x x
  FlowBoundaries moving;
  moving.prescribed = walls;
  FlowParams p = water();
  p.reaction_kg_m3_s = 1.5 * kRho / dt;
  FlowSolverOptions direct;
  direct.kind = FlowSolverKind::direct;
  const StokesProblem inertial(V, P, p, moving, direct);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * n2), u_prev = u, p_inertial;
  for (int k = 0; k < steps; ++k) {
    const double omega = spin_omega((k + 1) * dt);
    FlowForcing forcing;
    forcing.load_N = -(kRho / dt) * mass_apply(mass, -2.0 * u + 0.5 * u_prev) -
                     convection_load(V, 2.0 * u - u_prev, kRho);
    forcing.prescribed_velocity_m_s = [omega](const Eigen::Vector3d& x) -> Eigen::Vector3d {
      return omega * kAxis.cross(x);
    };
    FlowSolution sol = inertial.solve(forcing);
    u_prev = std::move(u);
    u = std::move(sol.velocity_m_s);
    p_inertial = std::move(sol.pressure_Pa);
  }
  EXPECT_NEAR(rotating.time_s(), kSpinUpEnd, 1e-12);

  const double omega = spin_omega(kSpinUpEnd);
  const Eigen::VectorXd& w = rotating.velocity();
  const Eigen::VectorXd w_from_inertial =
      u - test::interpolate_velocity(V, [omega](const Eigen::Vector3d& x) -> Eigen::Vector3d { return omega * kAxis.cross(x); });
  FrameRuns out;
  out.velocity_difference = mass_norm(mass, w_from_inertial - w) / mass_norm(mass, w);

  Eigen::VectorXd meridional(3 * n2);
  for (int k = 0; k < n2; ++k) {
    const Eigen::Vector3d x = V.dof_coordinates()[k], wk = dof_vector(w, n2, k), ex = kAxis.cross(x);
    const Eigen::Vector3d m = ex.norm() > 1e-9 * kRadius ? Eigen::Vector3d(wk - wk.dot(ex) / ex.squaredNorm() * ex) : wk;
    for (int i = 0; i < 3; ++i) meridional(i * n2 + k) = m(i);
  }
  out.meridional_fraction = mass_norm(mass, meridional) / mass_norm(mass, w);

  // pressures: p = P + (rho/2) Omega^2 s^2, each up to a constant (zero mean of the pressure space)
  const Eigen::SparseMatrix<double> pressure_mass = fem::assemble_mass(P, 1.0);
  const Eigen::VectorXd weights = pressure_mass * Eigen::VectorXd::Ones(P.n_dofs());
  auto centred = [&](Eigen::VectorXd q) {
    q.array() -= weights.dot(q) / weights.sum();
    return q;
  };
  Eigen::VectorXd p_from_rotating = rotating.pressure();
  for (int k = 0; k < P.n_dofs(); ++k)
    p_from_rotating(k) += 0.5 * kRho * omega * omega * kAxis.cross(P.dof_coordinates()[k]).squaredNorm();
  const Eigen::VectorXd dp = centred(p_inertial) - centred(p_from_rotating), pi = centred(p_inertial);
  out.pressure_difference = std::sqrt(dp.dot(pressure_mass * dp) / pi.dot(pressure_mass * pi));
  return out;
}

TEST(RotatingFrames, SpinUpInTheRotatingFrameEqualsTheInertialFrameSolutionAfterTransformation) {
  const FrameRuns coarse = spin_up_in_both_frames(4, 20), fine = spin_up_in_both_frames(8, 40);
  const double velocity_order = std::log2(coarse.velocity_difference / fine.velocity_difference);
  const double pressure_order = std::log2(coarse.pressure_difference / fine.pressure_difference);
  std::printf("ball spin-up, Re = %.1f: meridional part of w %.3f (n = 4), %.3f (n = 8); |w_rot - (U - Omega e x x)| / |w| "
              "%.3e, %.3e (order %.2f); pressure %.3e, %.3e (order %.2f)\n",
              kOmega0 * kRadius * kRadius * kRho / kMu, coarse.meridional_fraction, fine.meridional_fraction,
              coarse.velocity_difference, fine.velocity_difference, velocity_order, coarse.pressure_difference,
              fine.pressure_difference, pressure_order);
  // the Coriolis-driven circulation is a real part of the flow ...
  EXPECT_GT(fine.meridional_fraction, 0.02);
  // ... and the two frames agree far below its size, closer on the finer mesh and step
  EXPECT_LT(fine.velocity_difference, 0.1 * fine.meridional_fraction);
  EXPECT_GT(velocity_order, 1.5);
  EXPECT_LT(fine.pressure_difference, 0.02);
  EXPECT_GT(pressure_order, 1.5);
}

// ---------------------------------------------------------------------------------------
// Manufactured transient Stokes-Coriolis solution in the box [0, L]^3.

constexpr double kSide = 5e-3;       // L [m]
constexpr double kU0 = 0.1;          // m/s: max |phi| ~ 7e-5 m/s
constexpr double kP0 = 1e-3;         // Pa
constexpr double kSpin = 10.0;       // rad/s: 2 omega against d/dt ~ sigma = 6.3 rad/s
constexpr double kMmsEnd = 0.5;      // s: g = 1 - cos(sigma t) at its peak
const Eigen::Vector3d kMmsAxis = Eigen::Vector3d(1.0, 2.0, 3.0).normalized();
const Eigen::Vector3d kMmsCentre = Eigen::Vector3d(0.4, 0.5, 0.6) * kSide;

// a(s) = s^2 (1 - s)^2 and its derivatives
double a0(double s) { return s * s * (1 - s) * (1 - s); }
double a1(double s) { return 2 * s * (1 - s) * (1 - 2 * s); }
double a2(double s) { return 2 * (1 - 6 * s + 6 * s * s); }
double a3(double s) { return 12 * (2 * s - 1); }

/// phi = curl(psi e_z), psi = U0 L a(X) a(Y) a(Z): divergence-free, zero on the box walls.
Eigen::Vector3d phi(const Eigen::Vector3d& x) {
  const Eigen::Vector3d s = x / kSide;
  return kU0 * Eigen::Vector3d(a0(s.x()) * a1(s.y()) * a0(s.z()), -a1(s.x()) * a0(s.y()) * a0(s.z()), 0.0);
}
Eigen::Vector3d laplacian_phi(const Eigen::Vector3d& x) {
  const Eigen::Vector3d s = x / kSide;
  const double X = s.x(), Y = s.y(), Z = s.z();
  return kU0 / (kSide * kSide) *
         Eigen::Vector3d(a2(X) * a1(Y) * a0(Z) + a0(X) * a3(Y) * a0(Z) + a0(X) * a1(Y) * a2(Z),
                         -(a3(X) * a0(Y) * a0(Z) + a1(X) * a2(Y) * a0(Z) + a1(X) * a0(Y) * a2(Z)), 0.0);
}
/// P = g(t) pi(x), pi = P0 (X - 1/2)(Y - 1/2), zero mean as the solver normalises it.
Eigen::Vector3d grad_pi(const Eigen::Vector3d& x) {
  const Eigen::Vector3d s = x / kSide;
  return kP0 / kSide * Eigen::Vector3d(s.y() - 0.5, s.x() - 0.5, 0.0);
}
double g(double t) { return 1.0 - std::cos(kSigma * t); }
double g_dot(double t) { return kSigma * std::sin(kSigma * t); }
SaccadeState spin(double t) {
  return {kSpin * (1.0 - std::cos(kSigma * t)) / kSigma, kSpin * std::sin(kSigma * t),
          kSpin * kSigma * std::cos(kSigma * t)};
}

struct MmsRun {
  double relative_error = 0.0;  ///< ||u_h - u|| / ||u|| at the end
  Eigen::VectorXd velocity;
};

/// @param coriolis_in_the_force  false leaves 2 rho omega e x u out of the manufactured force
MmsRun run_manufactured(int n, int steps, CoriolisTreatment coriolis, bool coriolis_in_the_force = true) {
  const mesh::Mesh mesh = mesh::box_mesh({0, 0, 0}, {kSide, kSide, kSide}, n, n, n);
  const fem::FESpace V(mesh, 2), P(mesh, 1);
  FlowBoundaries bc;
  bc.no_slip = {1, 2, 3, 4, 5, 6};
  RotatingFrame frame;
  frame.axis = kMmsAxis;
  frame.centre_m = kMmsCentre;
  frame.motion = spin;
  SteadyState rest;  // u = g(0) phi = 0
  rest.velocity_m_s = Eigen::VectorXd::Zero(3 * V.n_dofs());
  rest.pressure_Pa = Eigen::VectorXd::Zero(P.n_dofs());
  RotatingFlowOptions options;
  options.solver.kind = FlowSolverKind::direct;
  options.convection = false;
  options.coriolis = coriolis;
  options.coriolis_tolerance = 1e-10;
  // f = rho du/dt + 2 rho w x u + rho w' x r - mu Lap u + grad P: what eq. (8) without convection needs
  options.body_force_N_m3 = [coriolis_in_the_force](const Eigen::Vector3d& x, double t) -> Eigen::Vector3d {
    const SaccadeState s = spin(t);
    const Eigen::Vector3d u = g(t) * phi(x);
    Eigen::Vector3d f = kRho * g_dot(t) * phi(x) + kRho * s.omega_dot_rad_s2 * kMmsAxis.cross(x - kMmsCentre) -
                        kMu * g(t) * laplacian_phi(x) + g(t) * grad_pi(x);
    if (coriolis_in_the_force) f += 2.0 * kRho * s.omega_rad_s * kMmsAxis.cross(u);
    return f;
  };
  RotatingFlowSolver solver(V, P, water(), bc, frame, rest, options);
  for (int k = 0; k < steps; ++k) solver.step(kMmsEnd / steps);
  const Eigen::SparseMatrix<double> mass = fem::assemble_mass(V, 1.0);
  const Eigen::VectorXd exact = test::interpolate_velocity(V, [](const Eigen::Vector3d& x) -> Eigen::Vector3d { return g(kMmsEnd) * phi(x); });
  return {mass_norm(mass, solver.velocity() - exact) / mass_norm(mass, exact), solver.velocity()};
}

TEST(RotatingFlowManufactured, TransientStokesCoriolisConvergesToTheExactSolutionAtOrderTwoInTime) {
  for (const CoriolisTreatment coriolis : {CoriolisTreatment::extrapolated, CoriolisTreatment::implicit}) {
    const char* name = coriolis == CoriolisTreatment::extrapolated ? "extrapolated" : "implicit";
    const MmsRun s10 = run_manufactured(4, 10, coriolis), s20 = run_manufactured(4, 20, coriolis),
                 s40 = run_manufactured(4, 40, coriolis), s80 = run_manufactured(4, 80, coriolis);
    const double d1 = (s10.velocity - s20.velocity).norm(), d2 = (s20.velocity - s40.velocity).norm(),
                 d3 = (s40.velocity - s80.velocity).norm();
    const double order1 = std::log2(d1 / d2), order2 = std::log2(d2 / d3);
    std::printf("Stokes-Coriolis MMS, %s Coriolis, n = 4: errors %.4e %.4e %.4e %.4e (10..80 steps); "
                "temporal orders %.2f %.2f\n",
                name, s10.relative_error, s20.relative_error, s40.relative_error, s80.relative_error, order1, order2);
    EXPECT_GT(order1, 1.7) << name;
    EXPECT_LT(order1, 2.6) << name;  // 10 -> 20 steps is not yet asymptotic
    EXPECT_GT(order2, 1.8) << name;
    EXPECT_LT(order2, 2.3) << name;
    // with enough steps what remains is the P2 error of the quartic phi on 4^3 cells
    EXPECT_LT(s80.relative_error, 0.05) << name;
  }
  // the error falls with the mesh, to the exact solution of eq. (8) with its Coriolis term ...
  const MmsRun fine = run_manufactured(8, 40, CoriolisTreatment::extrapolated);
  // ... and a force that leaves the Coriolis term out lands far from it
  const MmsRun without = run_manufactured(8, 40, CoriolisTreatment::extrapolated, false);
  std::printf("Stokes-Coriolis MMS, n = 8, 40 steps: error %.4e; with the Coriolis term left out of the force %.4e\n",
              fine.relative_error, without.relative_error);
  EXPECT_LT(fine.relative_error, 0.02);
  EXPECT_GT(without.relative_error, 20.0 * fine.relative_error);
}

}  // namespace
}  // namespace aqueous::physics
