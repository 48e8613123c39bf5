// Galerkin projection per affine term (see reduced_operators.hpp).
#include "aqueous/rom/reduced_operators.hpp"

#include "aqueous/common/error.hpp"

#include <string>

namespace aqueous::rom {

Eigen::MatrixXd ReducedOperators::system_matrix(const Eigen::VectorXd& a, double D, AdvectionForm form) const {
  if (a.size() != n_velocity_terms())
    throw InputError("velocity_coefficients: " + std::to_string(a.size()) + " values for " +
                     std::to_string(n_velocity_terms()) + " flow terms");
  if (!(D >= 0.0)) throw InputError("diffusivity_m2_s must be >= 0, got " + std::to_string(D));
  Eigen::MatrixXd A = D * diffusion;
  for (int i = 0; i < n_velocity_terms(); ++i) {
    if (a(i) == 0.0) continue;
    A += a(i) * (advection[i] + supg_advection[i]);
    if (form == AdvectionForm::advective) A -= a(i) * divergence[i];
  }
  return A;
}

Eigen::VectorXd ReducedOperators::outflow_functional(const Eigen::VectorXd& a) const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(rank());
  for (int i = 0; i < n_velocity_terms(); ++i) q += a(i) * outflow[i];
  return q;
}

Eigen::VectorXd ReducedOperators::created_functional(const Eigen::VectorXd& a, AdvectionForm form) const {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(rank());
  if (form == AdvectionForm::conservative) return d;
  for (int i = 0; i < n_velocity_terms(); ++i) d += a(i) * divergence_functional[i];
  return d;
}

ReducedOperators project(const FullOrderOperators& ops, const Eigen::MatrixXd& Phi) {
  if (Phi.rows() != ops.n_dofs())
    throw InputError("projection: basis of " + std::to_string(Phi.rows()) + " rows for " +
                     std::to_string(ops.n_dofs()) + " dofs");
  auto galerkin = [&Phi](const SparseMatrix& A) -> Eigen::MatrixXd { return Phi.transpose() * (A * Phi); };
  ReducedOperators r;
  const Eigen::MatrixXd MPhi = ops.mass * Phi;
  r.mass = Phi.transpose() * MPhi;
  r.supg_mass = galerkin(ops.supg_mass);
  r.diffusion = galerkin(ops.diffusion);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(ops.n_dofs());
  for (int i = 0; i < ops.n_velocity_terms(); ++i) {
    r.advection.push_back(galerkin(ops.advection[i]));
    r.supg_advection.push_back(galerkin(ops.supg_advection[i]));
    r.divergence.push_back(galerkin(ops.divergence[i]));
    r.outflow.push_back(Phi.transpose() * ops.outflow[i]);
    r.divergence_functional.push_back(Phi.transpose() * (ops.divergence[i].transpose() * ones));
  }
  r.fluid = MPhi.transpose() * ones;
  return r;
}

int n_affine_terms(int n_velocity_terms) { return 2 * n_velocity_terms + 1; }

Eigen::VectorXd affine_coefficients(const Eigen::VectorXd& a, double D, AdvectionForm form) {
  const int T = static_cast<int>(a.size());
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(n_affine_terms(T));
  theta.head(T) = a;
  if (form == AdvectionForm::advective) theta.segment(T, T) = -a;
  theta(2 * T) = D;
  return theta;
}

SparseMatrix affine_term(const FullOrderOperators& ops, int q) {
  const int T = ops.n_velocity_terms();
  if (q < T) return ops.advection[q] + ops.supg_advection[q];
  if (q < 2 * T) return ops.divergence[q - T];
  return ops.diffusion;
}

}  // namespace aqueous::rom
