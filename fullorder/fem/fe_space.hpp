#pragma once
// Continuous Lagrange P1/P2 scalar finite-element space on a tetrahedral mesh.
//
// Global dof numbering (the same for every degree, so a P1 field is the vertex
// prefix of a P2 field):
//   dof i, i < n_vertices         value at mesh vertex i
//   dof n_vertices + e  (P2 only) value at the midpoint of global edge e
// Global edges are the unique vertex pairs (a < b) of all cells, sorted
// lexicographically. Local orders follow fem/lagrange.hpp (vertices, then
// edges in VTK order). Vector-valued spaces are built from several scalar
// spaces by the caller (block offsets), not here.
#include "aqueous/mesh/mesh.hpp"

#include <Eigen/Core>

#include <array>
#include <functional>
#include <span>
#include <vector>

namespace aqueous::fem {

/// A scalar function of position, x in metres.
using ScalarFunction = std::function<double(const Eigen::Vector3d& x_m)>;

/// A ball known to hold the support of an integrand: cells that cannot meet it are not
/// visited (a sharp source touches few cells; the integrand must vanish outside the ball).
struct SupportBall {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

/// A vector function of position (e.g. a gradient), x in metres.
using VectorFunction = std::function<Eigen::Vector3d(const Eigen::Vector3d& x_m)>;

class FESpace {
public:
  /// Builds the dof maps of cells and tagged faces.
  /// @param[in] mesh    must outlive the space (held by reference)
  /// @param[in] degree  1 or 2
  /// @throws InputError for another degree, an inconsistent mesh (vertex ids out
  ///         of range, zero-volume cell, sizes of cell_region / face_tag) or a tagged face that is
  ///         not a face of any cell (P2 needs its edges)
  FESpace(const mesh::Mesh& mesh, int degree);
  FESpace(mesh::Mesh&&, int) = delete;  ///< the mesh must outlive the space

  int degree() const { return degree_; }
  int n_dofs() const { return n_dofs_; }
  /// Dofs per cell: 4 (P1) or 10 (P2).
  int n_cell_dofs() const { return n_cell_dofs_; }
  /// Dofs per triangular face: 3 (P1) or 6 (P2).
  int n_face_dofs() const { return n_face_dofs_; }
  const mesh::Mesh& mesh() const { return *mesh_; }

  /// Global dofs of cell c in local order (vertices, then kTetEdges).
  std::span<const int> cell_dofs(int c) const {
    return {cell_dofs_.data() + static_cast<std::size_t>(c) * n_cell_dofs_, static_cast<std::size_t>(n_cell_dofs_)};
  }
  /// Global dofs of mesh face f (index into mesh.faces) in the triangle's local
  /// order: its three vertices as listed in mesh.faces[f], then kTriangleEdges.
  std::span<const int> face_dofs(int f) const {
    return {face_dofs_.data() + static_cast<std::size_t>(f) * n_face_dofs_, static_cast<std::size_t>(n_face_dofs_)};
  }
  /// Position of every dof [m] (vertices, then edge midpoints).
  const std::vector<Eigen::Vector3d>& dof_coordinates() const { return dof_coordinates_; }
  /// Global edges (vertex pairs, first < second); empty for P1.
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }
  int n_edges() const { return static_cast<int>(edges_.size()); }

private:
  const mesh::Mesh* mesh_;
  int degree_;
  int n_cell_dofs_;
  int n_face_dofs_;
  int n_dofs_ = 0;
  std::vector<int> cell_dofs_;  ///< n_cells * n_cell_dofs, row-major
  std::vector<int> face_dofs_;  ///< n_faces * n_face_dofs, row-major
  std::vector<Eigen::Vector3d> dof_coordinates_;
  std::vector<std::array<int, 2>> edges_;
};

/// Nodal interpolant: u[i] = f(dof_coordinates[i]) for every dof.
Eigen::VectorXd interpolate(const FESpace& space, const ScalarFunction& f);

}  // namespace aqueous::fem
