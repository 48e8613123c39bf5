// Mapping of reference shape functions to affine tetrahedra and triangles.
#include "aqueous/fem/cell_values.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <string>

namespace aqueous::fem {

CellGeometry cell_geometry(const mesh::Mesh& mesh, int c) {
  const auto& t = mesh.cells[c];
  CellGeometry g;
  g.origin = mesh.vertices[t[0]];
  for (int k = 0; k < 3; ++k) g.jacobian.col(k) = mesh.vertices[t[k + 1]] - g.origin;
  g.det = g.jacobian.determinant();
  if (g.det == 0.0) throw InputError("mesh cell " + std::to_string(c) + " is degenerate (zero volume)");
  g.inverse_transpose = g.jacobian.inverse().transpose();
  return g;
}

CellValues::CellValues(const FESpace& space, int quadrature_degree)
    : space_(&space), rule_(tet_quadrature(quadrature_degree)), n_dofs_(space.n_cell_dofs()) {
  const int nq = rule_.n_points();
  values_.reserve(nq);
  reference_gradients_.reserve(nq);
  for (int q = 0; q < nq; ++q) {
    values_.push_back(tet_shape_values(space.degree(), rule_.points[q]));
    reference_gradients_.push_back(tet_shape_gradients(space.degree(), rule_.points[q]));
  }
  gradients_ = reference_gradients_;
  points_.resize(nq);
  jxw_.resize(nq);
}

void CellValues::reinit(int c) {
  cell_ = c;
  geometry_ = cell_geometry(space_->mesh(), c);
  const double abs_det = std::abs(geometry_.det);
  for (int q = 0; q < n_points(); ++q) {
    jxw_[q] = rule_.weights[q] * abs_det;
    points_[q] = geometry_.map(rule_.points[q]);
    // rows: grad phi_i^T = grad_xi phi_i^T J^-1
    gradients_[q].noalias() = reference_gradients_[q] * geometry_.inverse_transpose.transpose();
  }
}

double CellValues::value(const Eigen::VectorXd& u, int q) const {
  const auto d = dofs();
  double s = 0.0;
  for (int i = 0; i < n_dofs_; ++i) s += values_[q](i) * u(d[i]);
  return s;
}

Eigen::Vector3d CellValues::gradient(const Eigen::VectorXd& u, int q) const {
  const auto d = dofs();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int i = 0; i < n_dofs_; ++i) g += u(d[i]) * gradients_[q].row(i).transpose();
  return g;
}

FaceValues::FaceValues(const FESpace& space, int quadrature_degree)
    : space_(&space), rule_(triangle_quadrature(quadrature_degree)), n_dofs_(space.n_face_dofs()) {
  const int nq = rule_.n_points();
  values_.reserve(nq);
  for (int q = 0; q < nq; ++q) values_.push_back(triangle_shape_values(space.degree(), rule_.points[q]));
  points_.resize(nq);
  jxw_.resize(nq);
}

void FaceValues::reinit(int f) {
  face_ = f;
  const auto& mesh = space_->mesh();
  const auto& t = mesh.faces[f];
  const Eigen::Vector3d& a = mesh.vertices[t[0]];
  const Eigen::Vector3d e1 = mesh.vertices[t[1]] - a;
  const Eigen::Vector3d e2 = mesh.vertices[t[2]] - a;
  const Eigen::Vector3d n = e1.cross(e2);
  const double area_element = n.norm();  // = 2 * area
  normal_ = area_element > 0.0 ? Eigen::Vector3d(n / area_element) : Eigen::Vector3d::Zero();
  for (int q = 0; q < n_points(); ++q) {
    jxw_[q] = rule_.weights[q] * area_element;
    points_[q] = a + rule_.points[q](0) * e1 + rule_.points[q](1) * e2;
  }
}

double FaceValues::value(const Eigen::VectorXd& u, int q) const {
  const auto d = dofs();
  double s = 0.0;
  for (int i = 0; i < n_dofs_; ++i) s += values_[q](i) * u(d[i]);
  return s;
}

}  // namespace aqueous::fem
