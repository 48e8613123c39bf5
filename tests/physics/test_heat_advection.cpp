// Heat with advection (physics/heat_advection.hpp) and restarted GMRES
// (la/gmres.hpp): GMRES against a dense solve, exactness (u = 0 gives eq. 3,
// u orthogonal to grad T leaves a linear profile), the 1-D advection-diffusion
// layer T = (e^(Pe x) - 1)/(e^Pe - 1) with its P2 L2 order ~3, and the
// Picard coupling with the Stokes flow in a tall differentially heated slot
// (fully developed: u is orthogonal to grad T, so the mid-height conduction
// profile survives; the ends are where advection acts).
#include "aqueous/physics/heat_advection.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/norms.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/la/gmres.hpp"
#include "test_stokes_utils.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace {

using namespace aqueous::physics;
using namespace aqueous::physics::test;
using aqueous::fem::FESpace;
using aqueous::mesh::box_mesh;

/// A uniform velocity on the P2 dofs of V (blocks u_x | u_y | u_z).
Eigen::VectorXd uniform_velocity(const FESpace& V, const Eigen::Vector3d& u) {
  Eigen::VectorXd w(3 * V.n_dofs());
  for (int i = 0; i < 3; ++i) w.segment(i * V.n_dofs(), V.n_dofs()).setConstant(u(i));
  return w;
}

/// k = rho = c_p = 1 (alpha = 1), walls given.
AdvectedHeatParams unit_params(std::vector<HeatWall> walls) {
  AdvectedHeatParams p;
  p.conductivity_W_m_K = 1.0;
  p.density_kg_m3 = 1.0;
  p.heat_capacity_J_kg_K = 1.0;
  p.walls = std::move(walls);
  return p;
}

}  // namespace

TEST(Gmres, MatchesDenseSolveOfNonSymmetricSystem) {
  const int n = 60;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    A(i, i) = 4.0;
    if (i + 1 < n) A(i, i + 1) = -1.0 + 0.8 * d(rng);  // convection-like skew part
    if (i > 0) A(i, i - 1) = -1.0 - 0.8 * d(rng);
  }
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b(i) = d(rng);
  const Eigen::VectorXd exact = A.partialPivLu().solve(b);
  aqueous::la::GmresOptions o;
  o.restart = 8;  // forces restarts
  o.relative_tolerance = 1e-12;
  const Eigen::VectorXd diag_inv = A.diagonal().cwiseInverse();
  const auto r = aqueous::la::gmres([&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return A * x; },
                                    [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return diag_inv.cwiseProduct(x); },
                                    b, {}, o);
  EXPECT_NEAR((r.x - exact).norm() / exact.norm(), 0.0, 1e-10);
  EXPECT_LE(r.relative_residual, 1e-12);
  EXPECT_GT(r.iterations, o.restart);  // it did restart
}

TEST(Gmres, ReportsTheResidualWhenItFails) {
  const int n = 40;
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i + 1 < n; ++i) A(i, i + 1) = 3.0;  // highly non-normal
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  aqueous::la::GmresOptions o;
  o.restart = 2;
  o.max_iterations = 6;
  try {
    aqueous::la::gmres([&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return A * x; }, {}, b, {}, o);
    FAIL() << "expected SolverError";
  } catch (const aqueous::SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("relative residual"), std::string::npos) << e.what();
  }
}

TEST(HeatAdvection, ZeroVelocityGivesConductionAndOrthogonalFlowKeepsLinearProfile) {
  const auto mesh = box_mesh({0, 0, 0}, {1, 1, 1}, 3, 3, 3);
  const FESpace T2(mesh, 2);
  // T = 1 on xmax, 0 on xmin; the other sides natural: conduction is T = x
  const AdvectedHeatProblem heat(T2, unit_params({{{kXmin}, 0.0}, {{kXmax}, 1.0}}));
  const Eigen::VectorXd cond = heat.solve_conduction();
  const auto linear = [](const Eigen::Vector3d& x) { return x(0); };
  EXPECT_NEAR(aqueous::fem::l2_error(T2, cond, linear), 0.0, 1e-12);
  const auto zero = heat.solve(T2, Eigen::VectorXd::Zero(3 * T2.n_dofs()));
  EXPECT_NEAR((zero.temperature_K - cond).norm(), 0.0, 1e-12);
  EXPECT_EQ(zero.max_cell_peclet, 0.0);
  // u along y and z, orthogonal to grad T = e_x: u . grad T = 0, T = x stays exact
  const auto ortho = heat.solve(T2, uniform_velocity(T2, {0.0, 30.0, -20.0}));
  EXPECT_NEAR(aqueous::fem::l2_error(T2, ortho.temperature_K, linear), 0.0, 1e-11);
  EXPECT_NEAR(ortho.overshoot_K, 0.0, 1e-12);
}

