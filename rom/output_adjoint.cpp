// Adjoint states of the injection outputs and their compression (see output_adjoint.hpp).
#include "aqueous/rom/output_adjoint.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/la/dense_kernels.hpp"
#include "aqueous/time/bdf_integrator.hpp"
#include "aqueous/time/crank_nicolson_block.hpp"
#include "aqueous/time/refactorable_lu.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SparseLU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

namespace aqueous::rom {

int OutputAdjoint::index_of(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

bool OutputAdjoint::matches_times(const std::vector<double>& t) const {
  if (t.size() != times_s.size() || t.empty()) return false;
  const double scale = std::max(std::abs(times_s.back()), 1e-300);
  for (std::size_t k = 0; k < t.size(); ++k)
    if (std::abs(t[k] - times_s[k]) > 1e-9 * scale) return false;
  return true;
}

namespace {

/// Z: column j N_t + k = z_j(t_k) / volume_j = M_eff^T psi_j(t_k), by CVODE.
Eigen::MatrixXd adjoint_states_bdf(const SparseMatrix& Mt, const SparseMatrix& At,
                                   const std::vector<OutputFunctional>& functionals, const std::vector<double>& times_s,
                                   const AdjointOptions& options) {
  const int n = static_cast<int>(Mt.rows());
  const int n_out = static_cast<int>(functionals.size());
  const int n_t = static_cast<int>(times_s.size());
  // M_eff^T psi' + A^T psi = 0 for all outputs at once (one block of n per output):
  // they share the steps and every factorisation.
  time::RefactorableLu mass_lu, newton_lu;
  mass_lu.factorize(Mt);
  const Eigen::Index N = static_cast<Eigen::Index>(n) * n_out;
  Eigen::VectorXd psi0(N), atol(N);
  for (int j = 0; j < n_out; ++j) {
    const Eigen::VectorXd p = mass_lu.solve(functionals[j].weights / functionals[j].volume_m3);
    psi0.segment(static_cast<Eigen::Index>(j) * n, n) = p;
    atol.segment(static_cast<Eigen::Index>(j) * n, n).setConstant(options.absolute_tolerance * p.cwiseAbs().maxCoeff());
  }
  time::OdeSystem sys;
  sys.size = static_cast<int>(N);
  sys.rhs = [&](double, time::ConstVectorRef y, time::VectorRef ydot) {
    for (int j = 0; j < n_out; ++j) {
      const Eigen::VectorXd g = -(At * y.segment(static_cast<Eigen::Index>(j) * n, n));
      ydot.segment(static_cast<Eigen::Index>(j) * n, n) = mass_lu.solve(g);
    }
  };
  // f = M^-T (-A^T psi): (I - gamma J) x = r  <=>  (M^T + gamma A^T) x = M^T r
  sys.newton_setup = [&](double, time::ConstVectorRef, double gamma) {
    newton_lu.factorize(SparseMatrix(Mt + gamma * At));
  };
  sys.newton_solve = [&](time::ConstVectorRef r, time::VectorRef x) {
    for (int j = 0; j < n_out; ++j) {
      const Eigen::VectorXd b = Mt * r.segment(static_cast<Eigen::Index>(j) * n, n);
      x.segment(static_cast<Eigen::Index>(j) * n, n) = newton_lu.solve(b);
    }
  };
  time::BdfOptions bdf;
  bdf.relative_tolerance = options.relative_tolerance;
  bdf.absolute_tolerances = atol;
  bdf.max_order = options.max_order;
  bdf.max_steps = 1000000;

  // Z: column j N_t + k = z_j(t_k) / volume_j = M_eff^T psi_j(t_k)
  Eigen::MatrixXd Z(n, static_cast<Eigen::Index>(n_out) * n_t);
  auto store = [&](int k, const Eigen::VectorXd& y) {
    for (int j = 0; j < n_out; ++j)
      Z.col(static_cast<Eigen::Index>(j) * n_t + k) = Mt * y.segment(static_cast<Eigen::Index>(j) * n, n);
  };
  time::BdfIntegrator integrator(sys, 0.0, psi0, bdf);
  if (times_s.front() == 0.0) store(0, psi0);
  for (int k = times_s.front() == 0.0 ? 1 : 0; k < n_t; ++k) store(k, integrator.advance_to(times_s[k]));
  return Z;
}

/// The same Z by block Crank-Nicolson (time/crank_nicolson_block.hpp), all functionals at once:
///   (M_eff^T + h/2 A^T) psi_{k+1} = (M_eff^T - h/2 A^T) psi_k,  h = (t_k - t_{k-1}) / substeps,
/// the first CN steps replaced by implicit-Euler half steps (Rannacher).
Eigen::MatrixXd adjoint_states_crank_nicolson(const SparseMatrix& Mt, const SparseMatrix& At,
                                              const std::vector<OutputFunctional>& functionals,
                                              const std::vector<double>& times_s, const AdjointOptions& options) {
  if (options.substeps < 1 || options.smoothing_half_steps < 0 || options.smoothing_half_steps % 2 != 0 ||
      options.smoothing_half_steps > 2 * options.substeps)
    throw InputError("output adjoint: Crank-Nicolson needs substeps >= 1 and an even number of smoothing half steps "
                     "<= 2 substeps, got " + std::to_string(options.substeps) + " and " +
                     std::to_string(options.smoothing_half_steps));
  const Eigen::Index n = Mt.rows();
  const int n_out = static_cast<int>(functionals.size());
  const int n_t = static_cast<int>(times_s.size());
  Eigen::MatrixXd W(n, n_out);
  for (int j = 0; j < n_out; ++j) W.col(j) = functionals[j].weights / functionals[j].volume_m3;
  Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>> mass_lu(Mt);
  if (mass_lu.info() != Eigen::Success) throw SolverError("output adjoint: the mass matrix is singular");
  Eigen::MatrixXd psi = mass_lu.solve(W);  // M_eff^T psi(0) = w / volume

  Eigen::MatrixXd Z(n, static_cast<Eigen::Index>(n_out) * n_t);
  auto store = [&](int k) {
    const Eigen::MatrixXd z = Mt * psi;
    for (int j = 0; j < n_out; ++j) Z.col(static_cast<Eigen::Index>(j) * n_t + k) = z.col(j);
  };
  double t = 0.0;
  std::optional<time::BlockCrankNicolson> cn;
  int half_steps_left = options.smoothing_half_steps;
  for (int k = 0; k < n_t; ++k) {
    if (times_s[k] > t) {
      const double h = (times_s[k] - t) / options.substeps;
      if (!cn || std::abs(cn->step_size() - h) > 1e-12 * h) cn.emplace(Mt, At, h);
      for (int s = 0; s < options.substeps; ++s) {
        if (half_steps_left > 0) {
          cn->implicit_euler_half_step(psi), cn->implicit_euler_half_step(psi);
          half_steps_left -= 2;
        } else {
          cn->step(psi);
        }
      }
      t = times_s[k];
    }
    store(k);
  }
  return Z;
}

}  // namespace

OutputAdjoint compute_output_adjoint(const FullOrderOperators& ops, const ReferenceFlow& flow,
                                     const std::vector<OutputFunctional>& functionals,
                                     const std::vector<double>& times_s, const AdjointOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ops.check();
  const int n = ops.n_dofs();
  const int n_out = static_cast<int>(functionals.size());
  const int n_t = static_cast<int>(times_s.size());
  if (n_out == 0) throw InputError("output adjoint: no output functionals");
  if (n_t < 1 || times_s.front() < 0.0) throw InputError("output adjoint: needs output times >= 0");
  for (int k = 1; k < n_t; ++k)
    if (!(times_s[k] > times_s[k - 1])) throw InputError("output adjoint: output times must increase strictly");
  for (const OutputFunctional& f : functionals) {
    if (f.weights.size() != n) throw InputError("output adjoint: functional '" + f.name + "' has the wrong size");
    if (!(f.volume_m3 > 0.0)) throw InputError("output adjoint: functional '" + f.name + "' needs a positive volume");
  }

  const SparseMatrix Mt = SparseMatrix(ops.effective_mass().transpose());
  const SparseMatrix At =
      SparseMatrix(ops.system_matrix(flow.velocity_coefficients, flow.diffusivity_m2_s, flow.form).transpose());
  const Eigen::MatrixXd Z = options.integrator == AdjointOptions::Integrator::crank_nicolson
                                ? adjoint_states_crank_nicolson(Mt, At, functionals, times_s, options)
                                : adjoint_states_bdf(Mt, At, functionals, times_s, options);

  // truncated SVD through the Gram matrix Z^T Z (n_out N_t small)
  const Eigen::MatrixXd G = Z.transpose() * Z;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(G);
  const Eigen::VectorXd lambda = eig.eigenvalues().reverse().cwiseMax(0.0);
  const double total = lambda.sum();
  int rank = 0;
  double kept = 0.0;
  const double floor = 1e-14 * lambda(0);  // round-off of the Gram route (~eps relative)
  while (rank < lambda.size() && lambda(rank) > floor && total - kept > options.svd_tolerance * total)
    kept += lambda(rank++);
  rank = std::max(rank, 1);
  const Eigen::MatrixXd V = eig.eigenvectors().rowwise().reverse().leftCols(rank);
  Eigen::MatrixXd U = Z * V;
  // re-orthonormalise (Gram route): two passes of modified Gram-Schmidt via QR
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(U);
  U = qr.householderQ() * Eigen::MatrixXd::Identity(n, rank);

  OutputAdjoint out;
  for (const OutputFunctional& f : functionals) {
    out.names.push_back(f.name);
    out.volumes_m3.push_back(f.volume_m3);
  }
  out.times_s = times_s;
  out.flow = flow;
  out.coefficients = U.transpose() * Z;
  const Eigen::MatrixXd residual = Z - U * out.coefficients;
  out.truncation.resize(n_out, n_t);
  for (int j = 0; j < n_out; ++j)
    for (int k = 0; k < n_t; ++k) out.truncation(j, k) = residual.col(static_cast<Eigen::Index>(j) * n_t + k).norm();
  out.basis_t = U.transpose();
  out.svd_tolerance = options.svd_tolerance;
  if (options.integrator == AdjointOptions::Integrator::crank_nicolson)
    out.crank_nicolson_substeps = options.substeps;
  else
    out.integration_rtol = options.relative_tolerance;
  out.offline_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

Eigen::VectorXd adjoint_projection(const OutputAdjoint& a, const std::vector<int>& dofs, const Eigen::VectorXd& values) {
  if (a.empty()) throw InputError("output adjoint: empty");
  if (static_cast<Eigen::Index>(dofs.size()) != values.size()) throw InputError("output adjoint: dofs and values differ in size");
  for (int d : dofs)
    if (d < 0 || d >= a.basis_t.cols()) throw InputError("output adjoint: dof index out of range");
  Eigen::VectorXd proj;
  la::gathered_combination(a.basis_t, dofs, values, proj);
  return proj;
}

AdjointOutputs evaluate_output_adjoint(const OutputAdjoint& a, const std::vector<int>& dofs, const Eigen::VectorXd& values) {
  const Eigen::VectorXd proj = adjoint_projection(a, dofs, values);
  const double c0_norm = values.norm();
  const Eigen::VectorXd y = a.coefficients.transpose() * proj;
  const int n_out = static_cast<int>(a.names.size()), n_t = a.n_times();
  AdjointOutputs r;
  r.value.resize(n_out, n_t);
  r.bound.resize(n_out, n_t);
  for (int j = 0; j < n_out; ++j)
    for (int k = 0; k < n_t; ++k) r.value(j, k) = a.volumes_m3[j] * y(static_cast<Eigen::Index>(j) * n_t + k);
  for (int k = 0; k < n_t; ++k) r.bound.col(k) = adjoint_truncation_bounds(a, k, c0_norm);
  return r;
}

Eigen::VectorXd adjoint_truncation_bounds(const OutputAdjoint& a, int k, double c0_norm) {
  if (k < 0 || k >= a.n_times()) throw InputError("output adjoint: time index " + std::to_string(k) + " out of range");
  Eigen::VectorXd bound(static_cast<Eigen::Index>(a.names.size()));
  for (Eigen::Index j = 0; j < bound.size(); ++j)
    bound(j) = a.volumes_m3[static_cast<std::size_t>(j)] * a.truncation(j, k) * c0_norm;
  return bound;
}

}  // namespace aqueous::rom
