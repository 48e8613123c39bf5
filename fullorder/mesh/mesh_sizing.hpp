#pragma once
// Element-size presets and the analytic size function of the anterior-segment
// mesh (no Gmsh).
//
// The target size at a point is the minimum of
//   h_bulk                                      everywhere,
//   h_wall    + growth * d(cornea, iris, lens)  near the no-slip walls,
//   h_tm      + growth * d(TM wedge)            in and around the trabecular meshwork,
//   h_pupil   + growth * d(pupil margin)        at the iris tip and the AC/PC interface,
//   h_implant + growth * d(implant rod)         at the implant (when present),
//   max(h_min, g(r) / n_across_gap)             inside the posterior chamber,
//   h_angle_band + growth * d(angle band)       optional (h_angle_band_m > 0): the ring
//                                               on the iris where a rod of the implant's
//                                               diameter can rest, for an immersed implant,
// where d(.) is the Euclidean distance to that feature, computed exactly from the
// analytic profile, and g(r) is the local PC gap height. Every term is Lipschitz
// with constant `growth`, so neighbouring elements differ in size by about that
// fraction. The presets grow by ~2.5-3x in element count per level (measured
// counts in docs/geometry.md).
#include "aqueous/mesh/anterior_segment_geometry.hpp"

#include <Eigen/Core>

#include <string>
#include <string_view>
#include <vector>

namespace aqueous::mesh {

/// Gmsh's 3-D mesher.
enum class Mesher3D {
  delaunay,  ///< Gmsh Delaunay (Mesh.Algorithm3D = 1): deterministic, the default
  hxt,       ///< HXT (Mesh.Algorithm3D = 10): ~3x faster, not reproducible run to run
};

/// Target element sizes [m] and meshing controls.
struct MeshSizing {
  std::string name = "custom";  ///< preset name, echoed in summaries
  double h_bulk_m = 0.4e-3;     ///< largest element size (AC bulk)
  double h_wall_m = 0.25e-3;    ///< at the cornea, iris and lens walls
  double h_tm_m = 0.1e-3;       ///< inside and next to the TM
  double h_pupil_m = 0.05e-3;   ///< at the pupil margin and the AC/PC interface
  double h_implant_m = 0.05e-3; ///< on the implant surface
  double h_min_m = 0.04e-3;     ///< floor of the gap-based size in the PC
  double n_across_gap = 2.0;    ///< elements across the local PC gap height
  double growth = 0.3;          ///< size increase per unit distance from a refined feature [-]
  double h_angle_band_m = 0.0;  ///< size in the implant band of the angle (0 = no band refinement)
  Mesher3D mesher = Mesher3D::delaunay;  ///< 3-D algorithm
  int n_threads = 1;            ///< Gmsh threads (General.NumThreads); >1 only helps HXT, and with
                                ///< Gmsh 4.8.4 parallel HXT can duplicate points (then building throws)
  bool optimize = true;         ///< run Gmsh's tetrahedral quality optimiser (Mesh.Optimize)
};

/// Preset by name: "tiny" (tests, a few thousand tets), "coarse", "normal",
/// "fine", "finer".
/// @throws InputError naming the valid presets for an unknown name.
MeshSizing mesh_preset(std::string_view name);

/// Names accepted by mesh_preset(), coarsest first.
std::vector<std::string> mesh_preset_names();

/// Target element size [m] at point x [m] (see the file comment).
/// @pre geometry from derive_geometry(); sizing sizes positive.
double mesh_size_m(const AnteriorSegmentGeometry& geometry, const MeshSizing& sizing, const Eigen::Vector3d& x_m);

}  // namespace aqueous::mesh
