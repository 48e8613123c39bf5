#pragma once
// Dirichlet conditions u = g on tagged faces, imposed by symmetric elimination.
//
// For a constrained dof d with value g_d, A u = b becomes
//   b_i -= A_id g_d  (every free row i),  row d and column d zeroed,
//   A_dd = 1, b_d = g_d,
// which keeps an SPD matrix SPD and a symmetric one symmetric. The matrix
// change depends only on the dofs, so a time loop applies it once to the
// matrix and corrects every new right-hand side with apply_dirichlet_rhs.
#include "aqueous/fem/fe_space.hpp"

#include <Eigen/SparseCore>

#include <vector>

namespace aqueous::fem {

/// Sorted, unique dofs lying on mesh faces whose tag is in face_tags
/// (3 or 6 per face, shared ones once).
std::vector<int> dirichlet_dofs(const FESpace& space, const std::vector<int>& face_tags);

/// Sets u[d] = g(x_d) for every d in dofs (x_d = dof coordinate) and leaves the
/// other entries unchanged.
/// @param[in,out] u  size space.n_dofs()
void interpolate_at(const FESpace& space, const std::vector<int>& dofs, const ScalarFunction& g, Eigen::VectorXd& u);

/// Symmetric elimination of the constrained dofs from A u = b (see above).
/// @param[in,out] A       square, column-major; modified in place (entries of
///                        eliminated rows/columns removed, unit diagonal)
/// @param[in,out] b       right-hand side, size A.rows()
/// @param[in]     dofs    constrained dofs
/// @param[in]     values  full-length vector; values[d] is the value at dof d
void apply_dirichlet(Eigen::SparseMatrix<double>& A, Eigen::VectorXd& b, const std::vector<int>& dofs,
                     const Eigen::VectorXd& values);

/// Right-hand side part of apply_dirichlet, for a matrix eliminated earlier.
/// @param[in] A_unconstrained  the matrix before apply_dirichlet
void apply_dirichlet_rhs(const Eigen::SparseMatrix<double>& A_unconstrained, Eigen::VectorXd& b,
                         const std::vector<int>& dofs, const Eigen::VectorXd& values);

}  // namespace aqueous::fem
