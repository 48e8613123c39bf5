// Mesh-size presets and the analytic size function.
#include "aqueous/mesh/mesh_sizing.hpp"

#include "aqueous/common/error.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace aqueous::mesh {
namespace {

TEST(MeshSizing, PresetsRefineMonotonically) {
  const auto names = mesh_preset_names();
  ASSERT_EQ(names.size(), 5u);
  EXPECT_EQ(names.front(), "tiny");
  EXPECT_EQ(names.back(), "finer");
  for (std::size_t i = 1; i < names.size(); ++i) {
    const auto coarser = mesh_preset(names[i - 1]), finer = mesh_preset(names[i]);
    EXPECT_EQ(finer.name, names[i]);
    EXPECT_LT(finer.h_bulk_m, coarser.h_bulk_m) << names[i];
    EXPECT_LT(finer.h_min_m, coarser.h_min_m) << names[i];
    EXPECT_GT(finer.n_across_gap, coarser.n_across_gap) << names[i];
  }
}

TEST(MeshSizing, UnknownPresetListsValidNames) {
  try {
    mesh_preset("medium");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'medium'"), std::string::npos) << m;
    EXPECT_NE(m.find("tiny, coarse, normal, fine, finer"), std::string::npos) << m;
  }
}

TEST(MeshSizing, BulkSizeFarFromFeatures) {
  const auto g = derive_geometry({});
  const auto s = mesh_preset("coarse");
  // Mid-chamber on the axis: 1.3 mm from cornea and lens, far from pupil and TM.
  const double h = mesh_size_m(g, s, {0.0, 0.0, 1.2e-3});
  EXPECT_NEAR(h, s.h_bulk_m, 1e-12);
}

TEST(MeshSizing, WallSizeOnTheCornea) {
  const auto g = derive_geometry({});
  const auto s = mesh_preset("coarse");
  EXPECT_NEAR(mesh_size_m(g, s, {0.0, 0.0, g.cornea_z(0.0)}), s.h_wall_m, 1e-12);
  // Grows by `growth` per unit distance below the apex (until other terms apply).
  const double d = 0.2e-3;
  EXPECT_NEAR(mesh_size_m(g, s, {0.0, 0.0, g.cornea_z(0.0) - d}), s.h_wall_m + s.growth * d, 1e-12);
}

TEST(MeshSizing, PosteriorChamberResolvesTheGap) {
  const auto g = derive_geometry({});
  const auto s = mesh_preset("normal");
  const double r = 3.5e-3, z = 0.5 * (g.lens_z(r) - 0.4e-3);  // middle of the PC gap
  const double expected = std::max(s.h_min_m, g.pc_gap(r) / s.n_across_gap);
  EXPECT_NEAR(mesh_size_m(g, s, {0.0, r, z}), expected, 1e-12);
  // Axisymmetric.
  EXPECT_NEAR(mesh_size_m(g, s, {-r / std::sqrt(2.0), r / std::sqrt(2.0), z}), expected, 1e-12);
}

TEST(MeshSizing, TrabecularMeshworkAndImplant) {
  AnteriorSegmentParams p;
  p.with_implant = true;
  const auto g = derive_geometry(p);
  const auto s = mesh_preset("coarse");
  const double r_mid = 0.5 * (g.tm_inner_radius_m + g.iris_root_radius_m);
  EXPECT_NEAR(mesh_size_m(g, s, {r_mid, 0.0, 0.05e-3}), s.h_tm_m, 1e-12);  // inside the TM (far from the rod)
  EXPECT_NEAR(mesh_size_m(g, s, g.implant_centre_m), s.h_implant_m, 1e-12);
}

TEST(MeshSizing, OptionalAngleBandForAnImmersedImplant) {
  AnteriorSegmentParams with;
  with.with_implant = true;
  const auto gi = derive_geometry(with);
  const auto g = derive_geometry({});  // no implant: the band still uses the rod's size
  auto s = mesh_preset("coarse");
  const Eigen::Vector3d in_band(0.0, gi.implant_axis_radius_m, gi.implant_centre_m.z());  // where a rod at 90 deg sits
  const double off = mesh_size_m(g, s, in_band);
  s.h_angle_band_m = 0.04e-3;
  EXPECT_NEAR(mesh_size_m(g, s, in_band), 0.04e-3, 1e-12);
  EXPECT_GT(off, 0.04e-3);
  // 0.5 mm above the band: grown by growth * distance.
  const Eigen::Vector3d above = in_band + Eigen::Vector3d(0, 0, 0.5e-3);
  const double band_top = 2 * with.implant_clearance_m + with.implant_diameter_m;
  EXPECT_LE(mesh_size_m(g, s, above), 0.04e-3 + s.growth * (above.z() - band_top) + 1e-12);
}

}  // namespace
}  // namespace aqueous::mesh