TEST(HeatAdvection, OneDimensionalLayerConvergesAtOrderThree) {
  // -T'' + Pe T' = 0, T(0) = 0, T(1) = 1:  T = (e^(Pe x) - 1) / (e^Pe - 1)
  const double Pe = 10.0;
  const auto exact = [&](const Eigen::Vector3d& x) { return std::expm1(Pe * x(0)) / std::expm1(Pe); };
  double err[2];
  const int n_cells[2] = {8, 16};
  for (int k = 0; k < 2; ++k) {
    const auto mesh = box_mesh({0, 0, 0}, {1, 0.25, 0.25}, n_cells[k], n_cells[k] / 4, n_cells[k] / 4);  // cubes
    const FESpace T2(mesh, 2);
    const AdvectedHeatProblem heat(T2, unit_params({{{kXmin}, 0.0}, {{kXmax}, 1.0}}));
    const auto s = heat.solve(T2, uniform_velocity(T2, {Pe, 0.0, 0.0}));
    err[k] = aqueous::fem::l2_error(T2, s.temperature_K, exact);
    EXPECT_LE(s.relative_residual, 1e-10);
    EXPECT_NEAR(s.max_cell_peclet, Pe * std::sqrt(3.0) / n_cells[k] / 2.0, 1e-9);  // longest edge: the cube diagonal
    std::printf("[ info ] layer Pe = %g, nx = %d: L2 error %.3e, max cell Pe %.2f, %d GMRES iterations\n", Pe,
                n_cells[k], err[k], s.max_cell_peclet, s.gmres_iterations);
  }
  const double order = std::log2(err[0] / err[1]);
  EXPECT_NEAR(order, 3.0, 0.2);
  EXPECT_NEAR(err[1], 0.0, 2e-4);
}

