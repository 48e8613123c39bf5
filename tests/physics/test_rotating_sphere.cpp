// Eq. (8) against an exact solution: a fluid-filled sphere of radius a whose angular
// velocity about an axis e through its centre varies in time, started from rest.
//
// In the inertial frame the flow is azimuthal, u = (f(r, t) / r) e x x, with
//   df/dt = nu (f'' + 2 f'/r - 2 f / r^2),   f(a, t) = Omega(t) a,   f(r, 0) = 0
// (the l = 1 vector Laplacian; Stokes: the convection of this flow is a gradient at
// first order in Omega). For Omega(t) = Omega0 (1 - cos(sigma t)):
//   f = Omega0 r - Omega0 Re[e^{i sigma t} a j1(k r) / j1(k a)]        (k^2 = -i sigma / nu)
//     + sum_n c_n exp(-nu lambda_n^2 t) j1(lambda_n r),                (j1(lambda_n a) = 0)
// the c_n making f(r, 0) = 0 (the Womersley-type oscillation plus the decaying spin-up
// modes). The rotating frame's relative velocity, what the solver computes, is
//   w = (f / r - Omega(t)) e x x,
// driven by the Euler force -rho Omega' e x r. Omega0 is small (Coriolis 2 Omega x w is a
// relative 2 Omega0 / sigma ~ 1e-5 of the driving), so the linear solution is the reference.
//
// The sphere is a box mesh mapped onto the ball (ball_mesh.hpp).
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/fem/norms.hpp"
#include "aqueous/physics/rotating_flow.hpp"
#include "ball_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <vector>

namespace aqueous::physics {
namespace {

constexpr double kRadius = 1e-3;        // a [m]
constexpr double kNu = 7e-7;            // nu [m^2/s] (mu 7e-4 Pa s, rho 1000 kg/m^3)
constexpr double kSigma = 2.0 * std::numbers::pi;  // 1 Hz: Wo = a sqrt(sigma / nu) = 3.0
constexpr double kOmega0 = 1e-5;        // rad/s

template <class T>
T spherical_j1(T z) {
  return std::sin(z) / (z * z) - std::cos(z) / z;
}

/// The exact f(r, t) of the file comment.
class SphereSpinUp {
public:
  SphereSpinUp() {
    // zeros of j1 (tan x = x): bracketed in (n pi, (n + 1/2) pi), by bisection
    for (int n = 1; n <= 40; ++n) {
      double lo = n * std::numbers::pi + 1e-9, hi = (n + 0.5) * std::numbers::pi - 1e-9;
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (spherical_j1(lo) * spherical_j1(mid) <= 0.0 ? hi : lo) = mid;
      }
      lambda_.push_back(0.5 * (lo + hi) / kRadius);
    }
    // c_n = int_0^a f_h(r, 0) j1(lambda_n r) r^2 dr / int_0^a j1(lambda_n r)^2 r^2 dr,
    // f_h(r, 0) = -f_p(r, 0); composite Simpson with 4000 intervals
    const int m = 4000;
    for (double lambda : lambda_) {
      double num = 0.0, den = 0.0;
      for (int i = 0; i <= m; ++i) {
        const double r = kRadius * i / m, w = (i == 0 || i == m) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        const double j = r > 0.0 ? spherical_j1(lambda * r) : 0.0;
        num += w * -particular(r, 0.0) * j * r * r;
        den += w * j * j * r * r;
      }
      c_.push_back(num / den);
    }
  }
  static std::complex<double> k() { return std::sqrt(std::complex<double>(0.0, -kSigma / kNu)); }
  static double particular(double r, double t) {
    if (r == 0.0) return 0.0;
    const std::complex<double> ka = k() * kRadius;
    const std::complex<double> osc = std::exp(std::complex<double>(0.0, kSigma * t)) * kRadius *
                                     spherical_j1(k() * r) / spherical_j1(ka);
    return kOmega0 * r - kOmega0 * osc.real();
  }
  double f(double r, double t) const {
    double value = particular(r, t);
    if (r == 0.0) return 0.0;
    for (std::size_t n = 0; n < lambda_.size(); ++n)
      value += c_[n] * std::exp(-kNu * lambda_[n] * lambda_[n] * t) * spherical_j1(lambda_[n] * r);
    return value;
  }
  static double omega(double t) { return kOmega0 * (1.0 - std::cos(kSigma * t)); }
  /// The relative velocity w(x, t) (axis z through the origin).
  Eigen::Vector3d relative(const Eigen::Vector3d& x, double t) const {
    const double r = x.norm();
    if (r == 0.0) return Eigen::Vector3d::Zero();
    return (f(r, t) / r - omega(t)) * Eigen::Vector3d(-x.y(), x.x(), 0.0);
  }

private:
  std::vector<double> lambda_, c_;
};

struct SphereRun {
  double relative_l2_error = 0.0;  ///< ||w_h - w|| / ||w|| at t_end
  Eigen::VectorXd velocity;
};

SphereRun run_sphere(int n, int steps, double t_end_s, const SphereSpinUp& exact) {
  const mesh::Mesh mesh = test::ball_mesh(n, kRadius);
  const fem::FESpace V(mesh, 2), P(mesh, 1);
  FlowParams water;
  water.viscosity_Pa_s = 7e-4;
  water.density_kg_m3 = 1000.0;
  FlowBoundaries bc;
  bc.no_slip = {1, 2, 3, 4, 5, 6};
  RotatingFrame frame;
  frame.axis = Eigen::Vector3d::UnitZ();
  frame.centre_m = Eigen::Vector3d::Zero();
  frame.motion = [](double t) {
    return SaccadeState{kOmega0 * (t - std::sin(kSigma * t) / kSigma), SphereSpinUp::omega(t),
                        kOmega0 * kSigma * std::sin(kSigma * t)};
  };
  SteadyState rest;
  rest.velocity_m_s = Eigen::VectorXd::Zero(3 * V.n_dofs());
  rest.pressure_Pa = Eigen::VectorXd::Zero(P.n_dofs());
  RotatingFlowOptions options;
  options.solver.kind = FlowSolverKind::direct;
  options.convection = false;  // the reference is the linear (Stokes) solution
  RotatingFlowSolver solver(V, P, water, bc, frame, rest, options);
  for (int k = 0; k < steps; ++k) solver.step(t_end_s / steps);
  EXPECT_NEAR(solver.time_s(), t_end_s, 1e-12);
  const int nd = V.n_dofs();
  double err2 = 0.0, norm2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const auto component = [&, i](const Eigen::Vector3d& x) { return exact.relative(x, t_end_s)(i); };
    const double e = fem::l2_error(V, solver.velocity().segment(i * nd, nd), component);
    const double z = fem::l2_error(V, Eigen::VectorXd::Zero(nd), component);
    err2 += e * e;
    norm2 += z * z;
  }
  return {std::sqrt(err2 / norm2), solver.velocity()};
}

