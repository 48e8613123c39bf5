// Closed-form geometry of the anterior segment: validation, R_cb, exact volumes
// and areas (formulas in docs/geometry.md and anterior_segment_geometry.hpp).
#include "aqueous/mesh/anterior_segment_geometry.hpp"

#include "aqueous/common/error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

namespace aqueous::mesh {
namespace {

constexpr double pi = std::numbers::pi;

/// Number with `digits` significant digits, no trailing noise ("5.371").
std::string num(double v, int digits = 4) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}
std::string mm(double metres, int digits = 4) { return num(metres * 1e3, digits); }
std::string mm2(double square_metres, int digits = 4) { return num(square_metres * 1e6, digits); }

/// "key = value" as a user wrote it (value in the key's unit).
std::string echo(const char* key, double value_in_key_unit) {
  return std::string(key) + " = " + num(value_in_key_unit, 6);
}

void require_positive(const char* key, double metres, double to_key_unit = 1e3) {
  if (!(metres > 0.0) || !std::isfinite(metres))
    throw InputError(echo(key, metres * to_key_unit) + " must be a positive finite length");
}

/// Integral over r in [r1, r2] of 2 pi r (zc + sqrt(R^2 - r^2)) dr: the volume
/// between z = 0 and the upper sphere cap of radius R centred at (0, zc).
double cap_volume(double R, double zc, double r1, double r2) {
  const double s1 = R * R - r1 * r1, s2 = R * R - r2 * r2;
  return pi * (r2 * r2 - r1 * r1) * zc + 2.0 * pi / 3.0 * (s1 * std::sqrt(s1) - s2 * std::sqrt(s2));
}

/// Area of the sphere zone of radius R between radii r1 < r2 on its upper half:
/// 2 pi R (height difference).
double zone_area(double R, double r1, double r2) {
  return 2.0 * pi * R * (std::sqrt(R * R - r1 * r1) - std::sqrt(R * R - r2 * r2));
}

}  // namespace

double AnteriorSegmentGeometry::cornea_z(double r_m) const {
  const double R = params.cornea_radius_m;
  return cornea_centre_z_m + std::sqrt(R * R - r_m * r_m);
}

double AnteriorSegmentGeometry::lens_z(double r_m) const {
  const double R = params.lens_radius_m;
  return lens_centre_z_m + std::sqrt(R * R - r_m * r_m);
}

double AnteriorSegmentGeometry::pc_gap(double r_m) const { return -params.iris_thickness_m - lens_z(r_m); }

