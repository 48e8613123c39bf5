#pragma once
// One-screen reports of the eye model's steps, printed by the CLI.
#include "aqueous/eye/steps.hpp"

namespace aqueous::app {

/// Prints a one-screen report of the mesh step (element count, volumes vs analytic).
void print_mesh_report(const eye::MeshStep& step);
/// Prints the heat step's key numbers.
void print_heat_report(const eye::HeatStep& step);
/// Prints the flow step's key numbers.
void print_flow_report(const eye::FlowStep& step);

}  // namespace aqueous::app
