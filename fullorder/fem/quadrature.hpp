#pragma once
// Quadrature rules on the reference triangle and the reference tetrahedron.
//
// Reference cells (points are returned in these reference coordinates):
//   triangle     (0,0), (1,0), (0,1)                     area   1/2
//   tetrahedron  (0,0,0), (1,0,0), (0,1,0), (0,0,1)      volume 1/6
// Barycentric coordinates are lambda_0 = 1 - sum(xi), lambda_i = xi_(i-1).
//
// All rules have positive weights and interior points. Degrees 1, 2 and the
// symmetric rules (triangle 4/5/6/8, tetrahedron 5/6) are classical fully
// symmetric rules (Dunavant 1985, Radon 1948, Keast 1986, Walkington 2000) with
// parameters refined to double precision by tools/symmetric_rules.py; every
// other degree uses the collapsed Gauss-Jacobi conical product (Stroud 1971),
// exact for any degree, with ceil((degree+1)/2)^dim points.
#include <Eigen/Core>

#include <vector>

namespace aqueous::fem {

/// Points and weights on the reference triangle (reference coordinates).
struct TriangleRule {
  std::vector<Eigen::Vector2d> points;  ///< reference coordinates (xi, eta)
  std::vector<double> weights;          ///< sum to 1/2
  int degree = 0;                       ///< polynomial degree integrated exactly
  int n_points() const { return static_cast<int>(weights.size()); }
};

/// Points and weights on the reference tetrahedron (reference coordinates).
struct TetRule {
  std::vector<Eigen::Vector3d> points;  ///< reference coordinates (xi, eta, zeta)
  std::vector<double> weights;          ///< sum to 1/6
  int degree = 0;                       ///< polynomial degree integrated exactly
  int n_points() const { return static_cast<int>(weights.size()); }
};

/// Cheapest rule of this library exact for polynomials of total degree <= degree.
/// @param[in] degree  required exactness, >= 0 (0 and 1 give the centroid rule)
/// @throws InputError if degree < 0 or degree > 30
TriangleRule triangle_quadrature(int degree);

/// Cheapest rule of this library exact for polynomials of total degree <= degree.
/// @param[in] degree  required exactness, >= 0 (0 and 1 give the centroid rule)
/// @throws InputError if degree < 0 or degree > 30
TetRule tet_quadrature(int degree);

/// Collapsed Gauss-Jacobi product rule on the triangle with n points per
/// direction (n^2 points, exact to degree 2n-1). Exposed for tests.
TriangleRule triangle_conical_rule(int n_per_direction);

/// Collapsed Gauss-Jacobi product rule on the tetrahedron with n points per
/// direction (n^3 points, exact to degree 2n-1). Exposed for tests.
TetRule tet_conical_rule(int n_per_direction);

/// Gauss-Jacobi rule on [0,1] for the weight (1-t)^alpha, n points
/// (Golub-Welsch). Exact for polynomials of degree 2n-1 times the weight.
/// @param[out] points, weights  resized to n
void gauss_jacobi_01(int n, int alpha, std::vector<double>& points, std::vector<double>& weights);

}  // namespace aqueous::fem
