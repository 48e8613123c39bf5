// The heat step (see steps.hpp): eq. (3), div(k grad T) = 0 with P2 elements
// (physics/heat.hpp), the temperature on P2 nodes and vertices and on the mid-planes.
#include "aqueous/eye/steps.hpp"

#include "aqueous/eye/planes.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/field_output.hpp"
#include "aqueous/io/json_output.hpp"

#include <filesystem>

namespace aqueous::eye {

HeatStep run_heat_step(const scenario::Scenario& sc, const MeshStep& mesh_step, const std::string& out_dir,
                       const Log& log) {
  Stopwatch clock;
  io::ensure_output_dir(out_dir);
  HeatStep step;
  step.space = std::make_unique<fem::FESpace>(mesh_step.mesh, 2);
  log("steady heat, eq. (3): P2, " + std::to_string(step.space->n_dofs()) + " dofs");
  step.solution = physics::solve_heat(*step.space, sc.thermal);
  const auto& T = step.solution.temperature_K;

  // Fields: T on the P2 nodes (Tetrahedron_10 grid) and on the vertices (linear grid).
  const io::P2Geometry p2 = p2_geometry(*step.space);
  io::FieldWriter out(std::filesystem::path(out_dir) / "heat", mesh_step.mesh, &p2);
  const Eigen::VectorXd T_C = T.array() - 273.15;
  out.add_field({"temperature", "K", io::FieldLocation::p2_nodes, 1}, std::span<const double>(T.data(), T.size()));
  out.add_field({"temperature_C", "degC", io::FieldLocation::p2_nodes, 1},
                std::span<const double>(T_C.data(), T_C.size()));
  out.add_field({"temperature_p1", "K", io::FieldLocation::vertices, 1},
                std::span<const double>(T.data(), mesh_step.mesh.n_vertices()));
  const fem::PointLocator locator(mesh_step.mesh);
  for (const auto& grid : midplanes(mesh_step.geometry, sc))
    write_plane(out.hdf5(), grid, locator, *step.space, T_C, "temperature_C", "degC");
  out.commit();

  step.wall_s = clock.seconds();
  const auto& s = step.solution;
  step.summary = {{"scenario", sc.name},
                  {"preset", sc.mesh_preset},
                  {"equation", "eq. (3): div(k grad T) = 0, Dirichlet walls"},
                  {"element", "P2"},
                  {"dofs", s.n_dofs},
                  {"cornea_temperature_C", sc.thermal.cornea_temperature_K - 273.15},
                  {"wall_temperature_C", sc.thermal.wall_temperature_K - 273.15},
                  {"ac_mean_temperature_C", s.ac_mean_temperature_K - 273.15},
                  {"min_temperature_C", s.min_temperature_K - 273.15},
                  {"max_temperature_C", s.max_temperature_K - 273.15},
                  {"wall_s", step.wall_s},
                  {"peak_rss_mb", peak_rss_mb()}};
  io::write_json_atomic(std::filesystem::path(out_dir) / "heat_summary.json", step.summary);
  return step;
}

}  // namespace aqueous::eye
