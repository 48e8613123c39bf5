// Offline-online residual estimator (see error_estimator.hpp). Spectra stays here.
#include "aqueous/rom/error_estimator.hpp"

#include "aqueous/rom/online/modal_truncation.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/la/sparse_solver.hpp"
#include "aqueous/rom/sources.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Spectra/MatOp/SparseCholesky.h>
#include <Spectra/SymGEigsSolver.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace aqueous::rom {

bool same_flow(const Eigen::VectorXd& a, double diffusivity_m2_s, AdvectionForm form, const ReferenceFlow& ref) {
  return form == ref.form && a.size() == ref.velocity_coefficients.size() &&
         (a - ref.velocity_coefficients).norm() <= 1e-12 * std::max(1.0, ref.velocity_coefficients.norm()) &&
         std::abs(diffusivity_m2_s - ref.diffusivity_m2_s) <= 1e-12 * std::abs(ref.diffusivity_m2_s);
}

namespace {

/// y = X A^-T M A^-1 X x: the operator whose largest X-generalised eigenvalue is gamma^2.
class InverseGainOp {
public:
  using Scalar = double;
  InverseGainOp(const SparseMatrix& M, const SparseMatrix& X, const la::LuSolver& lu, const la::LuSolver& lu_t)
      : M_(M), X_(X), lu_(lu), lu_t_(lu_t) {}
  Eigen::Index rows() const { return M_.rows(); }
  Eigen::Index cols() const { return M_.rows(); }
  void perform_op(const double* x_in, double* y_out) const {
    const Eigen::Map<const Eigen::VectorXd> x(x_in, M_.rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, M_.rows());
    const Eigen::VectorXd u = lu_.solve(X_ * x);
    y = X_ * lu_t_.solve(M_ * u);
  }

private:
  const SparseMatrix& M_;
  const SparseMatrix& X_;
  const la::LuSolver& lu_;
  const la::LuSolver& lu_t_;
};

}  // namespace

double stability_constant(const SparseMatrix& M, const SparseMatrix& A, const SparseMatrix* X_in) {
  const SparseMatrix& X = X_in ? *X_in : M;
  const la::LuSolver lu(A);
  const SparseMatrix At = A.transpose();
  const la::LuSolver lu_t(At);
  InverseGainOp op(M, X, lu, lu_t);
  Spectra::SparseCholesky<double> Bop(X);
  if (Bop.info() != Spectra::CompInfo::Successful) throw SolverError("estimator: inner-product matrix is not SPD");
  const Eigen::Index n = M.rows();
  if (n <= 3) {  // tiny problems: dense
    const Eigen::MatrixXd Md(M), Xd(X), Ainv = Eigen::MatrixXd(A).inverse();
    const Eigen::MatrixXd Lm = Eigen::LLT<Eigen::MatrixXd>(Md).matrixL(), Lx = Eigen::LLT<Eigen::MatrixXd>(Xd).matrixL();
    return (Lm.transpose() * Ainv * Lx).jacobiSvd().singularValues()(0);
  }
  const Eigen::Index ncv = std::min<Eigen::Index>(n, 20);
  Spectra::SymGEigsSolver<InverseGainOp, Spectra::SparseCholesky<double>, Spectra::GEigsMode::Cholesky> eigs(op, Bop, 1,
                                                                                                             ncv);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-8);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw SolverError("estimator: Spectra did not converge for the stability constant");
  return std::sqrt(std::max(0.0, eigs.eigenvalues()(0)));
}

