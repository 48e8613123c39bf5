// Steady heat, eq. (3), on the `tiny` anterior-segment mesh: constants are
// reproduced exactly, the solution obeys the maximum principle, and it is
// affine in the two wall temperatures (paper + physiological = Tc + Tw).
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/mesh/anterior_segment.hpp"
#include "aqueous/physics/heat.hpp"

#include <gtest/gtest.h>

namespace {

using aqueous::physics::solve_heat;

const aqueous::mesh::Mesh& tiny_mesh() {
  static const aqueous::mesh::Mesh mesh =
      aqueous::mesh::build_anterior_segment(aqueous::mesh::AnteriorSegmentParams{}, aqueous::mesh::mesh_preset("tiny"));
  return mesh;
}

aqueous::scenario::ThermalParams thermal(double cornea_K, double wall_K) {
  aqueous::scenario::ThermalParams t;
  t.cornea_temperature_K = cornea_K;
  t.wall_temperature_K = wall_K;
  t.reference_temperature_K = wall_K;
  t.conductivity_W_m_K = 0.578;
  return t;
}

}  // namespace

TEST(Heat, UniformWallsGiveUniformTemperature) {
  const aqueous::fem::FESpace space(tiny_mesh(), 2);
  const auto s = solve_heat(space, thermal(309.0, 309.0));
  EXPECT_NEAR(s.min_temperature_K, 309.0, 1e-9);
  EXPECT_NEAR(s.max_temperature_K, 309.0, 1e-9);
  EXPECT_NEAR(s.ac_mean_temperature_K, 309.0, 1e-9);
}

TEST(Heat, MaximumPrinciple) {
  const double Tc = 310.15, Tw = 307.15;  // the paper's 37 / 34 C
  for (int degree : {1, 2}) {
    const aqueous::fem::FESpace space(tiny_mesh(), degree);
    const auto s = solve_heat(space, thermal(Tc, Tw));
    // P1 on a non-acute mesh and P2 satisfy the discrete maximum principle only
    // approximately: allow 1e-3 (P1) and 2e-2 (P2) of the wall difference.
    const double tol = (degree == 1 ? 1e-3 : 2e-2) * (Tc - Tw);
    EXPECT_GE(s.min_temperature_K, Tw - tol) << "P" << degree;
    EXPECT_LE(s.max_temperature_K, Tc + tol) << "P" << degree;
    EXPECT_GT(s.ac_mean_temperature_K, Tw) << "P" << degree;
    EXPECT_LT(s.ac_mean_temperature_K, Tc) << "P" << degree;
    RecordProperty("P" + std::to_string(degree) + "_overshoot_K",
                   std::to_string(std::max(Tw - s.min_temperature_K, s.max_temperature_K - Tc)));
  }
}

TEST(Heat, AffineInWallTemperatures) {
  const double Tc = 310.15, Tw = 307.15;
  const aqueous::fem::FESpace space(tiny_mesh(), 2);
  const auto paper = solve_heat(space, thermal(Tc, Tw));
  const auto physiological = solve_heat(space, thermal(Tw, Tc));
  const Eigen::VectorXd sum = paper.temperature_K + physiological.temperature_K;
  EXPECT_NEAR(sum.minCoeff(), Tc + Tw, 1e-8);
  EXPECT_NEAR(sum.maxCoeff(), Tc + Tw, 1e-8);
  EXPECT_NEAR(paper.ac_mean_temperature_K + physiological.ac_mean_temperature_K, Tc + Tw, 1e-8);
}
