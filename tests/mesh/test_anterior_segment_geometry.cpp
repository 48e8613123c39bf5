// Analytic geometry of the anterior segment against independent computations:
// the profile is re-derived here from Table 1 and integrated numerically.
#include "aqueous/mesh/anterior_segment_geometry.hpp"

#include "aqueous/common/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>

namespace aqueous::mesh {
namespace {

constexpr double pi = std::numbers::pi;

/// Composite Gauss-Legendre (5 points) of f over [a, b] with n panels.
double integrate(const std::function<double(double)>& f, double a, double b, int n = 4000) {
  static const double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640, 0.9061798459386640};
  static const double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891,
                              0.2369268850561891};
  double sum = 0.0;
  const double h = (b - a) / n;
  for (int i = 0; i < n; ++i) {
    const double m = a + (i + 0.5) * h;
    for (int k = 0; k < 5; ++k) sum += w[k] * f(m + 0.5 * h * x[k]);
  }
  return sum * 0.5 * h;
}

/// The Table 1 profile written out independently of the library.
struct Profile {
  AnteriorSegmentParams p;
  double zc = p.chamber_height_m - p.cornea_radius_m;
  double r0 = std::sqrt(p.cornea_radius_m * p.cornea_radius_m - zc * zc);
  double a = r0 - p.tm_width_m;
  double cornea(double r) const { return zc + std::sqrt(p.cornea_radius_m * p.cornea_radius_m - r * r); }
  // Lens sag below its apex, shifted so that it passes through (r_p, -t - channel).
  double lens(double r) const {
    const double R = p.lens_radius_m, rp = p.pupil_radius_m;
    const double sag = [R](double s) { return R - std::sqrt(R * R - s * s); }(r);
    const double sag_p = R - std::sqrt(R * R - rp * rp);
    return -p.iris_thickness_m - p.iris_lens_channel_m + sag_p - sag;
  }
};

TEST(AnteriorSegmentGeometry, IrisRootRadiusFromCorneaAndHeight) {
  const auto g = derive_geometry({});
  EXPECT_NEAR(g.iris_root_radius_m, std::sqrt(6.8 * 6.8 - 4.17 * 4.17) * 1e-3, 1e-15);
  EXPECT_NEAR(g.iris_root_radius_m, 5.3713e-3, 1e-7);  // ~5.37 mm
  EXPECT_NEAR(g.cornea_z(g.iris_root_radius_m), 0.0, 1e-15);
  EXPECT_NEAR(g.cornea_z(0.0), 2.63e-3, 1e-15);
}

TEST(AnteriorSegmentGeometry, LensMeetsChannelAtPupil) {
  const auto g = derive_geometry({});
  EXPECT_NEAR(g.lens_z(1.75e-3), -0.40e-3 - 0.093e-3, 1e-15);
  EXPECT_NEAR(g.pc_gap(1.75e-3), 0.093e-3, 1e-15);
  EXPECT_NEAR(g.lens_z(0.0), g.lens_apex_z_m, 1e-15);
  EXPECT_GT(g.lens_apex_z_m, -0.40e-3);  // the lens pokes into the pupil
}

TEST(AnteriorSegmentGeometry, CiliaryRadiusGivesInletArea) {
  const AnteriorSegmentParams p;
  const auto g = derive_geometry(p);
  const Profile pr;
  const double R = g.ciliary_radius_m;
  const double area = 2 * pi * R * (-p.iris_thickness_m - pr.lens(R));
  EXPECT_NEAR(area / p.inlet_area_m2, 1.0, 1e-10);
  EXPECT_NEAR(g.area_ciliary_inlet_m2 / p.inlet_area_m2, 1.0, 1e-10);
  EXPECT_NEAR(R, 4.07e-3, 0.01e-3);  // ~4.07 mm with the defaults
  EXPECT_GT(R, p.pupil_radius_m);
  EXPECT_LT(R, g.iris_root_radius_m);
}

TEST(AnteriorSegmentGeometry, InletAreaOfOtherValueIsMatched) {
  AnteriorSegmentParams p;
  p.inlet_area_m2 = 12.0e-6;
  const auto g = derive_geometry(p);
  const double R = g.ciliary_radius_m;
  EXPECT_NEAR(2 * pi * R * g.pc_gap(R) / p.inlet_area_m2, 1.0, 1e-10);
}

