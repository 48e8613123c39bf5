// Manufactured-solution convergence of -Laplace(u) = f on the unit cube:
// P1 -> L2 order 2, H1 order 1; P2 -> L2 order 3, H1 order 2. Orders from the
// two finest meshes. Second case: Neumann on xmin, Robin on xmax, Dirichlet
// elsewhere, so the boundary terms (4), (5) of assembly.hpp are verified.
#include "fem_test_utils.hpp"

#include "aqueous/fem/norms.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace aqueous::fem {
namespace {

const double kPi = std::acos(-1.0);

// u = sin(pi x) sin(pi y) sin(pi z) + x y^2 + exp(z)/2 (no symmetry).
double exact(const Eigen::Vector3d& x) {
  return std::sin(kPi * x(0)) * std::sin(kPi * x(1)) * std::sin(kPi * x(2)) + x(0) * x(1) * x(1) +
         0.5 * std::exp(x(2));
}
Eigen::Vector3d exact_gradient(const Eigen::Vector3d& x) {
  const double sx = std::sin(kPi * x(0)), sy = std::sin(kPi * x(1)), sz = std::sin(kPi * x(2));
  const double cx = std::cos(kPi * x(0)), cy = std::cos(kPi * x(1)), cz = std::cos(kPi * x(2));
  return {kPi * cx * sy * sz + x(1) * x(1), kPi * sx * cy * sz + 2 * x(0) * x(1), kPi * sx * sy * cz + 0.5 * std::exp(x(2))};
}
double source(const Eigen::Vector3d& x) {
  return 3 * kPi * kPi * std::sin(kPi * x(0)) * std::sin(kPi * x(1)) * std::sin(kPi * x(2)) - 2 * x(0) -
         0.5 * std::exp(x(2));
}

struct Errors {
  double l2, h1;
};

Errors run(int degree, int n, const test::PoissonData& data) {
  const mesh::Mesh m = mesh::box_mesh({0, 0, 0}, {1, 1, 1}, n, n, n);
  const FESpace space(m, degree);
  const Eigen::VectorXd u = test::solve_poisson(space, data);
  const Errors e{l2_error(space, u, exact), h1_seminorm_error(space, u, exact_gradient)};
  std::printf("  P%d n=%2d dofs=%6d  L2 error %.4e  H1 error %.4e\n", degree, n, space.n_dofs(), e.l2, e.h1);
  return e;
}

void expect_orders(int degree, const std::vector<int>& sizes, const test::PoissonData& data) {
  std::vector<Errors> errors;
  for (int n : sizes) errors.push_back(run(degree, n, data));
  const std::size_t k = errors.size() - 1;
  const double ratio = static_cast<double>(sizes[k]) / sizes[k - 1];
  const double l2_order = std::log(errors[k - 1].l2 / errors[k].l2) / std::log(ratio);
  const double h1_order = std::log(errors[k - 1].h1 / errors[k].h1) / std::log(ratio);
  std::printf("  P%d observed orders: L2 %.3f  H1 %.3f\n", degree, l2_order, h1_order);
  EXPECT_NEAR(l2_order, degree + 1.0, 0.2);
  EXPECT_NEAR(h1_order, degree, 0.2);
}

test::PoissonData dirichlet_problem() {
  test::PoissonData d;
  d.f = source;
  d.dirichlet = exact;
  d.dirichlet_tags = {1, 2, 3, 4, 5, 6};
  return d;
}

test::PoissonData robin_problem() {
  const double alpha = 2.0;
  test::PoissonData d;
  d.f = source;
  d.dirichlet = exact;
  d.dirichlet_tags = {3, 4, 5, 6};
  d.neumann_tags = {1};  // xmin: grad u . n = -u_x
  d.g_neumann = [](const Eigen::Vector3d& x) { return -exact_gradient(x)(0); };
  d.robin_tags = {2};  // xmax: u_x + alpha u
  d.alpha = alpha;
  d.g_robin = [alpha](const Eigen::Vector3d& x) { return exact_gradient(x)(0) + alpha * exact(x); };
  return d;
}

TEST(Convergence, P1Dirichlet) { expect_orders(1, {4, 8, 16, 32}, dirichlet_problem()); }
TEST(Convergence, P2Dirichlet) { expect_orders(2, {4, 8, 16}, dirichlet_problem()); }
TEST(Convergence, P1NeumannRobin) { expect_orders(1, {8, 16, 32}, robin_problem()); }
TEST(Convergence, P2NeumannRobin) { expect_orders(2, {4, 8, 16}, robin_problem()); }

}  // namespace
}  // namespace aqueous::fem
