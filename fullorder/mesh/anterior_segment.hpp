#pragma once
// Tetrahedral mesh of the idealised human anterior segment (paper §2.1, Table 1).
//
// Axisymmetric about the optical axis z (towards the cornea); x is vertical
// (superior +x, upright gravity -x), y horizontal. The meridional profile
// (anterior_segment_geometry.hpp, docs/geometry.md) is revolved 2 pi about z
// with Gmsh's OpenCASCADE kernel into three fluid volumes, plus an optional
// straight implant rod lying on the iris in the angle; all volumes are
// fragmented so the mesh is conforming.
//
// Physical groups (these names are a contract, see ../shared/DESIGN.md):
//   volumes  anterior_chamber, posterior_chamber, trabecular_meshwork, implant*
//   walls    cornea, iris, lens, ciliary_inlet, tm_outlet   (every outer boundary
//            triangle is in exactly one of these five)
//   internal pupil_interface (AC/PC), tm_interface (AC/TM), implant_surface*
//   (* only with the implant)
// Surfaces are identified geometrically (which volumes they bound, and which
// analytic surface a sample point lies on), never by Gmsh entity numbers.
//
// Not implemented: curved (convex) iris, rounded angle, curved rod, higher-order
// geometry (elements are linear; P2 nodes are added later on straight edges).
#include "aqueous/mesh/anterior_segment_geometry.hpp"
#include "aqueous/mesh/anterior_segment_params.hpp"
#include "aqueous/mesh/gmsh_io.hpp"
#include "aqueous/mesh/mesh.hpp"
#include "aqueous/mesh/mesh_sizing.hpp"

#include <array>
#include <functional>
#include <string>
#include <string_view>

namespace aqueous::mesh {

/// Names of the physical groups of the anterior-segment mesh.
namespace groups {
inline constexpr std::string_view anterior_chamber = "anterior_chamber";
inline constexpr std::string_view posterior_chamber = "posterior_chamber";
inline constexpr std::string_view trabecular_meshwork = "trabecular_meshwork";
inline constexpr std::string_view implant = "implant";
inline constexpr std::string_view cornea = "cornea";
inline constexpr std::string_view iris = "iris";
inline constexpr std::string_view lens = "lens";
inline constexpr std::string_view ciliary_inlet = "ciliary_inlet";
inline constexpr std::string_view tm_outlet = "tm_outlet";
inline constexpr std::string_view implant_surface = "implant_surface";
inline constexpr std::string_view pupil_interface = "pupil_interface";
inline constexpr std::string_view tm_interface = "tm_interface";
/// The five groups that together cover the outer boundary of the fluid domain.
inline constexpr std::array<std::string_view, 5> walls = {cornea, iris, lens, ciliary_inlet, tm_outlet};
}  // namespace groups

/// Progress messages (one line each, no trailing newline).
using LogFn = std::function<void(const std::string&)>;

/// Builds the geometry, meshes it and returns the mesh (linear tetrahedra,
/// positively oriented, 0-based compact vertex ids, coordinates in metres;
/// faces = triangles of every surface group, internal interfaces included).
/// @param[in] params   geometry in metres (validated by derive_geometry()).
/// @param[in] sizing   element sizes (mesh_preset() or custom).
/// @param[in] msh_path if non-empty, also writes Gmsh MSH 4.1 (ASCII, metres,
///                     physical groups only) there, via msh_path + ".tmp.msh"
///                     and a rename, so no partial file is left behind.
/// @param[in] log      optional progress callback (Gmsh messages included);
///                     nothing is printed to stdout.
/// @throws InputError for inconsistent geometry (message names the scenario key);
///         SolverError if Gmsh fails to build or mesh the model, or the mesh
///         fails the boundary-tag check; std::runtime_error if the file cannot
///         be written.
Mesh build_anterior_segment(const AnteriorSegmentParams& params, const MeshSizing& sizing,
                            const std::string& msh_path = "", const LogFn& log = {});

}  // namespace aqueous::mesh