EstimatorData build_estimator(const EstimatorInput& in) {
  const FullOrderOperators& ops = *in.ops;
  const Eigen::MatrixXd& Phi = *in.basis;
  const Eigen::Index n = ops.n_dofs(), r = Phi.cols();
  const int T = ops.n_velocity_terms(), Q = n_affine_terms(T);
  const int Ns = static_cast<int>(in.sources.cols());
  EstimatorData d;
  d.n_sources = Ns;
  d.n_terms = Q;
  d.rank = static_cast<int>(r);
  const la::SpdSolver mass_solver(ops.mass);
  const SparseMatrix A = ops.system_matrix(in.reference.velocity_coefficients, in.reference.diffusivity_m2_s,
                                           in.reference.form);
  // X = M + l^2 K; automatic l = min(sqrt(D gamma_M), V^(1/3) / 4) (see file comment)
  double length = in.inner_product_length_m;
  if (length < 0.0) {
    const double gamma_m = stability_constant(ops.mass, A);
    const double volume = Eigen::VectorXd::Ones(n).dot(ops.mass * Eigen::VectorXd::Ones(n));
    length = std::min(std::sqrt(in.reference.diffusivity_m2_s * gamma_m), 0.25 * std::cbrt(volume));
  }
  d.inner_product_length_m = length;
  SparseMatrix X = ops.mass;
  if (length > 0.0) {
    const SparseMatrix Kt = ops.diffusion.transpose();
    X = ops.mass + (0.5 * length * length) * (ops.diffusion + Kt);
  }
  const la::SpdSolver x_solver(X);
  // R = [s_g | A_q Phi | M_eff Phi], Z = X^-1 R, G = R^T Z
  const Eigen::Index p = Ns + (Q + 1) * r;
  Eigen::MatrixXd R(n, p);
  if (Ns > 0) R.leftCols(Ns) = in.sources;
  for (int q = 0; q < Q; ++q) R.middleCols(Ns + q * r, r) = affine_term(ops, q) * Phi;
  R.rightCols(r) = ops.effective_mass() * Phi;
  const Eigen::MatrixXd Z = x_solver.solve_columns(R);
  d.gram = R.transpose() * Z;
  d.gram = 0.5 * (d.gram + d.gram.transpose()).eval();

  // stability at the reference flow, full and reduced
  d.stability_s = stability_constant(ops.mass, A, &X);
  const ReducedOperators red = project(ops, Phi);
  const Eigen::MatrixXd Ar = red.system_matrix(in.reference.velocity_coefficients, in.reference.diffusivity_m2_s,
                                               in.reference.form);
  const Eigen::VectorXd sv = Ar.jacobiSvd().singularValues();
  d.reduced_stability_s = sv(sv.size() - 1) > 0.0 ? 1.0 / sv(sv.size() - 1) : 0.0;

  // dual norms of the outputs
  auto dual_norm = [&](const Eigen::VectorXd& w) { return std::sqrt(std::max(0.0, w.dot(mass_solver.solve(w)))); };
  d.fluid_dual_norm = std::sqrt(std::max(0.0, Eigen::VectorXd::Ones(n).dot(ops.mass * Eigen::VectorXd::Ones(n))));
  d.outflow_dual_norm = dual_norm(ops.outflow_functional(in.reference.velocity_coefficients));
  d.output_dual_norms.resize(static_cast<Eigen::Index>(in.outputs.size()));
  for (std::size_t j = 0; j < in.outputs.size(); ++j) d.output_dual_norms(j) = dual_norm(in.outputs[j].weights);

  auto x_dual_norm = [&](const Eigen::VectorXd& w) { return std::sqrt(std::max(0.0, w.dot(x_solver.solve(w)))); };
  // interpolation error of the source at the midpoints (in X', like the residual)
  d.interval_interpolation_errors = Eigen::VectorXd::Zero(in.midpoint_sources.cols());
  for (Eigen::Index m = 0; m < in.midpoint_sources.cols(); ++m) {
    const InterpolationStencil st = cubic_stencil(in.source_grid, in.midpoint_grid.at(m));
    Eigen::VectorXd si = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < st.n; ++k) si += st.weight[k] * in.sources.col(st.index[k]);
    const Eigen::VectorXd diff = in.midpoint_sources.col(m) - si;
    const double e = x_dual_norm(diff), norm = x_dual_norm(in.midpoint_sources.col(m));
    d.interval_interpolation_errors(m) = e;
    const Eigen::VectorXd bm = Phi.transpose() * in.midpoint_sources.col(m);
    if (e > d.source_interpolation_error) {
      d.source_interpolation_error = e;
      d.source_interpolation_relative = norm > 0.0 ? e / norm : 0.0;
    }
    if (bm.norm() > 0.0)
      d.reduced_source_interpolation_relative =
          std::max(d.reduced_source_interpolation_relative, (Phi.transpose() * diff).norm() / bm.norm());
  }
  return d;
}

