// Dirichlet dofs on tagged faces and their symmetric elimination.
#include "aqueous/fem/dirichlet.hpp"

#include "aqueous/common/error.hpp"

#include <algorithm>
#include <string>

namespace aqueous::fem {
namespace {

std::vector<char> mask_of(const std::vector<int>& dofs, int n) {
  std::vector<char> mask(n, 0);
  for (int d : dofs) {
    if (d < 0 || d >= n)
      throw InputError("Dirichlet dof " + std::to_string(d) + " outside 0.." + std::to_string(n - 1));
    mask[d] = 1;
  }
  return mask;
}

void check_sizes(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& b, const Eigen::VectorXd& values) {
  if (A.rows() != A.cols() || b.size() != A.rows() || values.size() != A.rows())
    throw InputError("apply_dirichlet: matrix " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) +
                     ", rhs " + std::to_string(b.size()) + ", values " + std::to_string(values.size()) +
                     " do not match");
}

}  // namespace

std::vector<int> dirichlet_dofs(const FESpace& space, const std::vector<int>& face_tags) {
  const auto& mesh = space.mesh();
  std::vector<int> dofs;
  for (int f = 0; f < mesh.n_faces(); ++f)
    if (std::find(face_tags.begin(), face_tags.end(), mesh.face_tag[f]) != face_tags.end())
      for (int d : space.face_dofs(f)) dofs.push_back(d);
  std::sort(dofs.begin(), dofs.end());
  dofs.erase(std::unique(dofs.begin(), dofs.end()), dofs.end());
  return dofs;
}

void interpolate_at(const FESpace& space, const std::vector<int>& dofs, const ScalarFunction& g, Eigen::VectorXd& u) {
  const auto& x = space.dof_coordinates();
  for (int d : dofs) u(d) = g(x[d]);
}

void apply_dirichlet_rhs(const Eigen::SparseMatrix<double>& A, Eigen::VectorXd& b, const std::vector<int>& dofs,
                         const Eigen::VectorXd& values) {
  check_sizes(A, b, values);
  const std::vector<char> fixed = mask_of(dofs, static_cast<int>(A.rows()));
  for (int d : dofs)  // column d of A times g_d, free rows only
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, d); it; ++it)
      if (!fixed[it.row()]) b(it.row()) -= it.value() * values(d);
  for (int d : dofs) b(d) = values(d);
}

void apply_dirichlet(Eigen::SparseMatrix<double>& A, Eigen::VectorXd& b, const std::vector<int>& dofs,
                     const Eigen::VectorXd& values) {
  apply_dirichlet_rhs(A, b, dofs, values);
  const std::vector<char> fixed = mask_of(dofs, static_cast<int>(A.rows()));
  A.prune([&](Eigen::Index row, Eigen::Index col, double) { return !fixed[row] && !fixed[col]; });
  std::vector<Eigen::Triplet<double>> unit;
  Eigen::SparseMatrix<double> diag(A.rows(), A.cols());
  for (int d : dofs) unit.emplace_back(d, d, 1.0);
  diag.setFromTriplets(unit.begin(), unit.end(), [](double a, double) { return a; });
  A += diag;
}

}  // namespace aqueous::fem
