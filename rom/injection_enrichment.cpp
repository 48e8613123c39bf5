// Injection basis enriched by c0 per query (see injection_enrichment.hpp).
#include "rom/injection_enrichment.hpp"

#include "common/error.hpp"
#include "rom/lti_solver.hpp"

#include <cmath>

namespace aqueous::rom {

void InjectionEnrichment::prepare(const Eigen::MatrixXd& basis, const SparseMatrix& mass) {
  const Eigen::Index n = effective_mass.rows();
  if (effective_mass.cols() != n || stiffness.rows() != n || stiffness.cols() != n || basis.rows() != n ||
      mass.rows() != n)
    throw InputError("injection enrichment: matrices do not match the basis (" + std::to_string(n) + " dofs)");
  effective_mass_t = SparseMatrix(effective_mass.transpose());
  stiffness_t = SparseMatrix(stiffness.transpose());
  lumped_mass = mass * Eigen::VectorXd::Ones(n);
  basis_t = basis.transpose();
  prepared = true;
}

GramContraction contract_gram(const EstimatorData& e, const Eigen::VectorXd& theta) {
  const Eigen::Index r = e.rank, Ns = e.n_sources, Q = e.n_terms;
  if (e.gram.rows() != Ns + (Q + 1) * r || theta.size() != Q)
    throw InputError("injection enrichment: estimator data do not match the reduced model");
  const Eigen::MatrixXd& G = e.gram;
  const Eigen::Index m0 = Ns + Q * r;
  // X^-1-Gram of R_A = sum_q theta_q A_q Phi against [A-blocks | M-block]
  Eigen::MatrixXd GA = Eigen::MatrixXd::Zero(G.rows(), r);
  for (Eigen::Index q = 0; q < Q; ++q)
    if (theta(q) != 0.0) GA.noalias() += theta(q) * G.middleCols(Ns + q * r, r);
  GramContraction c;
  c.aa = Eigen::MatrixXd::Zero(r, r);
  for (Eigen::Index q = 0; q < Q; ++q)
    if (theta(q) != 0.0) c.aa.noalias() += theta(q) * GA.middleRows(Ns + q * r, r);
  c.am = GA.middleRows(m0, r).transpose();
  c.mm = G.block(m0, m0, r, r);
  return c;
}

namespace {

/// y = X c0 for c0 on its local support, with the touched rows listed (dense y, n).
void local_product(const SparseMatrix& X, const std::vector<int>& dofs, const Eigen::VectorXd& values,
                   Eigen::VectorXd& y, std::vector<int>& rows, std::vector<char>& touched) {
  for (std::size_t m = 0; m < dofs.size(); ++m)
    for (SparseMatrix::InnerIterator it(X, dofs[m]); it; ++it) {
      const auto i = static_cast<std::size_t>(it.row());
      if (!touched[i]) {
        touched[i] = 1;
        rows.push_back(static_cast<int>(i));
      }
      y(it.row()) += it.value() * values(static_cast<Eigen::Index>(m));
    }
}

}  // namespace

EnrichedSolution solve_enriched_injection(const InjectionEnrichment& d, const Eigen::MatrixXd& Mr,
                                          const Eigen::MatrixXd& Ar, const std::vector<int>& dofs,
                                          const Eigen::VectorXd& values, const Eigen::VectorXd& a0,
                                          double norm_squared, const std::vector<double>& times_s,
                                          const GramContraction* gram) {
  if (!d.prepared) throw InputError("injection enrichment: prepare() was not called");
  const Eigen::Index r = Mr.rows(), n = d.effective_mass.rows();
  const Eigen::Index N = static_cast<Eigen::Index>(times_s.size());
  const double beta = std::sqrt(std::max(0.0, norm_squared - a0.squaredNorm()));
  if (!(beta > 1e-10 * std::sqrt(norm_squared)))
    throw InputError("injection enrichment: c0 already lies in the basis (use the plain reduced model)");

  // local products M_eff c0, M_eff^T c0, A c0, A^T c0 and their supports
  Eigen::VectorXd hM = Eigen::VectorXd::Zero(n), hMt = Eigen::VectorXd::Zero(n), hA = Eigen::VectorXd::Zero(n),
                  hAt = Eigen::VectorXd::Zero(n);
  std::vector<int> rows;
  std::vector<char> touched(static_cast<std::size_t>(n), 0);
  local_product(d.effective_mass, dofs, values, hM, rows, touched);
  local_product(d.effective_mass_t, dofs, values, hMt, rows, touched);
  local_product(d.stiffness, dofs, values, hA, rows, touched);
  local_product(d.stiffness_t, dofs, values, hAt, rows, touched);
  Eigen::VectorXd pM = Eigen::VectorXd::Zero(r), qM = pM, pA = pM, qA = pM;  // Phi^T h
  double H11 = 0.0, H12 = 0.0, H22 = 0.0;                                       // [hM, hA]^T M_L^-1 [hM, hA]
  for (int i : rows) {
    const auto phi_i = d.basis_t.col(i);
    pM.noalias() += hM(i) * phi_i;
    qM.noalias() += hMt(i) * phi_i;
    pA.noalias() += hA(i) * phi_i;
    qA.noalias() += hAt(i) * phi_i;
    const double l = d.lumped_mass(i);
    H11 += hM(i) * hM(i) / l;
    H12 += hM(i) * hA(i) / l;
    H22 += hA(i) * hA(i) / l;
  }
  double sM = 0.0, sA = 0.0;  // c0^T M_eff c0, c0^T A c0
  for (std::size_t m = 0; m < dofs.size(); ++m) {
    sM += values(static_cast<Eigen::Index>(m)) * hM(dofs[m]);
    sA += values(static_cast<Eigen::Index>(m)) * hA(dofs[m]);
  }
  // Galerkin matrices in the raw basis [Phi, c0], then in Psi = [Phi, c0] T
  Eigen::MatrixXd Mraw(r + 1, r + 1), Araw(r + 1, r + 1);
  Mraw.topLeftCorner(r, r) = Mr;
  Mraw.topRightCorner(r, 1) = pM;
  Mraw.bottomLeftCorner(1, r) = qM.transpose();
  Mraw(r, r) = sM;
  Araw.topLeftCorner(r, r) = Ar;
  Araw.topRightCorner(r, 1) = pA;
  Araw.bottomLeftCorner(1, r) = qA.transpose();
  Araw(r, r) = sA;
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(r + 1, r + 1);
  T.topRightCorner(r, 1) = -a0 / beta;
  T(r, r) = 1.0 / beta;
  const LtiPropagator prop(T.transpose() * Mraw * T, T.transpose() * Araw * T);
  Eigen::VectorXd y0(r + 1);
  y0 << a0, beta;
  const Eigen::MatrixXd zeta = prop.coordinates(y0, {}, times_s);
  const Eigen::MatrixXd Vmap = T * prop.coordinate_map();  // raw coefficients z = Vmap zeta
  const Eigen::MatrixXd z = Vmap * zeta;

  EnrichedSolution out;
  out.phi_coefficients = z.topRows(r);
  out.c0_coefficients = z.row(r).transpose();
  out.modal = prop.modal();
  out.eigenvector_condition = prop.eigenvector_condition();
  if (!gram) return out;
  // residual r = M_eff [Phi, c0] U - A [Phi, c0] V with V = z, U = T B y (y' = -B y)
  const Eigen::MatrixXd Umap = T * prop.rate_matrix() * prop.coordinate_map();
  const Eigen::MatrixXd Vp = Vmap.topRows(r), Up = Umap.topRows(r);
  // Phi part: ||R_M U_p - R_A V_p||^2_{X'} = zeta^T P zeta
  Eigen::MatrixXd P = Up.transpose() * gram->mm * Up + Vp.transpose() * gram->aa * Vp;
  const Eigen::MatrixXd cross = Vp.transpose() * gram->am * Up;
  P -= cross + cross.transpose();
  P = 0.5 * (P + P.transpose()).eval();
  const Eigen::MatrixXd PZ = P * zeta;
  const Eigen::RowVectorXd u = Umap.row(r) * zeta, v = Vmap.row(r) * zeta;
  out.residual_bound.resize(N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const double phi_part = std::sqrt(std::max(0.0, zeta.col(k).dot(PZ.col(k))));
    const double c0_part = std::max(0.0, u(k) * u(k) * H11 - 2.0 * u(k) * v(k) * H12 + v(k) * v(k) * H22);
    out.residual_bound(k) = phi_part + std::sqrt(5.0 * c0_part);
  }
  return out;
}

}  // namespace aqueous::rom
