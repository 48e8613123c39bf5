// Transport: drug diffusivity, discrete identities of the operator,
// pure diffusion of a Gaussian against the analytic solution, mass
// conservation in a closed box.
#include "aqueous/common/error.hpp"
#include "aqueous/fem/norms.hpp"
#include "aqueous/physics/drug_properties.hpp"
#include "aqueous/physics/transport.hpp"
#include "aqueous/physics/transport_solver.hpp"
#include "aqueous/physics/transport_sources.hpp"
#include "test_transport_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace aqueous {
namespace {

using physics::AdvectionForm;
using test::TransportBox;

TEST(DrugProperties, BimatoprostStokesEinstein) {
  physics::DrugParams p;
  p.molecular_weight_g_mol = 415.6;
  p.temperature_K = 34.51 + 273.15;
  p.viscosity_Pa_s = 0.7269e-3;
  const physics::DrugDiffusivity d = physics::drug_diffusivity(p);
  std::printf("bimatoprost: r = %.4f nm, D = %.4e m^2/s (Young et al. 1980: %.4e m^2/s)\n", d.radius_m * 1e9,
              d.diffusivity_m2_s, d.young_1980_m2_s);
  // Erickson (2009): R_min = 0.066 M^(1/3) nm
  EXPECT_NEAR(d.radius_m * 1e9, 0.066 * std::cbrt(415.6), 0.003);
  EXPECT_NEAR(d.radius_m * 1e9, 0.4936, 5e-4);
  EXPECT_NEAR(d.diffusivity_m2_s, 6.28e-10, 0.01e-10);
  // D r is fixed by k_B T / (6 pi mu)
  EXPECT_NEAR(d.diffusivity_m2_s * d.radius_m /
                  (1.380649e-23 * p.temperature_K / (6.0 * std::numbers::pi * p.viscosity_Pa_s)),
              1.0, 1e-12);
  EXPECT_NEAR(d.young_1980_m2_s, 4.73e-10, 0.01e-10);
  p.molecular_weight_g_mol = -1.0;
  EXPECT_THROW(physics::drug_diffusivity(p), InputError);
}

/// Column sums: 1^T M_s = 0, 1^T S_i = 0, 1^T K = 1^T K_s = 0, 1^T C_i = q_i.
class OperatorIdentities : public ::testing::TestWithParam<int> {};

TEST_P(OperatorIdentities, ColumnSumsGiveTheOutflow) {
  const int degree = GetParam();
  TransportBox box({0, 0, 0}, {1, 1, 1}, 3, degree);
  const int outlet = box.mesh.boundary_tag("xmax");
  // inflow through xmin, outflow through xmax, plus a cellular part
  const Eigen::VectorXd u0 = box.velocity([](const Eigen::Vector3d& x) {
    return Eigen::Vector3d(1.0 + 0.3 * x.y(), 0.0, 0.2 * x.z() * (1 - x.z()));
  });
  const Eigen::VectorXd u1 = box.velocity([](const Eigen::Vector3d& x) { return test::cellular_flow(x, 0.7); });
  physics::TransportDiscretisation opt;
  opt.outlet_tags = {outlet};
  opt.reference_diffusivity_m2_s = 0.01;
  opt.reference_coefficients = Eigen::Vector2d(1.0, 0.5);
  const physics::TransportOperator op(*box.space, *box.velocity_space, {u0, u1}, opt);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(op.n_dofs());
  EXPECT_NEAR(op.volume_m3(), 1.0, 1e-12);
  EXPECT_LT((op.supg_mass().transpose() * ones).lpNorm<Eigen::Infinity>(), 1e-13);
  EXPECT_LT((op.diffusion().transpose() * ones).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LT((op.supg_diffusion().transpose() * ones).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_GT(op.supg_mass().norm(), 0.0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT((op.supg_advection(i).transpose() * ones).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_LT((op.advection(i).transpose() * ones - op.outflow(i)).lpNorm<Eigen::Infinity>(), 1e-12);
  }
  // outflow of c = 1 through xmax: int (1 + 0.3 y) dy dz = 1.15 (u_x is exact in P2)
  EXPECT_NEAR(op.outflow(0).sum(), 1.15, 1e-12);
  EXPECT_NEAR(op.outflow(1).sum(), 0.0, 1e-12);
  // advective form: C - Div = (u.grad c, v) - <(u.n) c, v>_inflow: applied to c = 1 gives
  // the inflow boundary term only, -<u.n, v>_xmin = <1, v>_xmin (u.n = -1 there)
  const Eigen::VectorXd a_form = (op.advection(0) - op.divergence(0)) * ones;
  const Eigen::VectorXd inflow = op.boundary_load({box.mesh.boundary_tag("xmin")},
                                                  [](const Eigen::Vector3d& x) { return 1.0 + 0.3 * x.y(); });
  EXPECT_LT((a_form - inflow).lpNorm<Eigen::Infinity>(), 1e-12);
  // int div u dx = net boundary flux = 0 (in through xmin what leaves through xmax)
  EXPECT_NEAR(ones.dot(op.divergence(0) * ones), 0.0, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(P1P2, OperatorIdentities, ::testing::Values(1, 2));

TEST(TransportOperator, RejectsFlowOfAnotherMesh) {
  TransportBox box({0, 0, 0}, {1, 1, 1}, 2, 1);
  TransportBox other({0, 0, 0}, {1, 1, 1}, 3, 1);
  const Eigen::VectorXd u = other.velocity([](const Eigen::Vector3d&) { return Eigen::Vector3d(1, 0, 0); });
  physics::TransportDiscretisation opt;
  opt.reference_diffusivity_m2_s = 1.0;
  EXPECT_THROW(physics::TransportOperator(*box.space, *box.velocity_space, {u}, opt), InputError);
  opt.reference_diffusivity_m2_s = 0.0;  // SUPG without D_s
  const Eigen::VectorXd ok = box.velocity([](const Eigen::Vector3d&) { return Eigen::Vector3d(1, 0, 0); });
  EXPECT_THROW(physics::TransportOperator(*box.space, *box.velocity_space, {ok}, opt), InputError);
}

/// Gaussian diffusing in a closed box, far from the walls:
/// c = M (2 pi s^2)^(-3/2) exp(-r^2 / (2 s^2)), s^2 = s0^2 + 2 D t.
double gaussian_diffusion_error(int n, int degree, double* mass_error) {
  const double half = 0.6, s0 = 0.12, D = 1.0, t_end = 0.004, dose = 1.0;
  TransportBox box({-half, -half, -half}, {half, half, half}, n, degree);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3 * box.velocity_space->n_dofs());
  physics::TransportDiscretisation opt;
  opt.supg = false;
  const physics::TransportOperator op(*box.space, *box.velocity_space, {zero}, opt);
  physics::TransportProblem problem;
  problem.velocity_coefficients = Eigen::VectorXd::Ones(1);
  problem.diffusivity_m2_s = D;
  problem.initial_concentration = physics::injection_bolus(op, Eigen::Vector3d::Zero(), std::sqrt(2.0) * s0, dose);
  physics::TransportSolverOptions so;
  so.bdf.relative_tolerance = 1e-6;
  physics::TransportSolver solver(op, problem, so);
  const physics::TransportState s = solver.advance_to(t_end);
  const auto st = solver.stats();
  std::printf("  n=%d P%d: %d dofs, steps %ld, newton %ld, setups %ld, setup %.2f s, factor %.2f s, integrate %.2f s\n", n,
              degree, op.n_dofs(), st.bdf.steps, st.bdf.newton_iterations, st.bdf.linear_setups, st.setup_s,
              st.factorisation_s, st.integration_s);
  const double s2 = s0 * s0 + 2.0 * D * t_end;
  const auto exact = [&](const Eigen::Vector3d& x) {
    return dose * std::pow(2.0 * std::numbers::pi * s2, -1.5) * std::exp(-x.squaredNorm() / (2.0 * s2));
  };
  *mass_error = std::abs(s.in_fluid - dose) / dose;
  const double peak = dose * std::pow(2.0 * std::numbers::pi * s2, -1.5);
  return fem::l2_error(*box.space, s.concentration, exact) / (peak * std::pow(2 * half, 1.5));
}

TEST(TransportDiffusion, GaussianMatchesAnalyticSolution) {
  for (int degree : {1, 2}) {
    const int n0 = degree == 1 ? 8 : 4;
    double mass_error = 0.0;
    const double e0 = gaussian_diffusion_error(n0, degree, &mass_error);
    const double e1 = gaussian_diffusion_error(2 * n0, degree, &mass_error);
    const double order = std::log2(e0 / e1);
    std::printf("Gaussian diffusion P%d: relative L2 error %.3e (n=%d) %.3e (n=%d), order %.2f, mass error %.1e\n",
                degree, e0, n0, e1, 2 * n0, order, mass_error);
    EXPECT_LT(e1, degree == 1 ? 0.03 : 0.02);
    EXPECT_NEAR(order, degree + 1.0, 0.5);
    EXPECT_LT(mass_error, 1e-10);
  }
}

/// Closed box, solenoidal cellular flow with u.n = 0 on all faces: no drug
/// leaves. The conservative form keeps int c_h = dose to round-off; the
/// advective form creates -int (div u_h) c (the P2 interpolant is only weakly
/// solenoidal), and the balance including it still closes.
TEST(TransportConservation, ClosedBoxConservesMass) {
  TransportBox box({0, 0, 0}, {1, 1, 1}, 6, 1);
  const Eigen::VectorXd u = box.velocity([](const Eigen::Vector3d& x) { return test::cellular_flow(x, 1.0); });
  physics::TransportDiscretisation opt;
  opt.reference_diffusivity_m2_s = 2e-3;
  const physics::TransportOperator op(*box.space, *box.velocity_space, {u}, opt);
  const physics::PecletSummary pe = op.peclet(Eigen::VectorXd::Ones(1), 2e-3);
  std::printf("closed box: cell Peclet max %.1f, mean %.1f\n", pe.max, pe.mean);
  const double dose = 2.5;
  for (AdvectionForm form : {AdvectionForm::conservative, AdvectionForm::advective}) {
    physics::TransportProblem problem;
    problem.velocity_coefficients = Eigen::VectorXd::Ones(1);
    problem.diffusivity_m2_s = 2e-3;
    problem.form = form;
    problem.initial_concentration = physics::injection_bolus(op, Eigen::Vector3d(0.3, 0.5, 0.5), 0.15, dose);
    physics::TransportSolverOptions so;
    if (form == AdvectionForm::advective) so.mass_balance_tolerance = 1e-4;  // it creates drug here
    physics::TransportSolver solver(op, problem, so);
    double max_drift = 0.0, created = 0.0;
    for (double t : {0.25, 0.5, 1.0, 2.0}) {
      const physics::TransportState s = solver.advance_to(t);
      EXPECT_EQ(s.cleared, 0.0);
      EXPECT_LT(s.invariant_error, 1e-10);
      max_drift = std::max(max_drift, std::abs(s.in_fluid - dose) / dose);
      created = s.created;
    }
    const auto st = solver.stats();
    std::printf("closed box %s: max |int c - dose|/dose = %.2e, created/dose = %.2e, steps %ld, newton %ld, "
                "setups %ld, rhs %ld\n",
                form == AdvectionForm::conservative ? "conservative" : "advective", max_drift, created / dose,
                st.bdf.steps, st.bdf.newton_iterations, st.bdf.linear_setups, st.bdf.rhs_evaluations);
    if (form == AdvectionForm::conservative) {
      EXPECT_LT(max_drift, 1e-10);
    } else {
      // with the default tolerance the created drug is a fatal mass-balance error
      problem.form = AdvectionForm::advective;
      physics::TransportSolver strict(op, problem);
      EXPECT_THROW(strict.advance_to(2.0), SolverError);
      EXPECT_GT(std::abs(created), 1e-8);  // the weak divergence of u_h is felt
      EXPECT_LT(std::abs(created), 0.05 * dose);
    }
  }
}

}  // namespace
}  // namespace aqueous
