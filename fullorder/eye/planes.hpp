#pragma once
// Output helpers of the eye model's steps: the P2 geometry for XDMF Tetrahedron_10 grids,
// the mid-planes of the paper's contour figures (Figures 2-3), plane sampling of FE fields.
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/io/field_output.hpp"
#include "aqueous/mesh/anterior_segment_geometry.hpp"
#include "aqueous/scenario/scenario.hpp"

#include <string_view>
#include <vector>

namespace aqueous::eye {

/// Quadratic geometry of a P2 space for the XDMF Tetrahedron_10 grid.
io::P2Geometry p2_geometry(const fem::FESpace& space);

/// Mid-sagittal (y = 0) and horizontal (x = 0) planes through the optical axis.
std::vector<io::PlaneGrid> midplanes(const mesh::AnteriorSegmentGeometry& g, const scenario::Scenario& sc);

/// Samples field u of space on grid and writes /planes/<grid.name>/<name>.
void write_plane(io::Hdf5Writer& out, const io::PlaneGrid& grid, const fem::PointLocator& locator,
                 const fem::FESpace& space, const Eigen::VectorXd& u, std::string_view name, std::string_view unit);

/// Speed and the two in-plane components [um/s] of the P2 velocity u (components stacked,
/// V the scalar P2 space) on each plane: /planes/<plane>/{speed,velocity_u,velocity_v}_um_s<suffix>.
void write_velocity_planes(io::Hdf5Writer& h5, const std::vector<io::PlaneGrid>& planes,
                           const fem::PointLocator& locator, const fem::FESpace& V, const Eigen::VectorXd& u,
                           std::string_view suffix = "");

/// Samples u on grid (n_u x n_v, column-major, NaN outside).
Eigen::MatrixXd sample_plane(const io::PlaneGrid& grid, const fem::PointLocator& locator, const fem::FESpace& space,
                             const Eigen::VectorXd& u);

}  // namespace aqueous::eye
