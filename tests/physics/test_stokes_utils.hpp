#pragma once
// Helpers shared by the flow tests: box meshes with extra regions and internal
// interface tags, parameter sets, vector-field errors and point samples.
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/fem/norms.hpp"
#include "aqueous/fem/point_locator.hpp"
#include "aqueous/mesh/box_mesh.hpp"
#include "aqueous/physics/flow_flux.hpp"
#include "aqueous/physics/stokes.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace aqueous::physics::test {

/// Side tags of mesh::box_mesh.
enum Side : int { kXmin = 1, kXmax = 2, kYmin = 3, kYmax = 4, kZmin = 5, kZmax = 6 };

/// Aqueous-humour-like constants (water near 35 C).
/// Box duct along x: no slip on the four sides, uniform inflow on xmin, outlet on xmax.
inline FlowBoundaries duct_boundaries() {
  FlowBoundaries b;
  b.no_slip = {kYmin, kYmax, kZmin, kZmax};
  b.inflow = {kXmin};
  b.outlet = {kXmax};
  return b;
}

inline FlowParams water() {
  FlowParams p;
  p.viscosity_Pa_s = 0.7e-3;
  p.density_kg_m3 = 994.0;
  p.expansion_1_K = 3.2e-4;
  p.reference_temperature_K = 308.0;
  return p;
}

/// Nodal interpolant of a vector field in the velocity layout (u_x | u_y | u_z on the dofs of V).
inline Eigen::VectorXd interpolate_velocity(const fem::FESpace& V, const fem::VectorFunction& u) {
  const int n = V.n_dofs();
  Eigen::VectorXd out(3 * n);
  for (int d = 0; d < n; ++d) {
    const Eigen::Vector3d v = u(V.dof_coordinates()[d]);
    for (int i = 0; i < 3; ++i) out(i * n + d) = v(i);
  }
  return out;
}

inline Eigen::Vector3d centroid(const mesh::Mesh& m, int c) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int v : m.cells[c]) x += 0.25 * m.vertices[v];
  return x;
}

/// Re-tags the cells whose centroid satisfies inside() as region `tag` (named `name`).
inline void add_region(mesh::Mesh& m, int tag, const std::string& name,
                       const std::function<bool(const Eigen::Vector3d&)>& inside) {
  for (int c = 0; c < m.n_cells(); ++c)
    if (inside(centroid(m, c))) m.cell_region[c] = tag;
  m.regions.push_back({name, tag});
}

/// Adds, with tag `tag`, every cell face lying in the plane x_axis = value that
/// belongs to a cell with centroid below the plane (each interface triangle once).
inline void add_plane_interface(mesh::Mesh& m, int tag, const std::string& name, int axis, double value) {
  const double tol = 1e-9 * (std::abs(value) + 1e-3);
  for (int c = 0; c < m.n_cells(); ++c) {
    if (centroid(m, c)(axis) > value) continue;
    const auto& t = m.cells[c];
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> tri;
      for (int a = 0, k = 0; a < 4; ++a)
        if (a != skip) tri[k++] = t[a];
      bool on = true;
      for (int v : tri) on = on && std::abs(m.vertices[v](axis) - value) < tol;
      if (!on) continue;
      m.faces.push_back(tri);
      m.face_tag.push_back(tag);
    }
  }
  m.boundaries.push_back({name, tag});
}

/// L2 norm of the error of a velocity field against an exact vector function.
inline double velocity_l2_error(const fem::FESpace& space, const Eigen::VectorXd& u, const fem::VectorFunction& exact) {
  double e2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double e = fem::l2_error(space, velocity_component(space, u, i),
                                   [&](const Eigen::Vector3d& x) { return exact(x)(i); });
    e2 += e * e;
  }
  return std::sqrt(e2);
}

/// Largest nodal difference of a velocity field to an exact function [m/s].
inline double velocity_max_nodal_error(const fem::FESpace& space, const Eigen::VectorXd& u,
                                       const fem::VectorFunction& exact) {
  const int n = space.n_dofs();
  double e = 0.0;
  for (int d = 0; d < n; ++d) {
    const Eigen::Vector3d ex = exact(space.dof_coordinates()[d]);
    for (int i = 0; i < 3; ++i) e = std::max(e, std::abs(u(i * n + d) - ex(i)));
  }
  return e;
}

/// Largest nodal difference of a scalar field to an exact function.
inline double scalar_max_nodal_error(const fem::FESpace& space, const Eigen::VectorXd& p,
                                     const fem::ScalarFunction& exact) {
  double e = 0.0;
  for (int d = 0; d < space.n_dofs(); ++d) e = std::max(e, std::abs(p(d) - exact(space.dof_coordinates()[d])));
  return e;
}

/// Scientific notation for RecordProperty (std::to_string prints 1e-12 as 0.000000).
inline std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

/// Relative Euclidean difference ||a - b|| / ||b||.
inline double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / b.norm();
}

}  // namespace aqueous::physics::test
