// Quadrature rules on the reference triangle and tetrahedron: symmetric
// positive-weight tables and the collapsed Gauss-Jacobi conical product.
#include "aqueous/fem/quadrature.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <span>
#include <string>

namespace aqueous::fem {
namespace {

/// Symmetry orbits in barycentric coordinates (a, b are the orbit parameters).
enum class Orbit {
  S3,    ///< triangle centroid
  S21,   ///< (a, a, 1-2a), 3 points
  S111,  ///< (a, b, 1-a-b), 6 points
  S4,    ///< tetrahedron centroid
  S31,   ///< (a, a, a, 1-3a), 4 points
  S22,   ///< (a, a, 1/2-a, 1/2-a), 6 points
  S211,  ///< (a, a, b, 1-2a-b), 12 points
};

struct OrbitEntry {
  Orbit orbit;
  std::array<double, 2> param;
  double weight;  ///< weight of each point of the orbit
};

// Tables printed by tools/symmetric_rules.py (weights sum to the reference measure).
// Dunavant (1985) degree 4, 6 points.
constexpr OrbitEntry kTriangle6Deg4[] = {
    {Orbit::S21, {0.44594849091596488632, 0.0}, 0.11169079483900573285},
    {Orbit::S21, {0.09157621350977074346, 0.0}, 0.054975871827660933819},
};
// Dunavant (1985) degree 6, 12 points.
constexpr OrbitEntry kTriangle12Deg6[] = {
    {Orbit::S21, {0.24928674517091042129, 0.0}, 0.058393137863189683013},
    {Orbit::S21, {0.06308901449150222834, 0.0}, 0.02542245318510340846},
    {Orbit::S111, {0.053145049844816947353, 0.31035245103378440542}, 0.041425537809186787597},
};
// Dunavant (1985) degree 8, 16 points.
constexpr OrbitEntry kTriangle16Deg8[] = {
    {Orbit::S3, {0.0, 0.0}, 0.072157803838893584126},
    {Orbit::S21, {0.45929258829272315603, 0.0}, 0.047545817133642312397},
    {Orbit::S21, {0.17056930775176020662, 0.0}, 0.051608685267359125141},
    {Orbit::S21, {0.050547228317030975458, 0.0}, 0.016229248811599040155},
    {Orbit::S111, {0.0083947774099576053372, 0.26311282963463811342}, 0.013615157087217497132},
};
// Walkington (2000) / Keast degree 5, 14 points.
constexpr OrbitEntry kTet14Deg5[] = {
    {Orbit::S31, {0.092735250310891226402, 0.0}, 0.012248840519393658257},
    {Orbit::S31, {0.3108859192633006098, 0.0}, 0.0187813209530026418},
    {Orbit::S22, {0.045503704125649649492, 0.0}, 0.007091003462846911073},
};
// Keast (1986) degree 6, 24 points.
constexpr OrbitEntry kTet24Deg6[] = {
    {Orbit::S31, {0.21460287125915202929, 0.0}, 0.0066537917096945820166},
    {Orbit::S31, {0.040673958534611353116, 0.0}, 0.0016795351758867738247},
    {Orbit::S31, {0.32233789014227551034, 0.0}, 0.0092261969239424536825},
    {Orbit::S211, {0.063661001875017525299, 0.26967233145831580803}, 0.0080357142857142857143},
};

/// Distinct permutations of a barycentric base point (at most 24).
template <int N>
std::vector<std::array<double, N>> permutations(std::array<double, N> base) {
  std::vector<std::array<double, N>> out;
  std::array<int, N> idx;
  for (int i = 0; i < N; ++i) idx[i] = i;
  do {
    std::array<double, N> p;
    for (int i = 0; i < N; ++i) p[i] = base[idx[i]];
    bool seen = false;
    for (const auto& q : out) {
      bool same = true;
      for (int i = 0; i < N; ++i) same = same && std::abs(p[i] - q[i]) < 1e-15;
      seen = seen || same;
    }
    if (!seen) out.push_back(p);
  } while (std::next_permutation(idx.begin(), idx.end()));
  return out;
}

TriangleRule expand_triangle(std::span<const OrbitEntry> table, int degree) {
  TriangleRule rule;
  rule.degree = degree;
  for (const auto& e : table) {
    const double a = e.param[0], b = e.param[1];
    std::array<double, 3> base{};
    switch (e.orbit) {
      case Orbit::S3: base = {1.0 / 3, 1.0 / 3, 1.0 / 3}; break;
      case Orbit::S21: base = {a, a, 1 - 2 * a}; break;
      case Orbit::S111: base = {a, b, 1 - a - b}; break;
      default: assert(false);
    }
    for (const auto& p : permutations<3>(base)) {
      rule.points.emplace_back(p[1], p[2]);
      rule.weights.push_back(e.weight);
    }
  }
  return rule;
}

TetRule expand_tet(std::span<const OrbitEntry> table, int degree) {
  TetRule rule;
  rule.degree = degree;
  for (const auto& e : table) {
    const double a = e.param[0], b = e.param[1];
    std::array<double, 4> base{};
    switch (e.orbit) {
      case Orbit::S4: base = {0.25, 0.25, 0.25, 0.25}; break;
      case Orbit::S31: base = {a, a, a, 1 - 3 * a}; break;
      case Orbit::S22: base = {a, a, 0.5 - a, 0.5 - a}; break;
      case Orbit::S211: base = {a, a, b, 1 - 2 * a - b}; break;
      default: assert(false);
    }
    for (const auto& p : permutations<4>(base)) {
      rule.points.emplace_back(p[1], p[2], p[3]);
      rule.weights.push_back(e.weight);
    }
  }
  return rule;
}

void check_degree(int degree) {
  if (degree < 0 || degree > 30)
    throw InputError("quadrature degree " + std::to_string(degree) + " outside the supported range 0..30");
}

}  // namespace

void gauss_jacobi_01(int n, int alpha, std::vector<double>& points, std::vector<double>& weights) {
  assert(n >= 1 && alpha >= 0);
  // Jacobi matrix of P_k^(alpha, 0) on [-1, 1] (Golub & Welsch 1969).
  const double a = alpha, b = 0.0;
  Eigen::VectorXd diag(n), sub(std::max(n - 1, 1));
  for (int k = 0; k < n; ++k) {
    const double s = 2.0 * k + a + b;
    diag(k) = (s == 0.0) ? (b - a) / (a + b + 2.0) : (b * b - a * a) / (s * (s + 2.0));
  }
  for (int k = 1; k < n; ++k) {
    const double s = 2.0 * k + a + b;
    sub(k - 1) = std::sqrt(4.0 * k * (k + a) * (k + b) * (k + a + b) / (s * s * (s + 1.0) * (s - 1.0)));
  }
  Eigen::MatrixXd jacobi = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) jacobi(k, k) = diag(k);
  for (int k = 0; k + 1 < n; ++k) jacobi(k, k + 1) = jacobi(k + 1, k) = sub(k);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jacobi);
  // Total mass of (1-t)^alpha on [0,1] is 1/(alpha+1).
  const double mass = 1.0 / (a + 1.0);
  points.resize(n);
  weights.resize(n);
  for (int k = 0; k < n; ++k) {
    points[k] = 0.5 * (1.0 + eig.eigenvalues()(k));
    weights[k] = mass * eig.eigenvectors()(0, k) * eig.eigenvectors()(0, k);
  }
}

