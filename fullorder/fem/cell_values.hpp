#pragma once
// Shape functions mapped to physical cells and faces at quadrature points
// (the building block of every assembler, like deal.II's FEValues).
//
// Cells are affine: x(xi) = x0 + J xi with J = [x1-x0, x2-x0, x3-x0]. Physical
// gradients are grad phi = J^-T grad_xi phi, and a quadrature weight w on the
// reference cell becomes w |det J| (JxW). Faces are affine triangles
// x(xi) = a + xi (b-a) + eta (c-a) with area element |(b-a) x (c-a)|.
// Reference tables (values, reference gradients) are computed once per object;
// reinit() only does the mapping. One object per thread.
#include "aqueous/fem/fe_space.hpp"
#include "aqueous/fem/lagrange.hpp"
#include "aqueous/fem/quadrature.hpp"

#include <Eigen/Core>

#include <span>
#include <vector>

namespace aqueous::fem {

/// Affine map of one tetrahedron.
struct CellGeometry {
  Eigen::Vector3d origin;             ///< vertex 0 [m]
  Eigen::Matrix3d jacobian;           ///< columns x1-x0, x2-x0, x3-x0 [m]
  Eigen::Matrix3d inverse_transpose;  ///< J^-T [1/m]
  double det = 0.0;                   ///< det J = 6 * signed volume [m^3]

  /// Physical point of reference point xi [m].
  Eigen::Vector3d map(const Eigen::Vector3d& xi) const { return origin + jacobian * xi; }
};

/// Geometry of cell c of the mesh.
/// @throws InputError if the cell is degenerate (det J == 0)
CellGeometry cell_geometry(const mesh::Mesh& mesh, int c);

class CellValues {
public:
  /// @param[in] space              must outlive this object
  /// @param[in] quadrature_degree  exactness of the tetrahedral rule used
  CellValues(const FESpace& space, int quadrature_degree);
  CellValues(FESpace&&, int) = delete;  ///< the space must outlive this object

  /// Maps the tables to cell c (geometry, JxW, points, physical gradients).
  void reinit(int c);

  int cell() const { return cell_; }
  int n_points() const { return rule_.n_points(); }
  int n_dofs() const { return n_dofs_; }
  const FESpace& space() const { return *space_; }
  const TetRule& rule() const { return rule_; }
  const CellGeometry& geometry() const { return geometry_; }
  /// Global dofs of the current cell.
  std::span<const int> dofs() const { return space_->cell_dofs(cell_); }

  /// Quadrature weight times |det J| at point q [m^3].
  double jxw(int q) const { return jxw_[q]; }
  /// Physical quadrature point q [m].
  const Eigen::Vector3d& point(int q) const { return points_[q]; }
  /// Values of all local shape functions at point q (size n_dofs) [-].
  const ShapeValues& shape_values(int q) const { return values_[q]; }
  double shape(int q, int i) const { return values_[q](i); }
  /// Physical gradients at point q: row i = grad phi_i (n_dofs x 3) [1/m].
  const TetShapeGradients& gradients(int q) const { return gradients_[q]; }

  /// Value at point q of the field with global coefficients u.
  double value(const Eigen::VectorXd& u, int q) const;
  /// Gradient at point q of the field with global coefficients u [1/m].
  Eigen::Vector3d gradient(const Eigen::VectorXd& u, int q) const;

private:
  const FESpace* space_;
  TetRule rule_;
  int n_dofs_;
  int cell_ = -1;
  CellGeometry geometry_;
  std::vector<ShapeValues> values_;
  std::vector<TetShapeGradients> reference_gradients_;
  std::vector<TetShapeGradients> gradients_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> jxw_;
};

class FaceValues {
public:
  /// @param[in] space              must outlive this object
  /// @param[in] quadrature_degree  exactness of the triangle rule used
  FaceValues(const FESpace& space, int quadrature_degree);
  FaceValues(FESpace&&, int) = delete;  ///< the space must outlive this object

  /// Maps the tables to mesh face f (index into mesh.faces).
  void reinit(int f);

  int face() const { return face_; }
  int n_points() const { return rule_.n_points(); }
  int n_dofs() const { return n_dofs_; }
  const FESpace& space() const { return *space_; }
  /// Global dofs of the current face (FESpace::face_dofs order).
  std::span<const int> dofs() const { return space_->face_dofs(face_); }
  /// Quadrature weight times area element at point q [m^2].
  double jxw(int q) const { return jxw_[q]; }
  /// Physical quadrature point q [m].
  const Eigen::Vector3d& point(int q) const { return points_[q]; }
  /// Values of the face's shape functions at point q (size n_dofs) [-].
  const ShapeValues& shape_values(int q) const { return values_[q]; }
  double shape(int q, int i) const { return values_[q](i); }
  /// Unit normal (b-a) x (c-a) / |.| of the face as listed in mesh.faces [-].
  const Eigen::Vector3d& normal() const { return normal_; }
  /// Value at point q of the field with global coefficients u.
  double value(const Eigen::VectorXd& u, int q) const;

private:
  const FESpace* space_;
  TriangleRule rule_;
  int n_dofs_;
  int face_ = -1;
  std::vector<ShapeValues> values_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> jxw_;
  Eigen::Vector3d normal_ = Eigen::Vector3d::Zero();
};

}  // namespace aqueous::fem
