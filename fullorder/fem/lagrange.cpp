// P1/P2 Lagrange bases on the reference simplices, written once in
// barycentric form for dimension 2 and 3.
#include "aqueous/fem/lagrange.hpp"

#include "aqueous/common/error.hpp"

#include <span>
#include <string>

namespace aqueous::fem {
namespace {

void check_degree(int degree) {
  if (degree != 1 && degree != 2)
    throw InputError("Lagrange degree " + std::to_string(degree) + " not supported (use 1 or 2)");
}

/// Values on a simplex of dimension D (D+1 vertices) with the given edge list.
template <int D>
Eigen::VectorXd simplex_values(int degree, const Eigen::Matrix<double, D, 1>& xi,
                               std::span<const std::array<int, 2>> edges) {
  check_degree(degree);
  Eigen::Matrix<double, D + 1, 1> lam;
  lam(0) = 1.0 - xi.sum();
  lam.template tail<D>() = xi;
  if (degree == 1) return lam;
  Eigen::VectorXd phi(D + 1 + static_cast<int>(edges.size()));
  for (int i = 0; i <= D; ++i) phi(i) = lam(i) * (2.0 * lam(i) - 1.0);
  for (std::size_t e = 0; e < edges.size(); ++e) phi(D + 1 + e) = 4.0 * lam(edges[e][0]) * lam(edges[e][1]);
  return phi;
}

template <int D>
Eigen::Matrix<double, Eigen::Dynamic, D> simplex_gradients(int degree, const Eigen::Matrix<double, D, 1>& xi,
                                                           std::span<const std::array<int, 2>> edges) {
  check_degree(degree);
  Eigen::Matrix<double, D + 1, 1> lam;
  lam(0) = 1.0 - xi.sum();
  lam.template tail<D>() = xi;
  // grad lambda_0 = -(1,..,1), grad lambda_i = e_(i-1)
  Eigen::Matrix<double, D + 1, D> dlam;
  dlam.row(0).setConstant(-1.0);
  dlam.template bottomRows<D>().setIdentity();
  if (degree == 1) return dlam;
  Eigen::Matrix<double, Eigen::Dynamic, D> g(D + 1 + static_cast<int>(edges.size()), D);
  for (int i = 0; i <= D; ++i) g.row(i) = (4.0 * lam(i) - 1.0) * dlam.row(i);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const int a = edges[e][0], b = edges[e][1];
    g.row(D + 1 + e) = 4.0 * (lam(a) * dlam.row(b) + lam(b) * dlam.row(a));
  }
  return g;
}

}  // namespace

int n_tet_nodes(int degree) {
  check_degree(degree);
  return degree == 1 ? 4 : 10;
}

int n_triangle_nodes(int degree) {
  check_degree(degree);
  return degree == 1 ? 3 : 6;
}

ShapeValues tet_shape_values(int degree, const Eigen::Vector3d& xi) {
  return simplex_values<3>(degree, xi, kTetEdges);
}

TetShapeGradients tet_shape_gradients(int degree, const Eigen::Vector3d& xi) {
  return simplex_gradients<3>(degree, xi, kTetEdges);
}

ShapeValues triangle_shape_values(int degree, const Eigen::Vector2d& xi) {
  return simplex_values<2>(degree, xi, kTriangleEdges);
}

TriangleShapeGradients triangle_shape_gradients(int degree, const Eigen::Vector2d& xi) {
  return simplex_gradients<2>(degree, xi, kTriangleEdges);
}

std::vector<Eigen::Vector3d> tet_reference_nodes(int degree) {
  check_degree(degree);
  std::vector<Eigen::Vector3d> v{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  if (degree == 2)
    for (const auto& e : kTetEdges) v.push_back(0.5 * (v[e[0]] + v[e[1]]));
  return v;
}

std::vector<Eigen::Vector2d> triangle_reference_nodes(int degree) {
  check_degree(degree);
  std::vector<Eigen::Vector2d> v{{0, 0}, {1, 0}, {0, 1}};
  if (degree == 2)
    for (const auto& e : kTriangleEdges) v.push_back(0.5 * (v[e[0]] + v[e[1]]));
  return v;
}

}  // namespace aqueous::fem
