// Output helpers of the eye model (see planes.hpp): P2 geometry for XDMF, the mid-planes of
// the paper's contour figures, plane sampling of FE fields.
#include "aqueous/eye/planes.hpp"

#include <array>
#include <cmath>
#include <string>

namespace aqueous::eye {

// P2 geometry of a P2 space for the XDMF Tetrahedron_10 grid: the FESpace's
// local order (vertices, then VTK edge order) is the Tetrahedron_10 order.
io::P2Geometry p2_geometry(const fem::FESpace& space) {
  io::P2Geometry p2;
  p2.nodes = space.dof_coordinates();
  p2.cells.resize(space.mesh().n_cells());
  for (int c = 0; c < space.mesh().n_cells(); ++c) {
    const auto dofs = space.cell_dofs(c);
    for (int i = 0; i < 10; ++i) p2.cells[c][i] = dofs[i];
  }
  return p2;
}

// The two planes of the paper's contour figures: mid-sagittal (y = 0, x-z)
// and horizontal (x = 0, y-z), covering the whole segment.
std::vector<io::PlaneGrid> midplanes(const mesh::AnteriorSegmentGeometry& g, const scenario::Scenario& sc) {
  const double r = g.iris_root_radius_m * 1.02;
  const double z0 = g.lens_z(g.ciliary_radius_m) - 0.05e-3;
  const double z1 = sc.geometry.chamber_height_m + 0.05e-3;
  const int n_u = 241;
  const double du = 2 * r / (n_u - 1);
  const int n_v = static_cast<int>(std::ceil((z1 - z0) / du)) + 1;
  io::PlaneGrid sagittal{"mid_sagittal", {-r, 0, z0}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), du, du, n_u, n_v};
  io::PlaneGrid horizontal{"horizontal", {0, -r, z0}, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), du, du, n_u, n_v};
  return {sagittal, horizontal};
}

Eigen::MatrixXd sample_plane(const io::PlaneGrid& grid, const fem::PointLocator& locator, const fem::FESpace& space,
                             const Eigen::VectorXd& u) {
  // fem::sample_grid takes axes spanning the whole grid; PlaneGrid has unit axes and spacings.
  return fem::sample_grid(locator, space, u, grid.origin, grid.axis_u * grid.spacing_u_m * (grid.n_u - 1),
                          grid.axis_v * grid.spacing_v_m * (grid.n_v - 1), grid.n_u, grid.n_v);
}

void write_velocity_planes(io::Hdf5Writer& h5, const std::vector<io::PlaneGrid>& planes,
                           const fem::PointLocator& locator, const fem::FESpace& V, const Eigen::VectorXd& u,
                           std::string_view suffix) {
  const int n = V.n_dofs();
  for (const auto& grid : planes) {
    std::array<Eigen::MatrixXd, 3> comp;
    for (int k = 0; k < 3; ++k) comp[k] = sample_plane(grid, locator, V, u.segment(k * n, n)) * 1e6;
    const Eigen::MatrixXd mag = (comp[0].array().square() + comp[1].array().square() + comp[2].array().square()).sqrt();
    const Eigen::MatrixXd in_u = comp[0] * grid.axis_u.x() + comp[1] * grid.axis_u.y() + comp[2] * grid.axis_u.z();
    const Eigen::MatrixXd in_v = comp[0] * grid.axis_v.x() + comp[1] * grid.axis_v.y() + comp[2] * grid.axis_v.z();
    auto put = [&](const char* name, const Eigen::MatrixXd& m) {
      io::write_plane_field(h5, grid, std::string(name) + std::string(suffix), "um/s",
                            std::span<const double>(m.data(), m.size()));
    };
    put("speed_um_s", mag);
    put("velocity_u_um_s", in_u);
    put("velocity_v_um_s", in_v);
  }
}

void write_plane(io::Hdf5Writer& out, const io::PlaneGrid& grid, const fem::PointLocator& locator,
                 const fem::FESpace& space, const Eigen::VectorXd& u, std::string_view name, std::string_view unit) {
  const Eigen::MatrixXd samples = sample_plane(grid, locator, space, u);
  // samples(i, j) is column-major: element (i, j) at i + j * n_u, as write_plane_field expects.
  io::write_plane_field(out, grid, name, unit, std::span<const double>(samples.data(), samples.size()));
}
}  // namespace aqueous::eye