TEST(HeatAdvection, PicardCouplingInTallSlotKeepsTheDevelopedProfile) {
  // The slot of StokesPhysics.NaturalConvectionInTallSlot: x up (gravity -g e_x),
  // hot wall y = -h/2, cold wall y = +h/2, closed no-slip ends, z faces carry the
  // exact 2-D profile. Heat: Dirichlet on the two walls, insulated elsewhere, so
  // conduction gives the linear profile. Water: Pe = u_max h / alpha ~ 13.
  const double h = 2.6e-3, H = 6 * h, d = 0.5 * h, dT = 3.0, g = 9.81;
  const FlowParams params = water();
  const double nu = params.viscosity_Pa_s / params.density_kg_m3;
  const double scale = g * params.expansion_1_K * dT * h * h / (48 * nu);
  const double u_max = g * params.expansion_1_K * dT * h * h / (72 * std::sqrt(3.0) * nu);
  auto exact = [&](double y) {
    const double xi = 2 * y / h;
    return scale * (xi * xi * xi - xi);
  };
  const auto mesh = box_mesh({0, -h / 2, 0}, {H, h / 2, d}, 12, 6, 1);
  const FESpace V(mesh, 2), Q(mesh, 1);
  FlowBoundaries b;
  b.no_slip = {kXmin, kXmax, kYmin, kYmax};
  b.prescribed = {kZmin, kZmax};
  const StokesProblem flow(V, Q, params, b);
  AdvectedHeatParams hp;
  hp.conductivity_W_m_K = 0.58;
  hp.density_kg_m3 = params.density_kg_m3;
  hp.heat_capacity_J_kg_K = 4178.0;
  hp.walls = {{{kYmin}, params.reference_temperature_K + dT / 2}, {{kYmax}, params.reference_temperature_K - dT / 2}};
  const AdvectedHeatProblem heat(V, hp);
  FlowForcing f;
  f.gravity_m_s2 = {-g, 0, 0};
  f.prescribed_velocity_m_s = [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(exact(x(1)), 0, 0); };

  const auto coupled = solve_flow_with_heat_advection(flow, heat, f);
  ASSERT_FALSE(coupled.history.empty());
  EXPECT_LE(coupled.history.back(), 1e-6);
  EXPECT_LE(static_cast<int>(coupled.history.size()), 15);
  const double Pe = u_max * h / hp.diffusivity_m2_s();
  std::printf("[ info ] slot with heat advection: Pe %.1f, max cell Pe %.2f, %zu Picard iterations, "
              "changes %.2e .. %.2e, %d GMRES iterations in all, overshoot %.2e K\n",
              Pe, coupled.heat.max_cell_peclet, coupled.history.size(), coupled.history.front(),
              coupled.history.back(), coupled.gmres_iterations_total, coupled.heat.overshoot_K);

  // advection acts (the temperature moves at the ends) ...
  const Eigen::VectorXd cond = heat.solve_conduction();
  const double dT_max = (coupled.heat.temperature_K - cond).cwiseAbs().maxCoeff();
  EXPECT_GT(dT_max, 0.01 * dT);
  EXPECT_NEAR(coupled.heat.overshoot_K, 0.0, 0.01 * dT);
  // ... but at mid-height u is orthogonal to grad T: the cubic profile remains
  const aqueous::fem::PointLocator locator(mesh);
  const Eigen::VectorXd ux = velocity_component(V, coupled.flow.velocity_m_s, 0);
  double err = 0.0;
  for (int k = 0; k <= 40; ++k) {
    const double y = -h / 2 + h * k / 40.0;
    const auto v = aqueous::fem::evaluate_at(locator, V, ux, {H / 2, y, d / 2});
    ASSERT_TRUE(v.has_value());
    err = std::max(err, std::abs(*v - exact(y)));
  }
  EXPECT_NEAR(err / u_max, 0.0, 0.02);

  // plain Picard (no Anderson mixing) reaches the same fixed point, in more iterations
  CoupledHeatFlowOptions plain;
  plain.anderson_depth = 0;
  const auto picard = solve_flow_with_heat_advection(flow, heat, f, nullptr, plain);
  EXPECT_NEAR((picard.flow.velocity_m_s - coupled.flow.velocity_m_s).norm() / coupled.flow.velocity_m_s.norm(), 0.0,
              1e-5);
  EXPECT_GE(picard.history.size(), coupled.history.size());
  std::printf("[ info ] slot: plain Picard %zu iterations, Anderson(3) %zu\n", picard.history.size(),
              coupled.history.size());

  // a vanishing heat capacity switches the coupling off: Stokes(eq. 3) to round-off
  hp.heat_capacity_J_kg_K = 1e-12;
  const AdvectedHeatProblem no_advection(V, hp);
  const auto off = solve_flow_with_heat_advection(flow, no_advection, f);
  f.temperature = {&V, cond};
  const FlowSolution stokes = flow.solve(f);
  EXPECT_NEAR((off.flow.velocity_m_s - stokes.velocity_m_s).norm() / stokes.velocity_m_s.norm(), 0.0, 1e-9);
  EXPECT_EQ(off.history.size(), 1u);
}

TEST(HeatAdvection, RejectsBadInput) {
  const auto mesh = box_mesh({0, 0, 0}, {1, 1, 1}, 1, 1, 1);
  const FESpace T2(mesh, 2);
  auto p = unit_params({{{kXmin}, 0.0}});
  p.heat_capacity_J_kg_K = 0.0;
  try {
    AdvectedHeatProblem bad(T2, p);
    FAIL() << "expected InputError";
  } catch (const aqueous::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("heat_capacity"), std::string::npos) << e.what();
  }
  const AdvectedHeatProblem ok(T2, unit_params({{{kXmin}, 0.0}}));
  EXPECT_THROW(ok.solve(T2, Eigen::VectorXd::Zero(5)), aqueous::InputError);
}
