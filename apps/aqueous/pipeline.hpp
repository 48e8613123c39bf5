#pragma once
// The steps a scenario run is made of, shared by the subcommands (mesh, heat,
// run, bench): each takes plain inputs, writes its files into the output folder
// (atomically) and returns what the next step and the summary need.
#include "fem/fe_space.hpp"
#include "mesh/anterior_segment.hpp"
#include "physics/heat.hpp"
#include "scenario/scenario.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>

namespace aqueous::app {

using Log = std::function<void(const std::string&)>;

struct MeshStep {
  mesh::AnteriorSegmentGeometry geometry;  ///< analytic geometry of the scenario
  mesh::Mesh mesh;
  nlohmann::json summary;                  ///< as written to mesh_summary.json
  double wall_s = 0;
};

/// Builds (or, with a non-empty reuse_msh, reads) the mesh of the scenario,
/// checks its quality, writes out_dir/mesh.msh and out_dir/mesh_summary.json.
MeshStep run_mesh_step(const scenario::Scenario& sc, const std::string& out_dir, const std::string& reuse_msh,
                       const Log& log);

struct HeatStep {
  std::unique_ptr<fem::FESpace> space;  ///< P2 space on the mesh (refers to MeshStep::mesh)
  physics::HeatSolution solution;
  nlohmann::json summary;               ///< as written to heat_summary.json
  double wall_s = 0;
};

/// Solves eq. (3) with P2 elements on the mesh and writes out_dir/heat.h5 +
/// heat.xdmf (temperature on P2 nodes and vertices, mid-plane samples) and
/// out_dir/heat_summary.json.
HeatStep run_heat_step(const scenario::Scenario& sc, const MeshStep& mesh_step, const std::string& out_dir,
                       const Log& log);

/// Prints a one-screen report of the mesh step (element count, volumes vs analytic).
void print_mesh_report(const MeshStep& step);
/// Prints the heat step's key numbers.
void print_heat_report(const HeatStep& step);

}  // namespace aqueous::app
