#pragma once
// Helpers shared by the fem tests: perturbed box meshes and a Poisson solve.
#include "aqueous/fem/assembly.hpp"
#include "aqueous/fem/dirichlet.hpp"
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/la/sparse_solver.hpp"
#include "aqueous/mesh/box_mesh.hpp"

#include <random>
#include <vector>

namespace aqueous::fem::test {

/// Unit-cube box mesh with every interior vertex moved randomly by up to
/// `fraction` of the cell size per coordinate (cells stay affine and valid).
inline mesh::Mesh perturbed_box_mesh(int n, double fraction, unsigned seed) {
  mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {1, 1, 1}, n, n, n);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-fraction / n, fraction / n);
  for (auto& x : m.vertices) {
    const bool interior = (x.array() > 1e-12).all() && (x.array() < 1.0 - 1e-12).all();
    if (interior) x += Eigen::Vector3d(d(rng), d(rng), d(rng));
  }
  return m;
}

/// Boundary data of a Poisson problem -div grad u = f.
struct PoissonData {
  ScalarFunction f;
  ScalarFunction dirichlet;          ///< u on dirichlet_tags
  std::vector<int> dirichlet_tags;
  std::vector<int> neumann_tags;     ///< grad u . n = g_neumann
  ScalarFunction g_neumann;
  std::vector<int> robin_tags;       ///< grad u . n + alpha u = g_robin
  double alpha = 0.0;
  ScalarFunction g_robin;
};

/// Assembles and solves with SpdSolver; returns the coefficients.
inline Eigen::VectorXd solve_poisson(const FESpace& space, const PoissonData& data) {
  SparseMatrix A = assemble_stiffness(space, 1.0);
  Eigen::VectorXd b = assemble_load(space, data.f);
  if (!data.neumann_tags.empty()) b += assemble_boundary_load(space, data.neumann_tags, data.g_neumann);
  if (!data.robin_tags.empty()) {
    A += assemble_boundary_mass(space, data.robin_tags, data.alpha);
    b += assemble_boundary_load(space, data.robin_tags, data.g_robin);
  }
  const std::vector<int> fixed = dirichlet_dofs(space, data.dirichlet_tags);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(space.n_dofs());
  interpolate_at(space, fixed, data.dirichlet, u);
  apply_dirichlet(A, b, fixed, u);
  return la::SpdSolver(A).solve(b);
}

}  // namespace aqueous::fem::test