namespace {
/// |prod_k (x - grid[index_k])| over a stencil.
double nodal_polynomial(const std::vector<double>& grid, const InterpolationStencil& st, double x) {
  double w = 1.0;
  for (int k = 0; k < st.n; ++k) w *= x - grid[st.index[k]];
  return std::abs(w);
}
}  // namespace

double source_interpolation_error(const EstimatorData& d, const std::vector<double>& grid, double x) {
  const Eigen::Index n_int = d.interval_interpolation_errors.size();
  if (grid.size() < 2 || n_int != static_cast<Eigen::Index>(grid.size()) - 1) return d.source_interpolation_error;
  const Eigen::Index j = std::clamp<Eigen::Index>(
      static_cast<Eigen::Index>(std::upper_bound(grid.begin(), grid.end(), x) - grid.begin()) - 1, 0, n_int - 1);
  const double mid = 0.5 * (grid[j] + grid[j + 1]);
  const InterpolationStencil st = cubic_stencil(grid, mid);
  const double w_mid = nodal_polynomial(grid, st, mid);
  return w_mid > 0.0 ? d.interval_interpolation_errors(j) * nodal_polynomial(grid, st, x) / w_mid : 0.0;
}

ResidualForm::ResidualForm(const EstimatorData& data, const Eigen::VectorXd& theta, const Eigen::MatrixXd& Y,
                           const Eigen::MatrixXd& Mr_inv, const Eigen::MatrixXd& source_reduced,
                           const Eigen::MatrixXd& map) {
  const Eigen::Index r = data.rank, Ns = data.n_sources, Q = data.n_terms;
  const Eigen::Index p = Ns + (Q + 1) * r;
  const Eigen::MatrixXd& G = data.gram;
  if (G.rows() != p || theta.size() != Q || Y.rows() != r || map.rows() != r)
    throw InputError("estimator data do not match the reduced model (rank/terms/sources)");
  const Eigen::Index m0 = Ns + Q * r;  // first row of the M_eff Phi block
  // G E1 with E1 = [0; -theta_q I; Y]
  Eigen::MatrixXd GE1 = G.middleCols(m0, r) * Y;
  for (Eigen::Index q = 0; q < Q; ++q)
    if (theta(q) != 0.0) GE1.noalias() -= theta(q) * G.middleCols(Ns + q * r, r);
  Eigen::MatrixXd P = Y.transpose() * GE1.middleRows(m0, r);
  for (Eigen::Index q = 0; q < Q; ++q)
    if (theta(q) != 0.0) P.noalias() -= theta(q) * GE1.middleRows(Ns + q * r, r);
  P = 0.5 * (P + P.transpose()).eval();
  // zeta^T P zeta = |L^T zeta|^2 with P = L L^T over the eigenvalues above round-off (P is
  // PSD up to round-off; its numerical rank is below r): fewer flops per output time
  const Eigen::MatrixXd Pz = map.transpose() * P * map;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (Pz + Pz.transpose()));
  const double lmax = std::max(eig.eigenvalues().maxCoeff(), 0.0);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index j = 0; j < eig.eigenvalues().size(); ++j)
    if (eig.eigenvalues()(j) > 1e-15 * lmax) keep.push_back(j);
  Eigen::MatrixXd Lt(static_cast<Eigen::Index>(keep.size()), Pz.rows());
  for (std::size_t j = 0; j < keep.size(); ++j)
    Lt.row(static_cast<Eigen::Index>(j)) =
        eig.eigenvectors().col(keep[j]).transpose() * std::sqrt(eig.eigenvalues()(keep[j]));
  Lt_column_norms_ = Lt.colwise().norm().transpose();
  // only norms ||L^T zeta|| are needed: the triangular factor gives them with half the flops
  Lt_factor_ = triangular_factor(Lt);
  if (Ns > 0) {
    const Eigen::MatrixXd Beta = Mr_inv * source_reduced;  // r x Ns
    F_ = (GE1.topRows(Ns) - Beta.transpose() * GE1.middleRows(m0, r)) * map;
    const Eigen::MatrixXd GsM = G.block(0, m0, Ns, r);
    S_ = G.topLeftCorner(Ns, Ns) - GsM * Beta - Beta.transpose() * GsM.transpose() +
         Beta.transpose() * G.block(m0, m0, r, r) * Beta;
  }
}

