// Affine flow basis (physics/flow_basis.hpp): the combination of the four basis
// fields equals a direct Stokes solve with the combined forcing, and the
// Navier-Stokes difference to it is small at low Reynolds number.
#include "aqueous/common/error.hpp"
#include "aqueous/physics/flow_basis.hpp"
#include "test_stokes_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace aqueous::physics;
using namespace aqueous::physics::test;
using aqueous::fem::FESpace;

constexpr double kQ0 = 2.5e-9 / 60.0;  // 2.5 uL/min

struct DuctCase {
  aqueous::mesh::Mesh mesh;
  DuctCase() : mesh(aqueous::mesh::box_mesh({0, 0, 0}, {3e-3, 1e-3, 1e-3}, 6, 3, 3)) {
    add_region(mesh, 2, "porous", [](const Eigen::Vector3d& x) { return x(0) > 2.2e-3 && x(1) > 0.5e-3; });
  }
  FlowBoundaries boundaries() const { return duct_boundaries(); }
  FlowParams params() const {
    FlowParams p = water();
    p.permeability_m2 = {{2, 1e-9}};
    return p;
  }
};

/// A non-trivial temperature field around T_ref (3 K scale).
Eigen::VectorXd temperature(const FESpace& T, double t_ref, double scale) {
  return aqueous::fem::interpolate(T, [&](const Eigen::Vector3d& x) {
    const double s = std::sin(2.1e3 * x(0)) * std::cos(1.3e3 * x(2)) + 2e3 * x(1) - 1.0;
    return t_ref + scale * 1.5 * s;
  });
}

}  // namespace

