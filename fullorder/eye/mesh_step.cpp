// The mesh step (see steps.hpp): Table 1's anterior segment meshed with Gmsh
// (mesh/anterior_segment.hpp), read back from the written file, quality-checked.
#include "aqueous/eye/steps.hpp"

#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/mesh/gmsh_io.hpp"
#include "aqueous/mesh/mesh_summary.hpp"
#include "aqueous/mesh/quality.hpp"

#include <filesystem>

namespace aqueous::eye {

MeshStep run_mesh_step(const scenario::Scenario& sc, const std::string& out_dir, const std::string& reuse_msh,
                       const Log& log) {
  Stopwatch clock;
  io::ensure_output_dir(out_dir);
  MeshStep step;
  step.geometry = mesh::derive_geometry(sc.geometry);
  const std::string msh_path = (std::filesystem::path(out_dir) / "mesh.msh").string();
  if (!reuse_msh.empty()) {
    log("reading mesh " + reuse_msh);
    step.mesh = mesh::read_msh(reuse_msh);
  } else {
    const auto sizing = mesh::mesh_preset(sc.mesh_preset);
    log("meshing the anterior segment, preset '" + sc.mesh_preset + "'");
    mesh::build_anterior_segment(sc.geometry, sizing, msh_path, log);
    // Every later step uses the mesh as read back from mesh.msh: a flow or
    // snapshot file then matches the mesh file bit for bit (mesh::mesh_checksum).
    step.mesh = mesh::read_msh(msh_path);
  }
  mesh::check_quality(step.mesh);
  step.wall_s = clock.seconds();
  step.summary = mesh::summary_json(mesh::summarize_mesh(step.mesh, sc.mesh_preset), step.geometry);
  step.summary["scenario"] = sc.name;
  step.summary["wall_s"] = step.wall_s;
  step.summary["peak_rss_mb"] = peak_rss_mb();
  io::write_json_atomic(std::filesystem::path(out_dir) / "mesh_summary.json", step.summary);
  return step;
}

}  // namespace aqueous::eye