TEST(AnteriorSegmentGeometry, VolumesMatchQuadratureOfProfile) {
  const AnteriorSegmentParams p;
  const auto g = derive_geometry(p);
  const Profile pr;
  const double rp = p.pupil_radius_m, t = p.iris_thickness_m, Rcb = g.ciliary_radius_m;
  // AC height: cornea minus lens (r < r_p) or minus the iris plane z = 0.
  auto ac_height = [&](double r) { return pr.cornea(r) - (r < rp ? pr.lens(r) : 0.0); };
  const double v_ac = integrate([&](double r) { return 2 * pi * r * ac_height(r); }, 0.0, rp) +
                      integrate([&](double r) { return 2 * pi * r * ac_height(r); }, rp, pr.a);
  const double v_pc = integrate([&](double r) { return 2 * pi * r * (-t - pr.lens(r)); }, rp, Rcb);
  const double v_tm = integrate([&](double r) { return 2 * pi * r * pr.cornea(r); }, pr.a, pr.r0);
  EXPECT_NEAR(g.volume_ac_m3 / v_ac, 1.0, 1e-10);
  EXPECT_NEAR(g.volume_pc_m3 / v_pc, 1.0, 1e-10);
  EXPECT_NEAR(g.volume_tm_m3 / v_tm, 1.0, 1e-10);
  EXPECT_EQ(g.volume_implant_m3, 0.0);
  // Plausibility: AC ~ 0.13 mL, PC ~ 0.02 mL.
  EXPECT_NEAR(g.volume_ac_m3 * 1e9, 128.0, 5.0);
  EXPECT_NEAR(g.volume_pc_m3 * 1e9, 17.0, 5.0);
}

TEST(AnteriorSegmentGeometry, SurfaceAreasMatchQuadrature) {
  const AnteriorSegmentParams p;
  const auto g = derive_geometry(p);
  const Profile pr;
  // Area of the surface of revolution z(r): 2 pi r sqrt(1 + z'^2) dr, with z' = -r / sqrt(R^2 - r^2).
  auto zone = [](double R, double r1, double r2) {
    return integrate([R](double r) { return 2 * pi * r * R / std::sqrt(R * R - r * r); }, r1, r2);
  };
  EXPECT_NEAR(g.area_cornea_m2 / zone(p.cornea_radius_m, 0.0, pr.a), 1.0, 1e-10);
  EXPECT_NEAR(g.area_tm_outlet_m2 / zone(p.cornea_radius_m, pr.a, pr.r0), 1.0, 1e-8);
  EXPECT_NEAR(g.area_lens_m2 / zone(p.lens_radius_m, 0.0, g.ciliary_radius_m), 1.0, 1e-10);
  EXPECT_NEAR(g.area_pupil_interface_m2, 2 * pi * p.pupil_radius_m * p.iris_lens_channel_m, 1e-18);
  EXPECT_NEAR(g.area_tm_interface_m2, 2 * pi * pr.a * pr.cornea(pr.a), 1e-18);
}

TEST(AnteriorSegmentGeometry, ImplantRestsInAngleAtRequestedPosition) {
  AnteriorSegmentParams p;
  p.with_implant = true;
  p.implant_angle_deg = 30.0;
  const auto g = derive_geometry(p);
  const double L = p.implant_length_m, d = p.implant_diameter_m, c = p.implant_clearance_m;
  // Rod ends as far out as the clearance to the TM interface allows.
  EXPECT_NEAR(std::hypot(g.implant_axis_radius_m, L / 2) + d / 2, g.tm_inner_radius_m - c, 1e-15);
  EXPECT_NEAR(g.implant_centre_m.z(), c + d / 2, 1e-15);
  const double phi = 30.0 * pi / 180.0;
  EXPECT_NEAR(g.implant_centre_m.x(), -g.implant_axis_radius_m * std::cos(phi), 1e-15);
  EXPECT_NEAR(g.implant_centre_m.y(), g.implant_axis_radius_m * std::sin(phi), 1e-15);
  EXPECT_NEAR(g.implant_axis.dot(g.implant_centre_m.normalized()), 0.0, 1e-12);  // tangent, horizontal
  EXPECT_NEAR(g.implant_axis.norm(), 1.0, 1e-15);
  EXPECT_NEAR(g.volume_implant_m3, pi * d * d / 4 * L, 1e-24);
  const auto g0 = derive_geometry(AnteriorSegmentParams{});
  EXPECT_NEAR(g.volume_ac_m3 + g.volume_implant_m3, g0.volume_ac_m3, 1e-20);
}

