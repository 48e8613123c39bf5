#pragma once
// Shared set-up of the transport tests: box meshes, P2 velocity fields.
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/mesh/box_mesh.hpp"
#include "aqueous/mesh/mesh.hpp"

#include <Eigen/Core>

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>

namespace aqueous::test {

/// A mesh with a P1/P2 concentration space and a P2 velocity space.
struct TransportBox {
  mesh::Mesh mesh;
  std::unique_ptr<fem::FESpace> space;
  std::unique_ptr<fem::FESpace> velocity_space;

  TransportBox(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, int n, int degree)
      : mesh(mesh::box_mesh(lower, upper, n, n, n)) {
    space = std::make_unique<fem::FESpace>(mesh, degree);
    velocity_space = std::make_unique<fem::FESpace>(mesh, 2);
  }
  TransportBox(const TransportBox&) = delete;

  /// Nodal P2 interpolant of a velocity field, blocks u_x | u_y | u_z.
  Eigen::VectorXd velocity(const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& u) const {
    const int n = velocity_space->n_dofs();
    Eigen::VectorXd v(3 * n);
    const auto& x = velocity_space->dof_coordinates();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d ui = u(x[i]);
      v(i) = ui.x();
      v(n + i) = ui.y();
      v(2 * n + i) = ui.z();
    }
    return v;
  }
};

/// Cellular flow on [0,1]^3: solenoidal, u.n = 0 on every face of the unit cube.
inline Eigen::Vector3d cellular_flow(const Eigen::Vector3d& x, double speed) {
  const double pi = std::numbers::pi;
  return speed * Eigen::Vector3d(std::sin(pi * x.x()) * std::cos(pi * x.y()),
                                 -std::cos(pi * x.x()) * std::sin(pi * x.y()), 0.0);
}

}  // namespace aqueous::test
