// Fixed-point Navier-Stokes on the Stokes factorisation
// (physics/navier_stokes_fixed_point.hpp) against the Picard-Oseen LU of
// StokesProblem::solve_navier_stokes, in a closed differentially heated cavity
// with a temperature difference large enough (Re ~ 5) that convection matters;
// and the convection load of an exact NS solution (Poiseuille: (u.grad)u = 0).
#include "aqueous/physics/navier_stokes_fixed_point.hpp"

#include "test_stokes_utils.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace {

using namespace aqueous::physics;
using namespace aqueous::physics::test;
using aqueous::fem::FESpace;
using aqueous::mesh::box_mesh;

}  // namespace

TEST(NavierStokesFixedPoint, ConvectionLoadVanishesForParallelFlowAndMatchesLinearField) {
  const auto mesh = box_mesh({0, 0, 0}, {1, 1, 1}, 2, 2, 2);
  const FESpace V(mesh, 2);
  const int n = V.n_dofs();
  const auto& x = V.dof_coordinates();
  // parallel flow u = (y(1-y), 0, 0): (u.grad) u = u_x d_x u = 0
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * n);
  for (int d = 0; d < n; ++d) u(d) = x[d](1) * (1 - x[d](1));
  EXPECT_NEAR(convection_load(V, u, 1000.0).norm(), 0.0, 1e-13);
  // u = (x, -y, 0): (u.grad) u = (x, y, 0); the load's sum over the x block is rho int x dx = rho / 2
  u.setZero();
  for (int d = 0; d < n; ++d) {
    u(d) = x[d](0);
    u(n + d) = -x[d](1);
  }
  const Eigen::VectorXd load = convection_load(V, u, 2.0);
  EXPECT_NEAR(load.segment(0, n).sum(), 2.0 * 0.5, 1e-12);
  EXPECT_NEAR(load.segment(n, n).sum(), 2.0 * 0.5, 1e-12);
  EXPECT_NEAR(load.segment(2 * n, n).cwiseAbs().sum(), 0.0, 1e-13);
}

TEST(NavierStokesFixedPoint, MatchesPicardOseenInHeatedCavity) {
  // cube cavity, side 2.6 mm, hot wall y = 0, cold wall y = L, gravity -x, no slip everywhere;
  // dT = 20 K gives Re = rho max|u| L / mu ~ 8 with water: convection is visible
  const double L = 2.6e-3, dT = 20.0;
  const FlowParams params = water();
  const auto mesh = box_mesh({0, 0, 0}, {L, L, L}, 4, 4, 4);
  const FESpace V(mesh, 2), Q(mesh, 1), T1(mesh, 1);
  FlowBoundaries b;
  b.no_slip = {kXmin, kXmax, kYmin, kYmax, kZmin, kZmax};
  FlowSolverOptions so;
  so.kind = FlowSolverKind::schur_cg;
  const StokesProblem problem(V, Q, params, b, so);
  FlowForcing f;
  f.gravity_m_s2 = {-9.81, 0, 0};
  f.temperature = {&T1, aqueous::fem::interpolate(T1, [&](const Eigen::Vector3d& x) {
                     return params.reference_temperature_K + dT * (0.5 - x(1) / L);
                   })};
  const FlowSolution stokes = problem.solve(f);
  const auto oseen = problem.solve_navier_stokes(f);
  const auto fixed = solve_navier_stokes_fixed_point(problem, f, &stokes);
  const double u_max = stokes.velocity_m_s.cwiseAbs().maxCoeff();
  const double re = params.density_kg_m3 * u_max * L / params.viscosity_Pa_s;
  const double ns_vs_stokes = (oseen.solution.velocity_m_s - stokes.velocity_m_s).norm() / stokes.velocity_m_s.norm();
  const double fp_vs_oseen =
      (fixed.solution.velocity_m_s - oseen.solution.velocity_m_s).norm() / oseen.solution.velocity_m_s.norm();
  std::printf("[ info ] cavity Re %.1f: |u_NS - u_S|/|u_S| %.3e; fixed point %zu steps, |u_fp - u_Oseen|/|u| %.2e\n", re,
              ns_vs_stokes, fixed.history.size(), fp_vs_oseen);
  EXPECT_GT(ns_vs_stokes, 1e-3);  // the test is not trivial
  EXPECT_NEAR(fp_vs_oseen, 0.0, 1e-7);
  EXPECT_LE(fixed.history.back(), 1e-8);
  // plain fixed point reaches the same solution in at least as many steps
  FixedPointNavierStokesOptions plain;
  plain.anderson_depth = 0;
  const auto p = solve_navier_stokes_fixed_point(problem, f, &stokes, plain);
  EXPECT_NEAR((p.solution.velocity_m_s - oseen.solution.velocity_m_s).norm() / oseen.solution.velocity_m_s.norm(), 0.0,
              1e-7);
  EXPECT_GE(p.history.size(), fixed.history.size());
  std::printf("[ info ] cavity: plain fixed point %zu steps, Anderson(3) %zu\n", p.history.size(), fixed.history.size());
}