TEST(AnteriorSegmentGeometry, DefaultImplantIsInferior) {
  AnteriorSegmentParams p;
  p.with_implant = true;
  const auto g = derive_geometry(p);
  EXPECT_LT(g.implant_centre_m.x(), -4.0e-3);  // 6 o'clock: -x
  EXPECT_NEAR(g.implant_centre_m.y(), 0.0, 1e-15);
}

/// Expects derive_geometry(p) to throw InputError whose message contains `key`.
void expect_input_error(const AnteriorSegmentParams& p, const std::string& key) {
  try {
    derive_geometry(p);
    ADD_FAILURE() << "no InputError for " << key;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "message should be one line: " << e.what();
  }
}

TEST(AnteriorSegmentGeometryErrors, PupilBeyondIrisRoot) {
  AnteriorSegmentParams p;
  p.pupil_radius_m = 6e-3;
  expect_input_error(p, "geometry.pupil_radius_mm = 6 must be smaller than the iris-root radius 5.371 mm");
}

TEST(AnteriorSegmentGeometryErrors, ChannelNotPositive) {
  AnteriorSegmentParams p;
  p.iris_lens_channel_m = 0.0;
  expect_input_error(p, "geometry.iris_lens_channel_mm");
  p.iris_lens_channel_m = -0.01e-3;
  expect_input_error(p, "geometry.iris_lens_channel_mm");
}

TEST(AnteriorSegmentGeometryErrors, NegativeLengths) {
  AnteriorSegmentParams p;
  p.cornea_radius_m = -6.8e-3;
  expect_input_error(p, "geometry.cornea_radius_mm = -6.8");
  p = {};
  p.iris_thickness_m = -1e-4;
  expect_input_error(p, "geometry.iris_thickness_mm");
  p = {};
  p.tm_width_m = 0.0;
  expect_input_error(p, "geometry.tm_width_mm");
  p = {};
  p.inlet_area_m2 = -1e-6;
  expect_input_error(p, "geometry.inlet_area_mm2");
}

TEST(AnteriorSegmentGeometryErrors, ChamberHeightAtLeastCorneaRadius) {
  AnteriorSegmentParams p;
  p.chamber_height_m = 7e-3;
  expect_input_error(p, "geometry.chamber_height_mm = 7");
}

TEST(AnteriorSegmentGeometryErrors, InletAreaOutOfReach) {
  AnteriorSegmentParams p;
  p.inlet_area_m2 = 500e-6;  // larger than any face between pupil and iris root
  expect_input_error(p, "geometry.inlet_area_mm2 = 500");
  p.inlet_area_m2 = 0.5e-6;  // smaller than the pupil interface (1.02 mm2)
  expect_input_error(p, "geometry.inlet_area_mm2 = 0.5");
}

TEST(AnteriorSegmentGeometryErrors, TmWiderThanIris) {
  AnteriorSegmentParams p;
  p.tm_width_m = 4e-3;
  expect_input_error(p, "geometry.tm_width_mm = 4");
}

TEST(AnteriorSegmentGeometryErrors, ImplantDoesNotFit) {
  AnteriorSegmentParams p;
  p.with_implant = true;
  p.implant_length_m = 12e-3;
  expect_input_error(p, "implant.length_mm = 12");
  expect_input_error(p, "too long by");
  p = {};
  p.with_implant = true;
  p.implant_diameter_m = 0.7e-3;  // too tall for the angle next to the TM
  expect_input_error(p, "implant.diameter_mm = 0.7");
  p = {};
  p.with_implant = true;
  p.implant_length_m = -1e-3;
  expect_input_error(p, "implant.length_mm");
  p = {};
  p.with_implant = true;
  p.implant_clearance_m = 0.0;
  expect_input_error(p, "implant.clearance_mm");
}

TEST(AnteriorSegmentGeometryErrors, ImplantIgnoredWhenAbsent) {
  AnteriorSegmentParams p;
  p.implant_length_m = 12e-3;  // would not fit, but there is no implant
  EXPECT_NO_THROW(derive_geometry(p));
}

}  // namespace
}  // namespace aqueous::mesh
