// Affine flow basis (physics/flow_basis.hpp): the combination of the four basis
// fields equals a direct Stokes solve with the combined forcing, and the
// Navier-Stokes difference to it is small at low Reynolds number.
#include "common/error.hpp"
#include "physics/flow_basis.hpp"
#include "test_stokes_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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
  FlowBoundaries boundaries() const {
    FlowBoundaries b;
    b.no_slip = {kYmin, kYmax, kZmin, kZmax};
    b.inflow = {kXmin};
    b.outlet = {kXmax};
    return b;
  }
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
