#pragma once
// Input parameters of the idealised anterior segment (paper §2.1, Table 1).
//
// Plain data, every length in metres. Scenario files give the same values in
// millimetres under the keys named in each comment (see docs/geometry.md for the
// sources of every default). Validated by derive_geometry().

namespace aqueous::mesh {

struct AnteriorSegmentParams {
  double cornea_radius_m = 6.80e-3;       ///< geometry.cornea_radius_mm: posterior cornea radius (Table 1)
  double chamber_height_m = 2.63e-3;      ///< geometry.chamber_height_mm: anterior iris plane (z = 0) to corneal apex (Table 1)
  double lens_radius_m = 10.0e-3;         ///< geometry.lens_radius_mm: anterior lens surface radius (Table 1)
  double iris_lens_channel_m = 0.093e-3;  ///< geometry.iris_lens_channel_mm: iris back face to lens at the pupil margin (Table 1)
  double iris_thickness_m = 0.40e-3;      ///< geometry.iris_thickness_mm (Table 1)
  double pupil_radius_m = 1.75e-3;        ///< geometry.pupil_radius_mm (Table 1)
  double inlet_area_m2 = 20.5e-6;         ///< geometry.inlet_area_mm2: ciliary inflow face, Q/v0 = (2.5 uL/min)/(2.03 um/s)
  double tm_width_m = 0.5e-3;             ///< geometry.tm_width_mm: radial extent of the TM wedge (TM length ~0.5 mm, Fernandez-Vigo 2015)
  bool with_implant = false;              ///< implant.enabled: add the Durysta rod as its own porous volume
  double implant_length_m = 1.0e-3;       ///< implant.length_mm (Durysta rod, ~1 mm; see docs/geometry.md)
  double implant_diameter_m = 0.2e-3;     ///< implant.diameter_mm (~0.2 mm)
  double implant_angle_deg = 0.0;         ///< implant.angle_deg: 0 = inferior (-x, 6 o'clock), positive towards +y
  double implant_clearance_m = 0.03e-3;   ///< implant.clearance_mm: gap kept to iris, TM and cornea
};

}  // namespace aqueous::mesh