TEST(FlowBasis, CombinationEqualsDirectSolve) {
  const DuctCase setup;
  const FESpace V(setup.mesh, 2), Q(setup.mesh, 1), T2(setup.mesh, 2);
  const FlowParams params = setup.params();
  const StokesProblem problem(V, Q, params, setup.boundaries());
  const TemperatureField T{&T2, temperature(T2, params.reference_temperature_K, 1.0)};
  const FlowBasis basis = compute_flow_basis(problem, kQ0, T, 9.81);

  // Any posture, inflow and buoyancy scale: here Q = 1.7 Q0, an oblique g, s = 1.3, p_out = 3600 Pa.
  const double Qc = 1.7 * kQ0, s = 1.3, p_out = 3600.0;
  const Eigen::Vector3d g = 9.81 * Eigen::Vector3d(-0.6, 0.3, -std::sqrt(1 - 0.36 - 0.09));
  const FlowSolution combined = basis.combine(Qc, g, s, p_out);
  FlowForcing f;  // the same forcing in one solve: beta dT scaled through T - T_ref
  f.inflow_m3_s = Qc;
  f.gravity_m_s2 = g;
  f.outlet_pressure_Pa = p_out;
  f.temperature = {&T2, temperature(T2, params.reference_temperature_K, s)};
  const FlowSolution direct = problem.solve(f);
  const double du = relative_difference(combined.velocity_m_s, direct.velocity_m_s);
  const double dp = relative_difference(combined.pressure_Pa, direct.pressure_Pa);
  std::printf("[ info ] superposition: velocity %.2e, pressure %.2e relative\n", du, dp);
  EXPECT_NEAR(du, 0.0, 1e-10);
  EXPECT_NEAR(dp, 0.0, 1e-10);
  // both parts matter in this case
  EXPECT_GT(basis.inflow.velocity_m_s.norm(), 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_GT(basis.buoyancy[i].velocity_m_s.norm(), 0.0);
  // the inflow basis carries Q0, the buoyancy fields carry nothing through the inlet
  EXPECT_NEAR(-face_flux(V, basis.inflow.velocity_m_s, problem.adjacency(), kXmin) / kQ0, 1.0, 1e-12);
  EXPECT_NEAR(face_flux(V, basis.buoyancy[0].velocity_m_s, problem.adjacency(), kXmin) / kQ0, 0.0, 1e-14);
}

TEST(FlowBasis, NavierStokesCloseToSuperposedStokes) {
  const DuctCase setup;
  const FESpace V(setup.mesh, 2), Q(setup.mesh, 1), T2(setup.mesh, 2);
  const FlowParams params = setup.params();
  const StokesProblem problem(V, Q, params, setup.boundaries());
  FlowForcing f;
  f.inflow_m3_s = 20 * kQ0;
  f.gravity_m_s2 = {-9.81, 0, 0};
  f.temperature = {&T2, temperature(T2, params.reference_temperature_K, 1.0)};
  const FlowSolution stokes = problem.solve(f);
  const NavierStokesSolution ns = problem.solve_navier_stokes(f);
  const double diff = relative_difference(ns.solution.velocity_m_s, stokes.velocity_m_s);
  const double u_max = stokes.velocity_m_s.cwiseAbs().maxCoeff();
  const double re = params.density_kg_m3 * u_max * 1e-3 / params.viscosity_Pa_s;
  std::printf("[ info ] Navier-Stokes: Re = %.3g, %zu Picard iterations, |u_NS - u_S| / |u_S| = %.3e\n", re,
              ns.history.size(), diff);
  ASSERT_GE(ns.history.size(), 2u);
  for (std::size_t k = 1; k < ns.history.size(); ++k) EXPECT_LT(ns.history[k], ns.history[k - 1]);
  EXPECT_GT(diff, 0.0);
  EXPECT_LT(diff, re);  // the convective correction is O(Re)
  EXPECT_NEAR(-face_flux(V, ns.solution.velocity_m_s, problem.adjacency(), kXmin) / f.inflow_m3_s, 1.0, 1e-12);
}

TEST(FlowBasis, RejectsKeptHydrostaticPart) {
  const DuctCase setup;
  const FESpace V(setup.mesh, 2), Q(setup.mesh, 1), T2(setup.mesh, 2);
  FlowParams params = setup.params();
  params.hydrostatic_in_pressure = false;
  const StokesProblem problem(V, Q, params, setup.boundaries());
  const TemperatureField T{&T2, temperature(T2, params.reference_temperature_K, 1.0)};
  EXPECT_THROW((void)compute_flow_basis(problem, kQ0, T), aqueous::InputError);
}

TEST(FlowBasis, LockstepSchurCgEqualsSingleSolves) {
  // solve_many (the four basis forcings plus a zero one, in lockstep) against one
  // solve() per forcing, for both velocity factorisations: the scalar block x3
  // (no grad-div) and the coupled A (grad-div in the porous cells only).
  const DuctCase setup;
  const FESpace V(setup.mesh, 2), Q(setup.mesh, 1), T2(setup.mesh, 2);
  for (const double c_porous : {0.0, 10.0}) {
    FlowParams params = setup.params();
    params.grad_div_porous = c_porous;
    FlowSolverOptions schur;
    schur.kind = FlowSolverKind::schur_cg;
    schur.block_cg = false;
    const StokesProblem problem(V, Q, params, setup.boundaries(), schur);
    std::vector<FlowForcing> forcings(5);  // inflow, buoyancy x, y, z, nothing
    forcings[0].inflow_m3_s = kQ0;
    forcings[0].outlet_pressure_Pa = 3600.0;
    for (int i = 0; i < 3; ++i) {
      forcings[1 + i].gravity_m_s2 = 9.81 * Eigen::Vector3d::Unit(i);
      forcings[1 + i].temperature = {&T2, temperature(T2, params.reference_temperature_K, 1.0)};
    }
    const std::vector<FlowSolution> many = problem.solve_many(forcings);
    ASSERT_EQ(many.size(), forcings.size());
    // both stop at a preconditioned residual reduction of 1e-10; their rounding differs
    // (blocked products), so the solutions agree to ~1e-10 times the conditioning: 1e-9
    // (1.4e-10 measured on an AMD EPYC with OpenBLAS)
    for (int j = 0; j < 4; ++j) {
      const FlowSolution one = problem.solve(forcings[j]);
      EXPECT_NEAR(relative_difference(many[j].velocity_m_s, one.velocity_m_s), 0.0, 1e-9)
          << "c_porous " << c_porous << ", forcing " << j;
      EXPECT_NEAR(relative_difference(many[j].pressure_Pa, one.pressure_Pa), 0.0, 1e-9)
          << "c_porous " << c_porous << ", forcing " << j;
      EXPECT_NEAR(many[j].report.iterations, one.report.iterations, 1) << "c_porous " << c_porous << ", forcing " << j;
      EXPECT_GT(many[j].report.iterations, 0);
      EXPECT_LT(many[j].report.schur_relative_residual, 1e-10);
    }
    EXPECT_EQ(many[4].report.iterations, 0);  // zero forcing: no CG, zero field, the others unaffected
    EXPECT_EQ(many[4].velocity_m_s.norm(), 0.0);
    std::printf("[ info ] lockstep, porous grad-div c = %g: iterations %d %d %d %d (%s)\n", c_porous,
                many[0].report.iterations, many[1].report.iterations, many[2].report.iterations,
                many[3].report.iterations, many[0].report.method.c_str());
  }
}

TEST(FlowBasis, BlockSchurCgAgreesWithTightSingleSolves) {
  // Block CG (shared Krylov space) at the default tolerance against single solves at
  // 1e-13: equal to the CG tolerance, in fewer iterations than the slowest single CG.
  const DuctCase setup;
  const FESpace V(setup.mesh, 2), Q(setup.mesh, 1), T2(setup.mesh, 2);
  FlowParams params = setup.params();
  params.grad_div_porous = 10.0;
  FlowSolverOptions block, tight;
  block.kind = tight.kind = FlowSolverKind::schur_cg;
  tight.relative_tolerance = 1e-13;
  ASSERT_TRUE(block.block_cg);  // the default
  const StokesProblem pb(V, Q, params, setup.boundaries(), block);
  const StokesProblem pt(V, Q, params, setup.boundaries(), tight);
  std::vector<FlowForcing> forcings(5);  // inflow, buoyancy x, y, z, nothing
  forcings[0].inflow_m3_s = kQ0;
  for (int i = 0; i < 3; ++i) {
    forcings[1 + i].gravity_m_s2 = 9.81 * Eigen::Vector3d::Unit(i);
    forcings[1 + i].temperature = {&T2, temperature(T2, params.reference_temperature_K, 1.0)};
  }
  const std::vector<FlowSolution> many = pb.solve_many(forcings);
  int slowest_single = 0;
  for (int j = 0; j < 4; ++j) {
    const FlowSolution ref = pt.solve(forcings[j]);
    slowest_single = std::max(slowest_single, pb.solve(forcings[j]).report.iterations);
    const double du = relative_difference(many[j].velocity_m_s, ref.velocity_m_s);
    std::printf("[ info ] block CG forcing %d: %d iterations, |u - u_tight| / |u_tight| = %.2e\n", j,
                many[j].report.iterations, du);
    EXPECT_NEAR(du, 0.0, 1e-9) << "forcing " << j;
    EXPECT_NEAR(relative_difference(many[j].pressure_Pa, ref.pressure_Pa), 0.0, 1e-9) << "forcing " << j;
    EXPECT_LT(many[j].report.schur_relative_residual, 1e-10);
    EXPECT_NE(many[j].report.method.find("block CG"), std::string::npos) << many[j].report.method;
  }
  EXPECT_LT(many[0].report.iterations, slowest_single);
  EXPECT_EQ(many[4].velocity_m_s.norm(), 0.0);
}
