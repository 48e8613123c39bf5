// Steady heat, eq. (3): -div(k grad T) = 0 with Dirichlet walls (see heat.hpp).
#include "aqueous/physics/heat.hpp"

#include "aqueous/fem/assembly.hpp"
#include "aqueous/fem/dirichlet.hpp"
#include "aqueous/fem/norms.hpp"
#include "aqueous/la/sparse_solver.hpp"

namespace aqueous::physics {

HeatSolution solve_heat(const fem::FESpace& space, const scenario::ThermalParams& thermal) {
  const auto& mesh = space.mesh();
  const int cornea = mesh.boundary_tag("cornea");
  const std::vector<int> other_walls = {mesh.boundary_tag("iris"), mesh.boundary_tag("lens"),
                                        mesh.boundary_tag("ciliary_inlet"), mesh.boundary_tag("tm_outlet")};

  // eq. (3): int k grad T . grad v dx = 0 (one conductivity over every fluid region)
  Eigen::SparseMatrix<double> A = fem::assemble_stiffness(space, fem::TagCoefficient(thermal.conductivity_W_m_K));
  Eigen::VectorXd b = Eigen::VectorXd::Zero(space.n_dofs());

  // Dirichlet data: the other walls first, then the cornea, so that the nodes
  // shared by cornea and outlet take the corneal value (docs/model.md A8).
  Eigen::VectorXd T = Eigen::VectorXd::Zero(space.n_dofs());
  const std::vector<int> wall_dofs = fem::dirichlet_dofs(space, other_walls);
  const std::vector<int> cornea_dofs = fem::dirichlet_dofs(space, {cornea});
  for (int d : wall_dofs) T[d] = thermal.wall_temperature_K;
  for (int d : cornea_dofs) T[d] = thermal.cornea_temperature_K;
  const std::vector<int> all_walls = fem::dirichlet_dofs(space, [&] {
    auto tags = other_walls;
    tags.push_back(cornea);
    return tags;
  }());

  fem::apply_dirichlet(A, b, all_walls, T);
  const la::SpdSolver solver(A);
  T = solver.solve(b);

  HeatSolution s;
  s.n_dofs = space.n_dofs();
  s.n_wall_dofs = static_cast<int>(all_walls.size());
  s.min_temperature_K = T.minCoeff();
  s.max_temperature_K = T.maxCoeff();
  const int ac = mesh.region_tag("anterior_chamber");
  s.ac_mean_temperature_K = fem::integrate(space, T, ac) / fem::volume(mesh, ac);
  s.temperature_K = std::move(T);
  return s;
}

}  // namespace aqueous::physics
