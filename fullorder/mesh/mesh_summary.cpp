// Mesh summary and its JSON form (see mesh_summary.hpp).
#include "aqueous/mesh/mesh_summary.hpp"

#include "aqueous/mesh/anterior_segment.hpp"

namespace aqueous::mesh {
namespace {
double volume_of(const Mesh& m, std::string_view name) {
  return m.has_region(name) ? region_volume(m, m.region_tag(name)) : 0.0;
}
double area_of(const Mesh& m, std::string_view name) {
  return m.has_boundary(name) ? boundary_area(m, m.boundary_tag(name)) : 0.0;
}
}  // namespace

MeshSummary summarize_mesh(const Mesh& mesh, const std::string& preset) {
  MeshSummary s;
  s.preset = preset;
  s.elements = mesh.n_cells();
  s.nodes = mesh.n_vertices();
  s.volume_ac_m3 = volume_of(mesh, groups::anterior_chamber);
  s.volume_pc_m3 = volume_of(mesh, groups::posterior_chamber);
  s.volume_tm_m3 = volume_of(mesh, groups::trabecular_meshwork);
  s.volume_implant_m3 = volume_of(mesh, groups::implant);
  s.area_inlet_m2 = area_of(mesh, groups::ciliary_inlet);
  s.area_outlet_m2 = area_of(mesh, groups::tm_outlet);
  s.area_cornea_m2 = area_of(mesh, groups::cornea);
  s.area_lens_m2 = area_of(mesh, groups::lens);
  s.area_iris_m2 = area_of(mesh, groups::iris);
  s.area_pupil_interface_m2 = area_of(mesh, groups::pupil_interface);
  s.area_tm_interface_m2 = area_of(mesh, groups::tm_interface);
  s.area_implant_surface_m2 = area_of(mesh, groups::implant_surface);
  s.quality = mesh_quality(mesh);
  bool all_walls = true;
  for (auto w : groups::walls) all_walls = all_walls && mesh.has_boundary(w);
  if (all_walls) s.boundary = check_boundary_tags(mesh, groups::walls);
  return s;
}

nlohmann::json summary_json(const MeshSummary& s, const AnteriorSegmentGeometry& g) {
  nlohmann::json j;
  j["preset"] = s.preset;
  j["elements"] = s.elements;
  j["nodes"] = s.nodes;
  auto put = [&j](const std::string& key, double measured, double exact) {
    j[key] = measured;
    j[key + "_exact"] = exact;
    j[key + "_rel_diff"] = exact != 0.0 ? measured / exact - 1.0 : 0.0;
  };
  put("volume_ac_m3", s.volume_ac_m3, g.volume_ac_m3);
  put("volume_pc_m3", s.volume_pc_m3, g.volume_pc_m3);
  put("volume_tm_m3", s.volume_tm_m3, g.volume_tm_m3);
  put("volume_implant_m3", s.volume_implant_m3, g.volume_implant_m3);
  put("area_inlet_m2", s.area_inlet_m2, g.area_ciliary_inlet_m2);
  put("area_outlet_m2", s.area_outlet_m2, g.area_tm_outlet_m2);
  put("area_cornea_m2", s.area_cornea_m2, g.area_cornea_m2);
  put("area_lens_m2", s.area_lens_m2, g.area_lens_m2);
  put("area_iris_m2", s.area_iris_m2, g.area_iris_m2);
  put("area_pupil_interface_m2", s.area_pupil_interface_m2, g.area_pupil_interface_m2);
  put("area_tm_interface_m2", s.area_tm_interface_m2, g.area_tm_interface_m2);
  put("area_implant_surface_m2", s.area_implant_surface_m2, g.area_implant_surface_m2);
  j["quality"] = {{"min_dihedral_deg", s.quality.min_dihedral_deg},
                  {"mean_min_dihedral_deg", s.quality.mean_min_dihedral_deg},
                  {"min_radius_ratio", s.quality.min_radius_ratio},
                  {"mean_radius_ratio", s.quality.mean_radius_ratio},
                  {"n_inverted", s.quality.n_inverted},
                  {"n_degenerate", s.quality.n_degenerate}};
  j["boundary"] = {{"n_boundary_faces", s.boundary.n_boundary_faces},
                   {"n_untagged", s.boundary.n_untagged},
                   {"n_multiply_tagged", s.boundary.n_multiply_tagged},
                   {"n_tagged_interior", s.boundary.n_tagged_interior}};
  return j;
}

}  // namespace aqueous::mesh
