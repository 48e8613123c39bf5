#pragma once
// A ball for the rotating-container tests: the cube [-1, 1]^3 of box_mesh mapped onto
// the ball of radius a, each face onto the sphere (straight-sided tetrahedra, so the
// boundary is a polyhedron: an O(h^2) geometry error). Face tags 1..6 as box_mesh.
#include "aqueous/mesh/box_mesh.hpp"

#include <cmath>

namespace aqueous::test {

inline mesh::Mesh ball_mesh(int n, double radius_m) {
  mesh::Mesh m = mesh::box_mesh({-1, -1, -1}, {1, 1, 1}, n, n, n);
  for (auto& v : m.vertices) {
    const double x = v.x(), y = v.y(), z = v.z();
    v = radius_m * Eigen::Vector3d(x * std::sqrt(1 - y * y / 2 - z * z / 2 + y * y * z * z / 3),
                                   y * std::sqrt(1 - z * z / 2 - x * x / 2 + z * z * x * x / 3),
                                   z * std::sqrt(1 - x * x / 2 - y * y / 2 + x * x * y * y / 3));
  }
  return m;
}

}  // namespace aqueous::test
