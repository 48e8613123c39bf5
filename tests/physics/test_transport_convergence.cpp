// Transport: manufactured advection-diffusion solution, observed
// orders in space (P1 ~ 2, P2 ~ 3 in L2, SUPG on) and the time error of
// CVODE against its tolerance.
//
// Unit cube, cellular flow u = U (sin(pi x) cos(pi y), -cos(pi x) sin(pi y), 0)
// (solenoidal, u.n = 0 on every face, interpolated in P2), closed box, and
//   c(x, t) = exp(-t) g(x),  g = cos(pi x) cos(pi y) cos(pi z) + 2   (dc/dn = 0 on every face)
//   R = dc/dt + u.grad c - D Lap c = exp(-t) (-g + u.grad g + 3 pi^2 D (g - 2))
#include "aqueous/fem/norms.hpp"
#include "aqueous/physics/transport.hpp"
#include "aqueous/physics/transport_solver.hpp"
#include "test_transport_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace aqueous {
namespace {

using physics::AdvectionForm;
using test::TransportBox;

constexpr double kPi = std::numbers::pi;
constexpr double kSpeed = 1.0;
constexpr double kD = 0.02;
constexpr double kEnd = 0.5;

double g_exact(const Eigen::Vector3d& x) {
  return std::cos(kPi * x.x()) * std::cos(kPi * x.y()) * std::cos(kPi * x.z()) + 2.0;
}

double r_exact(const Eigen::Vector3d& x) {
  const double cx = std::cos(kPi * x.x()), cy = std::cos(kPi * x.y()), cz = std::cos(kPi * x.z());
  const double sx = std::sin(kPi * x.x()), sy = std::sin(kPi * x.y()), sz = std::sin(kPi * x.z());
  const Eigen::Vector3d grad(-kPi * sx * cy * cz, -kPi * cx * sy * cz, -kPi * cx * cy * sz);
  const double g = cx * cy * cz + 2.0;
  return -g + test::cellular_flow(x, kSpeed).dot(grad) + 3.0 * kPi * kPi * kD * (g - 2.0);
}

struct MmsRun {
  double l2_error = 0.0;           ///< ||c_h(T) - c(T)|| / ||c(T)||
  Eigen::VectorXd concentration;
  long steps = 0, newton = 0, setups = 0;
  double peclet_max = 0.0;
};

MmsRun run_mms(const TransportBox& box, AdvectionForm form, double rtol, bool stop_at_outputs = true) {
  const Eigen::VectorXd u = box.velocity([](const Eigen::Vector3d& x) { return test::cellular_flow(x, kSpeed); });
  physics::TransportDiscretisation opt;
  opt.reference_diffusivity_m2_s = kD;
  const physics::TransportOperator op(*box.space, *box.velocity_space, {u}, opt);
  physics::TransportProblem problem;
  problem.velocity_coefficients = Eigen::VectorXd::Ones(1);
  problem.diffusivity_m2_s = kD;
  problem.form = form;
  problem.initial_concentration = fem::interpolate(*box.space, g_exact);
  problem.loads.push_back({[](double t) { return std::exp(-t); }, op.load(r_exact)});
  physics::TransportSolverOptions so;
  so.bdf.relative_tolerance = rtol;
  so.bdf.stop_at_outputs = stop_at_outputs;
  so.absolute_tolerance = 1e-3 * rtol;
  physics::TransportSolver solver(op, problem, so);
  const physics::TransportState s = solver.advance_to(kEnd);
  MmsRun run;
  const double scale = std::exp(-kEnd);
  run.l2_error = fem::l2_error(*box.space, s.concentration, [&](const Eigen::Vector3d& x) { return scale * g_exact(x); }) /
                 (scale * std::sqrt(4.0 + 1.0 / 8.0));  // ||g||_L2 = sqrt(4 + 1/8) on the unit cube
  run.concentration = s.concentration;
  const auto st = solver.stats();
  run.steps = st.bdf.steps;
  run.newton = st.bdf.newton_iterations;
  run.setups = st.bdf.linear_setups;
  run.peclet_max = op.peclet(Eigen::VectorXd::Ones(1), kD).max;
  EXPECT_LT(s.mass_balance_error, 1e-10);
  return run;
}

class MmsSpace : public ::testing::TestWithParam<int> {};

TEST_P(MmsSpace, ObservedOrderInSpace) {
  const int degree = GetParam();
  const std::vector<int> ns = degree == 1 ? std::vector<int>{4, 8, 16} : std::vector<int>{2, 4, 8};
  std::vector<double> conservative, advective;
  for (int n : ns) {
    TransportBox box({0, 0, 0}, {1, 1, 1}, n, degree);
    const MmsRun c = run_mms(box, AdvectionForm::conservative, 1e-7);
    const MmsRun a = run_mms(box, AdvectionForm::advective, 1e-7);
    conservative.push_back(c.l2_error);
    advective.push_back(a.l2_error);
    std::printf("MMS P%d n=%2d: %5d dofs, cell Pe max %.2f, relative L2 error conservative %.3e, advective %.3e "
                "(steps %ld, newton %ld, setups %ld)\n",
                degree, n, box.space->n_dofs(), c.peclet_max, c.l2_error, a.l2_error, c.steps, c.newton, c.setups);
  }
  const auto orders = [](const std::vector<double>& e) {
    return std::pair{std::log2(e[0] / e[1]), std::log2(e[1] / e[2])};
  };
  const auto [c0, c1] = orders(conservative);
  const auto [a0, a1] = orders(advective);
  std::printf("MMS P%d observed L2 orders: conservative %.2f, %.2f; advective %.2f, %.2f\n", degree, c0, c1, a0, a1);
  // The advective form is the plain SUPG discretisation: optimal order p + 1.
  EXPECT_NEAR(a1, degree + 1.0, 0.25);
  // The conservative form adds ((div u_h) c, v), u_h the P2 interpolant of the
  // (solenoidal) cellular flow: a consistent term whose error decays at least
  // as fast (faster before the asymptotic range); the forms agree on fine meshes.
  EXPECT_GT(c1, degree + 1.0 - 0.25);
  EXPECT_LT(conservative.back() / advective.back(), 1.5);
}

INSTANTIATE_TEST_SUITE_P(P1P2, MmsSpace, ::testing::Values(1, 2));

/// Time error ||c(rtol) - c(rtol = 1e-11)|| on a fixed mesh: CVODE's error is
/// proportional to its tolerance (BDF orders 1-5 chosen by CVODE).
TEST(MmsTime, ErrorFollowsTolerance) {
  TransportBox box({0, 0, 0}, {1, 1, 1}, 6, 1);
  const MmsRun reference = run_mms(box, AdvectionForm::conservative, 1e-11);
  const double norm = fem::l2_norm(*box.space, reference.concentration);
  std::vector<double> rtols = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7}, errors, steps;
  for (double rtol : rtols) {
    const MmsRun run = run_mms(box, AdvectionForm::conservative, rtol);
    errors.push_back(fem::l2_norm(*box.space, run.concentration - reference.concentration) / norm);
    steps.push_back(static_cast<double>(run.steps));
    std::printf("MMS time: rtol %.0e: time error %.3e, steps %ld\n", rtol, errors.back(), run.steps);
  }
  // least-squares slopes of log(error) against log(rtol) and log(steps)
  auto slope = [](const std::vector<double>& x, const std::vector<double>& y) {
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < x.size(); ++i) mx += std::log(x[i]) / x.size(), my += std::log(y[i]) / y.size();
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      sxy += (std::log(x[i]) - mx) * (std::log(y[i]) - my);
      sxx += (std::log(x[i]) - mx) * (std::log(x[i]) - mx);
    }
    return sxy / sxx;
  };
  const double tolerance_slope = slope(rtols, errors);
  const double effective_order = -slope(steps, errors);
  std::printf("MMS time: d log(error) / d log(rtol) = %.2f, effective order (error ~ steps^-q) q = %.2f\n",
              tolerance_slope, effective_order);
  EXPECT_NEAR(tolerance_slope, 1.0, 0.35);
  EXPECT_GT(effective_order, 1.5);  // variable order BDF beats implicit Euler
  for (std::size_t i = 0; i < rtols.size(); ++i) EXPECT_LT(errors[i], 30.0 * rtols[i]);

  // Interpolated outputs (no stop time) have the same accuracy.
  const MmsRun interpolated = run_mms(box, AdvectionForm::conservative, 1e-6, false);
  const double e_interp = fem::l2_norm(*box.space, interpolated.concentration - reference.concentration) / norm;
  std::printf("MMS time: rtol 1e-6 interpolated output: time error %.3e, steps %ld (stop time: %.3e, %.0f)\n",
              e_interp, interpolated.steps, errors[3], steps[3]);
  EXPECT_LT(e_interp, 30.0 * 1e-6);
}

}  // namespace
}  // namespace aqueous
