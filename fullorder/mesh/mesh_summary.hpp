#pragma once
// Summary of an anterior-segment mesh: counts, region volumes and group areas
// measured on the mesh next to their exact values, quality and boundary tagging.
#include "aqueous/mesh/anterior_segment_geometry.hpp"
#include "aqueous/mesh/boundary_tags.hpp"
#include "aqueous/mesh/mesh.hpp"
#include "aqueous/mesh/quality.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace aqueous::mesh {

struct MeshSummary {
  std::string preset;  ///< MeshSizing::name
  int elements = 0;    ///< tetrahedra
  int nodes = 0;       ///< vertices
  // Measured on the mesh (0 for an absent group).
  double volume_ac_m3 = 0, volume_pc_m3 = 0, volume_tm_m3 = 0, volume_implant_m3 = 0;
  double area_inlet_m2 = 0, area_outlet_m2 = 0, area_cornea_m2 = 0, area_lens_m2 = 0, area_iris_m2 = 0;
  double area_pupil_interface_m2 = 0, area_tm_interface_m2 = 0, area_implant_surface_m2 = 0;
  QualityReport quality;
  BoundaryTagReport boundary;  ///< coverage of the outer boundary by the five wall groups
};

/// Measures `mesh` (groups named as in anterior_segment.hpp).
MeshSummary summarize_mesh(const Mesh& mesh, const std::string& preset);

/// JSON object with the keys elements, nodes, volume_ac_m3, volume_pc_m3,
/// area_inlet_m2, area_outlet_m2, area_cornea_m2 (measured), and for every
/// measured quantity q also q_exact (analytic) and q_rel_diff (measured/exact - 1,
/// e.g. volume_ac_m3_rel_diff); TM/implant volumes, the other areas, "preset",
/// "quality" {min_dihedral_deg, mean_min_dihedral_deg, min_radius_ratio,
/// mean_radius_ratio, n_inverted, n_degenerate} and "boundary" {n_boundary_faces,
/// n_untagged, n_multiply_tagged, n_tagged_interior}.
nlohmann::json summary_json(const MeshSummary& summary, const AnteriorSegmentGeometry& geometry);

}  // namespace aqueous::mesh
