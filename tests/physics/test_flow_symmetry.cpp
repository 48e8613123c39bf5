// Axisymmetry measure (physics/flow_symmetry.hpp) on synthetic P2 fields, and
// the region-wise grad-div of physics/stokes.hpp (FlowParams::grad_div_region_Pa_s)
// that fixes the pupil flux of the eye (docs/validation.md).
#include "aqueous/common/error.hpp"
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/mesh/box_mesh.hpp"
#include "aqueous/physics/flow_symmetry.hpp"
#include "test_stokes_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

namespace {

using namespace aqueous::physics;
using namespace aqueous::physics::test;
using aqueous::fem::FESpace;

/// Block vector u_x | u_y | u_z of the P2 interpolant of f.
Eigen::VectorXd interpolate_vector(const FESpace& V, const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& f) {
  const int n = V.n_dofs();
  Eigen::VectorXd u(3 * n);
  for (int k = 0; k < 3; ++k)
    u.segment(k * n, n) = aqueous::fem::interpolate(V, [&](const Eigen::Vector3d& x) { return f(x)(k); });
  return u;
}

struct UnitBox {
  aqueous::mesh::Mesh mesh = aqueous::mesh::box_mesh({-1, -1, -1}, {1, 1, 1}, 6, 6, 4);
  FESpace V{mesh, 2};
  aqueous::fem::PointLocator locator{mesh};
};

}  // namespace

TEST(FlowSymmetry, AxisymmetricFieldHasZeroDeviation) {
  // u_r = r z, u_theta = r (swirl), u_z = r^2: quadratic in x, so P2 is exact.
  const UnitBox box;
  const Eigen::VectorXd u = interpolate_vector(box.V, [](const Eigen::Vector3d& x) {
    return Eigen::Vector3d(x(0) * x(2) - x(1), x(1) * x(2) + x(0), x(0) * x(0) + x(1) * x(1));
  });
  const AxisymmetryMeasure m = measure_axisymmetry(box.locator, box.V, u);
  std::printf("[ info ] axisymmetric field: %d rings, delta %.2e, max ring %.2e\n", m.n_rings, m.rel_deviation,
              m.max_ring_speed_deviation);
  EXPECT_GT(m.n_rings, 100);
  EXPECT_EQ(m.n_angles, 36);
  EXPECT_NEAR(m.rel_deviation, 0.0, 1e-12);
  EXPECT_NEAR(m.speed_rel_deviation, 0.0, 1e-12);
  EXPECT_NEAR(m.max_ring_speed_deviation, 0.0, 1e-12);
}

TEST(FlowSymmetry, LinearXDependenceGivesAnalyticDeviation) {
  // u = e_z (1 + a x): on a ring of radius r, U - U_mean = a r cos(theta) e_z.
  const UnitBox box;
  const double a = 0.4;
  const Eigen::VectorXd u =
      interpolate_vector(box.V, [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(0, 0, 1 + a * x(0)); });

  // One ring: delta = (a r / sqrt 2) / sqrt(1 + a^2 r^2 / 2), std/mean of |u| = a r / sqrt 2.
  const double r = 0.5;
  const AxisymmetryMeasure one = measure_axisymmetry(box.locator, box.V, u, {{r, 0.1}});
  ASSERT_EQ(one.n_rings, 1);
  const double ar = a * r;
  EXPECT_NEAR(one.rel_deviation, ar / std::sqrt(2.0) / std::sqrt(1 + ar * ar / 2), 1e-12);
  EXPECT_NEAR(one.speed_rel_deviation, one.rel_deviation, 1e-12);
  EXPECT_NEAR(one.max_ring_speed_deviation, ar / std::sqrt(2.0), 1e-12);

  // The default ring grid: r_i = (i + 1/2) sqrt(2) / 24 (box corner radius sqrt 2);
  // the rings with r_i < 1 fit in the box at every angle (17 radii x 16 heights).
  AxisymmetryOptions opts;
  const AxisymmetryMeasure grid = measure_axisymmetry(box.locator, box.V, u, opts);
  double num = 0.0, den = 0.0, r_last = 0.0;
  int n_radii = 0;
  for (int i = 0; i < opts.n_r; ++i) {
    const double ri = (i + 0.5) * std::sqrt(2.0) / opts.n_r;
    if (ri >= 1.0) continue;
    ++n_radii;
    r_last = ri;
    num += ri * a * a * ri * ri / 2;
    den += ri * (1 + a * a * ri * ri / 2);
  }
  EXPECT_EQ(grid.n_rings, n_radii * opts.n_z);
  EXPECT_NEAR(grid.rel_deviation, std::sqrt(num / den), 1e-12);
  EXPECT_NEAR(grid.max_ring_speed_deviation, a * r_last / std::sqrt(2.0), 1e-12);
}