Eigen::VectorXd ResidualForm::norms(const Eigen::MatrixXd& zeta, const Eigen::VectorXd& km, const Eigen::VectorXd& l,
                                    double truncation) const {
  const Eigen::Index N = zeta.cols();
  // r = r_kept + r_dropped with ||r_dropped|| <= tail (modal_truncation.hpp): ||r|| <= ||r_kept|| + tail
  const TruncatedNorms LZ = truncated_norms(Lt_factor_, Lt_column_norms_, zeta, truncation);
  Eigen::VectorXd out(N);
  double sigma = 0.0;
  Eigen::VectorXd f;
  if (l.size() > 0 && S_.size() > 0) {
    sigma = l.dot(S_ * l);
    f = F_.transpose() * l;
  }
  for (Eigen::Index n = 0; n < N; ++n) {
    double s = LZ.squared_norm(n);
    const Eigen::Index k = LZ.prefix(n);
    if (f.size() > 0) s += km(n) * (km(n) * sigma + 2.0 * f.head(k).dot(zeta.col(n).head(k)));
    out(n) = std::sqrt(std::max(0.0, s)) + LZ.tail(n);
  }
  return out;
}

Eigen::VectorXd ResidualForm::free_decay_norms(const Eigen::MatrixXd& zeta, const Eigen::VectorXi& prefix,
                                               const Eigen::VectorXd& tail) const {
  const TruncatedNorms LZ = truncated_norms_given(Lt_factor_, zeta, prefix, tail);
  Eigen::VectorXd out(zeta.cols());
  for (Eigen::Index n = 0; n < zeta.cols(); ++n) out(n) = std::sqrt(std::max(0.0, LZ.squared_norm(n))) + LZ.tail(n);
  return out;
}

Eigen::VectorXd propagate_error(const std::vector<double>& t, const Eigen::VectorXd& rho, double gamma,
                                double e0) {
  const Eigen::Index N = static_cast<Eigen::Index>(t.size());
  Eigen::VectorXd delta(N);
  if (N == 0) return delta;
  // [0, t_0]: rho constant at rho_0
  const double x0 = t[0] / gamma;
  delta(0) = std::exp(-x0) * e0 + rho(0) * gamma * -std::expm1(-x0);
  for (Eigen::Index n = 0; n + 1 < N; ++n) {
    const double h = t[n + 1] - t[n], x = h / gamma;
    const double decay = std::exp(-x);
    const double I0 = gamma * -std::expm1(-x);  // int_0^h e^{-(h-s)/gamma} ds
    // I1 = int_0^h e^{-(h-s)/gamma} s ds = h I0 - gamma^2 (1 - (1 + x) e^{-x})
    const double I1 = x < 1e-4 ? h * h * (0.5 - x / 6.0) : h * I0 - gamma * gamma * (-std::expm1(-x) - x * decay);
    const double slope = h > 0.0 ? (rho(n + 1) - rho(n)) / h : 0.0;
    delta(n + 1) = decay * delta(n) + rho(n) * I0 + slope * I1;
  }
  return delta;
}

}  // namespace aqueous::rom
