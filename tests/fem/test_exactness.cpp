// Exactness: P1 reproduces linears, P2 quadratics (interpolation and Poisson
// solutions), on a box mesh with randomly perturbed interior vertices.
#include "fem_test_utils.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/fem/norms.hpp"

#include <gtest/gtest.h>

namespace aqueous::fem {
namespace {

// Full quadratic with every monomial of degree <= 2.
double quadratic(const Eigen::Vector3d& x) {
  return 1.0 + 2 * x(0) - x(1) + 0.5 * x(2) + 3 * x(0) * x(0) - 2 * x(1) * x(1) + x(2) * x(2) + x(0) * x(1) -
         4 * x(1) * x(2) + 2.5 * x(0) * x(2);
}
Eigen::Vector3d quadratic_gradient(const Eigen::Vector3d& x) {
  return {2 + 6 * x(0) + x(1) + 2.5 * x(2), -1 - 4 * x(1) + x(0) - 4 * x(2), 0.5 + 2 * x(2) - 4 * x(1) + 2.5 * x(0)};
}
// Laplacian of quadratic(): 6 - 4 + 2 = 4.
constexpr double kQuadraticLaplacian = 4.0;

TEST(Exactness, P2InterpolatesQuadraticExactly) {
  const mesh::Mesh m = test::perturbed_box_mesh(4, 0.2, 7);
  for (int c = 0; c < m.n_cells(); ++c) ASSERT_GT(m.cell_volume(c), 0.0);
  const FESpace p2(m, 2);
  const Eigen::VectorXd u = interpolate(p2, quadratic);
  const double norm = l2_norm(p2, u);
  const double l2 = l2_error(p2, u, quadratic) / norm;
  const double h1 = h1_seminorm_error(p2, u, quadratic_gradient) / h1_seminorm(p2, u);
  EXPECT_NEAR(l2, 0.0, 1e-12);
  EXPECT_NEAR(h1, 0.0, 1e-12);
  // ... while P1 does not (sanity check that the errors can be non-zero).
  const FESpace p1(m, 1);
  EXPECT_GT(l2_error(p1, interpolate(p1, quadratic), quadratic) / norm, 1e-3);
}

TEST(Exactness, P2PoissonReproducesQuadratic) {
  const mesh::Mesh m = test::perturbed_box_mesh(4, 0.2, 11);
  const FESpace p2(m, 2);
  test::PoissonData data;
  data.f = [](const Eigen::Vector3d&) { return -kQuadraticLaplacian; };
  data.dirichlet = quadratic;
  data.dirichlet_tags = {1, 2, 3, 4, 5, 6};
  const Eigen::VectorXd u = test::solve_poisson(p2, data);
  EXPECT_NEAR((u - interpolate(p2, quadratic)).cwiseAbs().maxCoeff(), 0.0, 1e-10);
  EXPECT_NEAR(l2_error(p2, u, quadratic) / l2_norm(p2, u), 0.0, 1e-10);
}

TEST(Exactness, P2PoissonWithNeumannAndRobinReproducesQuadratic) {
  const mesh::Mesh m = test::perturbed_box_mesh(3, 0.2, 5);
  const FESpace p2(m, 2);
  const double alpha = 3.0;
  test::PoissonData data;
  data.f = [](const Eigen::Vector3d&) { return -kQuadraticLaplacian; };
  data.dirichlet = quadratic;
  data.dirichlet_tags = {3, 4, 5, 6};
  data.neumann_tags = {1};  // xmin, n = -e_x
  data.g_neumann = [](const Eigen::Vector3d& x) { return -quadratic_gradient(x)(0); };
  data.robin_tags = {2};  // xmax, n = +e_x
  data.alpha = alpha;
  data.g_robin = [&](const Eigen::Vector3d& x) { return quadratic_gradient(x)(0) + alpha * quadratic(x); };
  const Eigen::VectorXd u = test::solve_poisson(p2, data);
  EXPECT_NEAR((u - interpolate(p2, quadratic)).cwiseAbs().maxCoeff(), 0.0, 1e-10);
}

TEST(Exactness, P1PoissonReproducesLinear) {
  const mesh::Mesh m = test::perturbed_box_mesh(5, 0.2, 3);
  const FESpace p1(m, 1);
  auto linear = [](const Eigen::Vector3d& x) { return 0.3 + x(0) - 2 * x(1) + 0.7 * x(2); };
  test::PoissonData data;
  data.f = [](const Eigen::Vector3d&) { return 0.0; };
  data.dirichlet = linear;
  data.dirichlet_tags = {1, 2, 3, 4, 5, 6};
  const Eigen::VectorXd u = test::solve_poisson(p1, data);
  EXPECT_NEAR((u - interpolate(p1, linear)).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(Exactness, MassAndStiffnessIdentities) {
  const mesh::Mesh m = test::perturbed_box_mesh(3, 0.2, 13);
  for (int p : {1, 2}) {
    const FESpace space(m, p);
    const SparseMatrix M = assemble_mass(space, 2.0);
    const SparseMatrix K = assemble_stiffness(space, 1.5);
    const Eigen::VectorXd one = Eigen::VectorXd::Ones(space.n_dofs());
    EXPECT_NEAR(one.dot(M * one), 2.0, 1e-13);           // int 2 dx over the unit cube
    EXPECT_NEAR((K * one).cwiseAbs().maxCoeff(), 0.0, 1e-12);  // constants in the kernel
    EXPECT_NEAR((SparseMatrix(K.transpose()) - K).norm(), 0.0, 1e-12);
    // Energy of a linear field: 1.5 |grad u|^2 * volume.
    const Eigen::VectorXd lin = interpolate(space, [](const Eigen::Vector3d& x) { return x(0) + 2 * x(1); });
    EXPECT_NEAR(lin.dot(K * lin), 1.5 * 5.0, 1e-11);
  }
}

TEST(Exactness, RegionCoefficientsAndSubsets) {
  mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {1, 1, 1}, 4, 4, 4);
  // Region 2 = cells with centroid x > 0.5 (exactly half the cube).
  m.regions.push_back({"right", 2});
  for (int c = 0; c < m.n_cells(); ++c) {
    double xc = 0;
    for (int v : m.cells[c]) xc += m.vertices[v](0) / 4;
    if (xc > 0.5) m.cell_region[c] = 2;
  }
  const FESpace p2(m, 2);
  const SparseMatrix M = assemble_mass(p2, TagCoefficient({{1, 1.0}, {2, 10.0}}));
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(p2.n_dofs());
  EXPECT_NEAR(one.dot(M * one), 0.5 * 1.0 + 0.5 * 10.0, 1e-12);
  const Eigen::VectorXd b = assemble_load(p2, [](const Eigen::Vector3d& x) { return x(0); }, {2});
  EXPECT_NEAR(b.sum(), 0.375, 1e-13);  // int_{x>1/2} x dx
  EXPECT_THROW(assemble_mass(p2, TagCoefficient({{1, 1.0}})), InputError);
}

}  // namespace
}  // namespace aqueous::fem