TEST(FlowSymmetry, RingsOutsideTheRegionsAreSkipped) {
  UnitBox box;
  add_region(box.mesh, 2, "half", [](const Eigen::Vector3d& x) { return x(0) > 0; });
  const Eigen::VectorXd u = Eigen::VectorXd::Ones(3 * box.V.n_dofs());
  AxisymmetryOptions opts;
  opts.region_tags = {1};  // the x < 0 half: no ring round the axis fits
  EXPECT_THROW((void)measure_axisymmetry(box.locator, box.V, u, opts), aqueous::InputError);
  opts.region_tags = {};
  opts.n_angles = 2;
  EXPECT_THROW((void)measure_axisymmetry(box.locator, box.V, u, opts), aqueous::InputError);
  opts.n_angles = 8;
  EXPECT_THROW((void)measure_axisymmetry(box.locator, box.V, u, {{0.0, 0.0}}, opts), aqueous::InputError);
  EXPECT_THROW((void)measure_axisymmetry(box.locator, box.V, Eigen::VectorXd::Ones(5), opts), aqueous::InputError);
}

TEST(FlowSymmetry, RegionGradDivFixesTheInterfaceFluxOfThatRegion) {
  // Duct with a uniform (plug) inflow next to no-slip walls: the entrance
  // region x < a (region 2, like the eye's posterior chamber) carries a
  // divergence error, so the flux through x = a (tag 7) is Q + int_2 div u_h.
  // grad-div only in region 2 removes it.
  const double a = 1e-3, Qin = 2.5e-9 / 60;
  auto mesh = aqueous::mesh::box_mesh({0, 0, 0}, {3e-3, 1e-3, 1e-3}, 6, 3, 3);
  add_region(mesh, 2, "entrance", [&](const Eigen::Vector3d& x) { return x(0) < a; });
  add_plane_interface(mesh, 7, "section", 0, a);
  const FESpace V(mesh, 2), Q(mesh, 1);
  const FlowBoundaries bc = duct_boundaries();
  double error[2] = {0, 0}, div_rest[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    FlowParams params = water();
    if (k == 1) params.grad_div_region_Pa_s = {{2, 1000 * params.viscosity_Pa_s}};
    const StokesProblem problem(V, Q, params, bc);
    FlowForcing f;
    f.inflow_m3_s = Qin;
    const FlowSolution s = problem.solve(f);
    const double through = face_flux(V, s.velocity_m_s, problem.adjacency(), 7, 2);
    EXPECT_NEAR((through - Qin - net_outflow(V, s.velocity_m_s, {2})) / Qin, 0.0, 1e-12);
    error[k] = std::abs(through / Qin - 1);
    div_rest[k] = divergence_l2_norm(V, s.velocity_m_s, {1});
    std::printf("[ info ] entrance grad-div %s: section flux %.5f Q, |div u|_L2 elsewhere %.3e\n",
                k ? "1000 mu" : "off", through / Qin, div_rest[k]);
  }
  EXPECT_GT(error[0], 1e-3);
  EXPECT_LT(error[1], 0.2 * error[0]);
}

TEST(FlowSymmetry, RejectsNegativeRegionGradDiv) {
  const auto mesh = aqueous::mesh::box_mesh({0, 0, 0}, {1e-3, 1e-3, 1e-3}, 2, 2, 2);
  const FESpace V(mesh, 2), Q(mesh, 1);
  const FlowBoundaries bc = duct_boundaries();
  FlowParams params = water();
  params.grad_div_region_Pa_s = {{1, -1.0}};
  EXPECT_THROW(StokesProblem(V, Q, params, bc), aqueous::InputError);
}