TriangleRule triangle_conical_rule(int n) {
  std::vector<double> pu, wu, pv, wv;
  gauss_jacobi_01(n, 1, pu, wu);  // (1-u) from the collapse y = (1-u) v
  gauss_jacobi_01(n, 0, pv, wv);
  TriangleRule rule;
  rule.degree = 2 * n - 1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      rule.points.emplace_back(pu[i], (1.0 - pu[i]) * pv[j]);
      rule.weights.push_back(wu[i] * wv[j]);
    }
  return rule;
}

TetRule tet_conical_rule(int n) {
  std::vector<double> pu, wu, pv, wv, pw, ww;
  gauss_jacobi_01(n, 2, pu, wu);  // (1-u)^2 (1-v) from y = (1-u) v, z = (1-u)(1-v) w
  gauss_jacobi_01(n, 1, pv, wv);
  gauss_jacobi_01(n, 0, pw, ww);
  TetRule rule;
  rule.degree = 2 * n - 1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double x = pu[i], y = (1.0 - pu[i]) * pv[j], z = (1.0 - pu[i]) * (1.0 - pv[j]) * pw[k];
        rule.points.emplace_back(x, y, z);
        rule.weights.push_back(wu[i] * wv[j] * ww[k]);
      }
  return rule;
}

TriangleRule triangle_quadrature(int degree) {
  check_degree(degree);
  switch (degree) {
    case 0:
    case 1: return {{Eigen::Vector2d(1.0 / 3, 1.0 / 3)}, {0.5}, 1};
    case 2: {
      const double a = 1.0 / 6, b = 2.0 / 3, w = 1.0 / 6;
      return {{Eigen::Vector2d(a, a), Eigen::Vector2d(b, a), Eigen::Vector2d(a, b)}, {w, w, w}, 2};
    }
    case 3:
    case 4: return expand_triangle(kTriangle6Deg4, 4);
    case 5: {
      // Radon (1948), 7 points, closed form.
      const double s = std::sqrt(15.0);
      const double a1 = (6.0 - s) / 21.0, a2 = (6.0 + s) / 21.0;
      const OrbitEntry table[] = {{Orbit::S3, {0, 0}, 9.0 / 80.0},
                                  {Orbit::S21, {a1, 0}, (155.0 - s) / 2400.0},
                                  {Orbit::S21, {a2, 0}, (155.0 + s) / 2400.0}};
      return expand_triangle(table, 5);
    }
    case 6: return expand_triangle(kTriangle12Deg6, 6);
    case 8: return expand_triangle(kTriangle16Deg8, 8);
    default: return triangle_conical_rule((degree + 2) / 2);
  }
}

TetRule tet_quadrature(int degree) {
  check_degree(degree);
  switch (degree) {
    case 0:
    case 1: return {{Eigen::Vector3d(0.25, 0.25, 0.25)}, {1.0 / 6.0}, 1};
    case 2: {
      const double a = (5.0 - std::sqrt(5.0)) / 20.0;
      const OrbitEntry table[] = {{Orbit::S31, {a, 0}, 1.0 / 24.0}};
      return expand_tet(table, 2);
    }
    case 4:
    case 5: return expand_tet(kTet14Deg5, 5);
    case 6: return expand_tet(kTet24Deg6, 6);
    default: return tet_conical_rule((degree + 2) / 2);
  }
}

}  // namespace aqueous::fem