AnteriorSegmentGeometry derive_geometry(const AnteriorSegmentParams& params) {
  const auto& p = params;
  require_positive("geometry.cornea_radius_mm", p.cornea_radius_m);
  require_positive("geometry.chamber_height_mm", p.chamber_height_m);
  require_positive("geometry.lens_radius_mm", p.lens_radius_m);
  require_positive("geometry.iris_lens_channel_mm", p.iris_lens_channel_m);
  require_positive("geometry.iris_thickness_mm", p.iris_thickness_m);
  require_positive("geometry.pupil_radius_mm", p.pupil_radius_m);
  require_positive("geometry.inlet_area_mm2", p.inlet_area_m2, 1e6);
  require_positive("geometry.tm_width_mm", p.tm_width_m);

  AnteriorSegmentGeometry g;
  g.params = p;
  const double Rc = p.cornea_radius_m, H = p.chamber_height_m, RL = p.lens_radius_m;
  const double t = p.iris_thickness_m, ch = p.iris_lens_channel_m, rp = p.pupil_radius_m;

  if (H >= Rc)
    throw InputError(echo("geometry.chamber_height_mm", H * 1e3) + " must be smaller than the cornea radius " +
                     mm(Rc) + " mm (the cornea must meet the iris plane)");
  g.cornea_centre_z_m = H - Rc;
  g.iris_root_radius_m = std::sqrt(Rc * Rc - g.cornea_centre_z_m * g.cornea_centre_z_m);
  const double r0 = g.iris_root_radius_m;

  if (rp >= r0)
    throw InputError(echo("geometry.pupil_radius_mm", rp * 1e3) + " must be smaller than the iris-root radius " +
                     mm(r0) + " mm");
  if (p.tm_width_m >= r0 - rp)
    throw InputError(echo("geometry.tm_width_mm", p.tm_width_m * 1e3) +
                     " must be smaller than the iris width (iris-root radius - pupil radius) " + mm(r0 - rp) + " mm");
  g.tm_inner_radius_m = r0 - p.tm_width_m;
  const double a = g.tm_inner_radius_m;

  if (RL <= rp)
    throw InputError(echo("geometry.lens_radius_mm", RL * 1e3) + " must be larger than the pupil radius " + mm(rp) +
                     " mm");
  g.lens_apex_z_m = -t - ch + (RL - std::sqrt(RL * RL - rp * rp));
  g.lens_centre_z_m = g.lens_apex_z_m - RL;
  // cornea - lens is monotone on [0, r_p] (difference of two caps), so checking
  // the apex suffices; at r_p the lens is below the iris and the cornea above it.
  if (g.lens_apex_z_m >= H)
    throw InputError(echo("geometry.lens_radius_mm", RL * 1e3) + " puts the lens apex at z = " +
                     mm(g.lens_apex_z_m) + " mm, above the corneal apex at " + mm(H) +
                     " mm; expected a flatter lens (larger radius)");

  // R_cb: 2 pi R g(R) = A is increasing in R on [r_p, min(r0, RL)].
  const double A = p.inlet_area_m2;
  auto inlet = [&](double r) { return 2.0 * pi * r * g.pc_gap(r); };
  const double r_hi = std::min(r0, RL);
  if (inlet(rp) >= A)
    throw InputError(echo("geometry.inlet_area_mm2", A * 1e6) +
                     " must exceed the pupil-interface area 2 pi r_p channel = " + mm2(inlet(rp)) +
                     " mm2 (no ciliary radius between the pupil and the iris root reaches it)");
  if (inlet(r_hi) <= A)
    throw InputError(echo("geometry.inlet_area_mm2", A * 1e6) + " is too large: the ciliary inlet face between the " +
                     "pupil and the iris root is at most " + mm2(inlet(r_hi)) + " mm2 (at r = " + mm(r_hi) + " mm)");
  double lo = rp, hi = r_hi;
  for (int it = 0; it < 200 && hi - lo > 1e-16 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (inlet(mid) < A ? lo : hi) = mid;
  }
  g.ciliary_radius_m = 0.5 * (lo + hi);
  const double Rcb = g.ciliary_radius_m;

  // Exact volumes: AC = under the cornea for r < a, minus the lens part in the
  // pupil (bottom z_lens < 0 there; z = 0 beyond r_p contributes nothing).
  g.volume_ac_m3 = cap_volume(Rc, g.cornea_centre_z_m, 0.0, a) - cap_volume(RL, g.lens_centre_z_m, 0.0, rp);
  g.volume_pc_m3 = -t * pi * (Rcb * Rcb - rp * rp) - cap_volume(RL, g.lens_centre_z_m, rp, Rcb);
  g.volume_tm_m3 = cap_volume(Rc, g.cornea_centre_z_m, a, r0);

  g.area_cornea_m2 = zone_area(Rc, 0.0, a);
  g.area_tm_outlet_m2 = zone_area(Rc, a, r0);
  g.area_ciliary_inlet_m2 = inlet(Rcb);
  g.area_pupil_interface_m2 = 2.0 * pi * rp * ch;
  g.area_tm_interface_m2 = 2.0 * pi * a * g.cornea_z(a);
  g.area_lens_m2 = zone_area(RL, 0.0, Rcb);
  g.area_iris_m2 = pi * (r0 * r0 - rp * rp) + 2.0 * pi * rp * t + pi * (Rcb * Rcb - rp * rp);

  if (p.with_implant) {
    require_positive("implant.length_mm", p.implant_length_m);
    require_positive("implant.diameter_mm", p.implant_diameter_m);
    require_positive("implant.clearance_mm", p.implant_clearance_m);
    if (!std::isfinite(p.implant_angle_deg))
      throw InputError(echo("implant.angle_deg", p.implant_angle_deg) + " must be a finite angle in degrees");
    const double L = p.implant_length_m, d = p.implant_diameter_m, c = p.implant_clearance_m;
    // Straight rod tangent to the angle: its ends are farthest from the axis,
    // at sqrt(r_axis^2 + (L/2)^2) + d/2 <= a - c; its middle is nearest, at
    // r_axis - d/2 >= r_p + c.
    const double outer = a - c - d / 2, inner = rp + c + d / 2;
    if (outer <= inner)
      throw InputError(echo("implant.diameter_mm", d * 1e3) + " does not fit in the iris annulus: diameter + 2 " +
                       "clearances must be smaller than the gap between the pupil and the TM, " + mm(a - rp) +
                       " mm (too large by " + mm(d + 2 * c - (a - rp)) + " mm)");
    const double L_max = 2.0 * std::sqrt(outer * outer - inner * inner);
    if (L > L_max)
      throw InputError(echo("implant.length_mm", L * 1e3) + " does not fit in the iridocorneal angle: a straight rod " +
                       "of diameter " + mm(d) + " mm with " + mm(c) + " mm clearance is at most " + mm(L_max) +
                       " mm long here (too long by " + mm(L - L_max) + " mm)");
    g.implant_axis_radius_m = std::sqrt(outer * outer - L * L / 4);
    // The top outer edge of the rod (z = c + d, radius <= a - c) must stay c
    // away from the cornea sphere.
    const double zc = g.cornea_centre_z_m;
    const double top_gap = Rc - std::hypot(a - c, c + d - zc);
    if (top_gap < c)
      throw InputError(echo("implant.diameter_mm", d * 1e3) + " does not fit under the cornea next to the TM: the " +
                       "rod top is " + mm(top_gap) + " mm from the cornea, expected at least the clearance " + mm(c) +
                       " mm (short by " + mm(c - top_gap) + " mm)");
    const double phi = p.implant_angle_deg * pi / 180.0;
    const Eigen::Vector3d dir(-std::cos(phi), std::sin(phi), 0.0);
    g.implant_centre_m = g.implant_axis_radius_m * dir + Eigen::Vector3d(0, 0, c + d / 2);
    g.implant_axis = Eigen::Vector3d(std::sin(phi), std::cos(phi), 0.0);
    g.volume_implant_m3 = pi * d * d / 4 * L;
    g.area_implant_surface_m2 = pi * d * L + 2 * pi * d * d / 4;
    g.volume_ac_m3 -= g.volume_implant_m3;
  }
  return g;
}

}  // namespace aqueous::mesh
