#pragma once
// Closed-form geometry of the idealised anterior segment (no Gmsh).
//
// Meridional profile (r = distance from the optical axis z, z towards the cornea;
// every formula is in docs/geometry.md):
//   cornea   z_cor(r)  = z_c + sqrt(Rc^2 - r^2),  z_c = H - Rc      (apex at z = H)
//   angle    r0        = sqrt(Rc^2 - z_c^2)                          (z_cor(r0) = 0)
//   iris     r in [r_p, r0], z in [-t, 0]                            (solid, not meshed)
//   lens     z_lens(r) = z_L + sqrt(RL^2 - r^2),  z_L = z_apex - RL,
//            z_lens(r_p) = -t - channel
//   PC gap   g(r)      = -t - z_lens(r)         (g(r_p) = channel, increasing in r)
//   inlet    2 pi R_cb g(R_cb) = inlet area     (R_cb solved by bisection)
//   TM       r in [r0 - w, r0], 0 <= z <= z_cor(r)
// Volumes and areas are exact spherical-cap/zone integrals, used by the tests and
// by the ROM as reference values.
#include "aqueous/mesh/anterior_segment_params.hpp"

#include <Eigen/Core>

namespace aqueous::mesh {

/// Derived, validated geometry. Lengths in metres, volumes in m^3, areas in m^2.
struct AnteriorSegmentGeometry {
  AnteriorSegmentParams params;   ///< the validated inputs

  double cornea_centre_z_m = 0;   ///< z_c = H - Rc (< 0)
  double iris_root_radius_m = 0;  ///< r0, where the cornea meets z = 0 (iridocorneal angle)
  double tm_inner_radius_m = 0;   ///< r0 - w, the AC/TM interface
  double ciliary_radius_m = 0;    ///< R_cb, radius of the ciliary inlet face
  double lens_apex_z_m = 0;       ///< z of the lens apex on the axis
  double lens_centre_z_m = 0;     ///< z_L = z_apex - RL

  // Implant placement (meaningful only when params.with_implant).
  double implant_axis_radius_m = 0;  ///< distance of the rod centre from the optical axis
  Eigen::Vector3d implant_centre_m = Eigen::Vector3d::Zero();  ///< rod centre (x, y, z)
  Eigen::Vector3d implant_axis = Eigen::Vector3d::UnitY();     ///< unit rod direction, tangent to the angle

  // Exact volumes of the meshed regions.
  double volume_ac_m3 = 0;        ///< anterior chamber fluid (implant excluded when present)
  double volume_pc_m3 = 0;        ///< posterior chamber
  double volume_tm_m3 = 0;        ///< trabecular meshwork wedge
  double volume_implant_m3 = 0;   ///< implant rod (0 without implant)

  // Exact areas of the surface groups.
  double area_cornea_m2 = 0;           ///< cornea sphere for r < r0 - w
  double area_tm_outlet_m2 = 0;        ///< cornea sphere for r0 - w < r < r0
  double area_ciliary_inlet_m2 = 0;    ///< cylinder r = R_cb between lens and iris (= inlet_area_m2)
  double area_pupil_interface_m2 = 0;  ///< cylinder r = r_p between lens and iris back face
  double area_tm_interface_m2 = 0;     ///< cylinder r = r0 - w between iris plane and cornea
  double area_lens_m2 = 0;             ///< lens sphere for r < R_cb
  double area_iris_m2 = 0;             ///< iris anterior plane (incl. TM bottom), pupil margin, posterior face
  double area_implant_surface_m2 = 0;  ///< rod side and end caps (0 without implant)

  /// Height of the posterior cornea surface at radius r [m], r <= Rc.
  double cornea_z(double r_m) const;
  /// Height of the anterior lens surface at radius r [m], r <= RL.
  double lens_z(double r_m) const;
  /// Posterior-chamber gap height -t - z_lens(r) [m].
  double pc_gap(double r_m) const;
  /// Volume of the whole anterior chamber including the implant [m^3].
  double volume_ac_with_implant_m3() const { return volume_ac_m3 + volume_implant_m3; }
};

/// Validates the parameters and computes the derived geometry.
/// @param[in] params lengths in metres.
/// @return geometry with exact volumes and areas.
/// @throws InputError with one line naming the scenario key (in mm), its value
///         and what was expected, for non-positive lengths, chamber height >=
///         cornea radius, pupil outside the angle, a TM wider than the iris, an
///         inlet area no ciliary radius in (r_p, r0) reaches, or an implant that
///         does not fit in the angle (with the shortfall).
AnteriorSegmentGeometry derive_geometry(const AnteriorSegmentParams& params);

}  // namespace aqueous::mesh