TEST(RotatingSphere, ExactSolutionIsConsistent) {
  const SphereSpinUp exact;
  // at rest at t = 0, the wall moves with the sphere (relative w = 0 at r = a), and the
  // spin-up series makes f(r, 0) = 0 to the truncation of 40 modes
  for (double r : {0.2e-3, 0.5e-3, 0.9e-3}) EXPECT_NEAR(exact.f(r, 0.0), 0.0, 2e-3 * kOmega0 * kRadius) << r;
  for (double t : {0.1, 0.25, 0.6}) EXPECT_NEAR(exact.f(kRadius, t), SphereSpinUp::omega(t) * kRadius, 1e-12 * kOmega0 * kRadius);
  // the profile at the quarter period is not small: the test compares a real flow
  const double w_max = exact.relative(Eigen::Vector3d(0.7e-3, 0, 0), 0.25).norm();
  EXPECT_GT(w_max, 0.05 * kOmega0 * kRadius);
}

TEST(RotatingSphere, SpinUpMatchesTheWomersleyTypeSolutionWithOrderTwoInSpaceAndTime) {
  const SphereSpinUp exact;
  const double t_end = 0.25;  // a quarter period: omega' at its peak
  // space: dt small enough (40 steps) that the temporal error is below the spatial one
  const SphereRun coarse = run_sphere(4, 40, t_end, exact), fine = run_sphere(8, 40, t_end, exact);
  const double space_order = std::log2(coarse.relative_l2_error / fine.relative_l2_error);
  std::printf("sphere, Wo = %.2f: relative L2 error of w at t = %.2f s: %.4e (n = 4), %.4e (n = 8), order %.2f\n",
              kRadius * std::sqrt(kSigma / kNu), t_end, coarse.relative_l2_error, fine.relative_l2_error, space_order);
  EXPECT_LT(fine.relative_l2_error, 0.05);
  EXPECT_GT(space_order, 1.6);
  // time: on one mesh, the successive differences of 5, 10 and 20 steps fall by 2^p, p ~ 2
  const SphereRun s5 = run_sphere(4, 5, t_end, exact), s10 = run_sphere(4, 10, t_end, exact),
                  s20 = run_sphere(4, 20, t_end, exact);
  const double d1 = (s5.velocity - s10.velocity).norm(), d2 = (s10.velocity - s20.velocity).norm();
  const double time_order = std::log2(d1 / d2);
  std::printf("sphere, n = 4: |u(5) - u(10)| / |u(10) - u(20)| = %.3f, temporal order %.2f; errors %.4e %.4e %.4e\n",
              d1 / d2, time_order, s5.relative_l2_error, s10.relative_l2_error, s20.relative_l2_error);
  EXPECT_GT(time_order, 1.7);
  EXPECT_LT(time_order, 2.5);
}

}  // namespace
}  // namespace aqueous::physics
