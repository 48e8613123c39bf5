#pragma once
// P1 and P2 Lagrange shape functions on the reference triangle and tetrahedron.
//
// Reference cells and coordinates as in fem/quadrature.hpp. Barycentric
// coordinates lambda_0 = 1 - sum(xi), lambda_i = xi_(i-1). Shape functions:
//   P1: phi_i = lambda_i                                   (vertex i)
//   P2: phi_i = lambda_i (2 lambda_i - 1)                  (vertex i)
//       phi_(n_vertices + e) = 4 lambda_a lambda_b         (edge e = (a, b))
// Local node order: vertices first, then edge midpoints in the VTK order
//   triangle     edges (0,1), (1,2), (0,2)                     (VTK_QUADRATIC_TRIANGLE)
//   tetrahedron  edges (0,1), (1,2), (0,2), (0,3), (1,3), (2,3)   (VTK_QUADRATIC_TETRA)
// so the trace of the tetrahedral P2 basis on a face is the triangle P2 basis.
#include <Eigen/Core>

#include <array>
#include <vector>

namespace aqueous::fem {

/// Local edges of the reference triangle, in the P2 node order.
inline constexpr std::array<std::array<int, 2>, 3> kTriangleEdges{{{0, 1}, {1, 2}, {0, 2}}};
/// Local edges of the reference tetrahedron, in the P2 node order.
inline constexpr std::array<std::array<int, 2>, 6> kTetEdges{{{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}}};

/// Shape-function values, one row per function (4 or 10 for P1 / P2 on a tet).
using ShapeValues = Eigen::VectorXd;
/// Reference gradients of a tetrahedral basis: row i = d phi_i / d xi.
using TetShapeGradients = Eigen::Matrix<double, Eigen::Dynamic, 3>;
/// Reference gradients of a triangular basis: row i = d phi_i / d xi.
using TriangleShapeGradients = Eigen::Matrix<double, Eigen::Dynamic, 2>;

/// Number of P-degree Lagrange nodes on a tetrahedron (4 or 10).
/// @throws InputError unless degree is 1 or 2 (also for the functions below)
int n_tet_nodes(int degree);
/// Number of P-degree Lagrange nodes on a triangle (3 or 6).
int n_triangle_nodes(int degree);

/// Shape-function values at reference point xi of the tetrahedron.
ShapeValues tet_shape_values(int degree, const Eigen::Vector3d& xi);
/// Reference gradients at xi of the tetrahedron (n_tet_nodes x 3).
TetShapeGradients tet_shape_gradients(int degree, const Eigen::Vector3d& xi);
/// Reference coordinates of the tetrahedron's nodes, in local node order.
std::vector<Eigen::Vector3d> tet_reference_nodes(int degree);

/// Shape-function values at reference point xi of the triangle.
ShapeValues triangle_shape_values(int degree, const Eigen::Vector2d& xi);
/// Reference gradients at xi of the triangle (n_triangle_nodes x 2).
TriangleShapeGradients triangle_shape_gradients(int degree, const Eigen::Vector2d& xi);
/// Reference coordinates of the triangle's nodes, in local node order.
std::vector<Eigen::Vector2d> triangle_reference_nodes(int degree);

}  // namespace aqueous::fem
