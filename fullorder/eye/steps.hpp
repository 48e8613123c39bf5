#pragma once
// The eye model's steady steps, as a scenario run goes through them:
//   scenario -> mesh (Table 1, Gmsh) -> heat (eq. 3, P2) -> flow (eqs. 1-2, Taylor-Hood
//   Stokes-Brinkman + Boussinesq, four affine basis fields).
// Each takes plain inputs, writes its files into the output folder (atomically), and
// returns what the next step and the summary need. Progress goes to the Log passed in.
#include "aqueous/common/progress.hpp"
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/mesh/anterior_segment.hpp"
#include "aqueous/physics/flow_basis.hpp"
#include "aqueous/physics/heat.hpp"
#include "aqueous/physics/stokes.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace aqueous::eye {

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

struct FlowOptions {
  bool navier_stokes = false;  ///< also solve Navier-Stokes (Picard) and report its difference
  bool heat_advection = false; ///< also solve the flow coupled with advected heat (Picard) and report its effect
  bool calibrate_tm = false;   ///< find K_TM giving inlet pressure = IOP with the outlet at the EVP
  std::string ns_solver = "auto"; ///< Navier-Stokes: "oseen-lu", "fixed-point" or "auto" (fixed point on the Schur path)
};

struct FlowStep {
  std::unique_ptr<fem::FESpace> pressure_space;    ///< P1 (refers to MeshStep::mesh)
  std::unique_ptr<physics::StokesProblem> problem;  ///< factorised operator
  physics::FlowBasis basis;                         ///< u_Q, u_b,x, u_b,y, u_b,z
  physics::FlowSolution flow;                       ///< the scenario's flow (affine combination)
  nlohmann::json summary;                           ///< as written to flow_summary.json
  double wall_s = 0;
};

/// Steady flow, eqs. (1)-(2): Taylor-Hood Stokes-Brinkman with Boussinesq
/// buoyancy from the heat step. Computes the four affine basis fields with one
/// factorisation, combines them for the scenario (posture, inflow), measures
/// mass conservation and writes out_dir/flow.h5 + flow.xdmf + flow_summary.json.
FlowStep run_flow_step(const scenario::Scenario& sc, const MeshStep& mesh_step, const HeatStep& heat_step,
                       const FlowOptions& options, const std::string& out_dir, const Log& log);

/// The material parameters of eqs. (1)-(2) on the eye mesh: viscosity, density,
/// Boussinesq expansion, Darcy permeability of the TM (and of the implant region if the
/// mesh has one), grad-div stabilisation.
physics::FlowParams flow_params(const scenario::Scenario& sc, const mesh::Mesh& mesh);

/// The boundaries of the eye's flow: no slip on cornea, iris and lens; the ciliary
/// inflow; the TM outlet.
physics::FlowBoundaries flow_boundaries(const mesh::Mesh& mesh);

/// The flow solver's options of the scenario (numerics.*).
physics::FlowSolverOptions flow_solver_options(const scenario::Scenario& sc);

}  // namespace aqueous::eye
