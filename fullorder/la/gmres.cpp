// Restarted right-preconditioned GMRES(m), see gmres.hpp.
#include "aqueous/la/gmres.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <sstream>
#include <vector>

namespace aqueous::la {

GmresResult gmres(const LinearOperator& apply_A, const LinearOperator& apply_preconditioner, const Eigen::VectorXd& b,
                  const Eigen::VectorXd& x0, const GmresOptions& options) {
  const Eigen::Index n = b.size();
  auto precondition = [&](const Eigen::VectorXd& r) -> Eigen::VectorXd {
    return apply_preconditioner ? apply_preconditioner(r) : r;
  };
  GmresResult out;
  out.x = x0.size() == n ? x0 : Eigen::VectorXd::Zero(n);
  const double b_norm = b.norm();
  if (b_norm == 0.0) {
    out.x.setZero();
    return out;
  }
  const int m = std::max(1, options.restart);
  Eigen::VectorXd r = out.x.squaredNorm() > 0.0 ? Eigen::VectorXd(b - apply_A(out.x)) : b;
  double beta = r.norm();
  int total = 0;
  while (beta > options.relative_tolerance * b_norm && total < options.max_iterations) {
    std::vector<Eigen::VectorXd> v;  // Arnoldi basis of A M^-1
    std::vector<Eigen::VectorXd> z;  // M^-1 v_j
    v.reserve(m + 1);
    z.reserve(m);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);
    Eigen::VectorXd cs = Eigen::VectorXd::Zero(m), sn = Eigen::VectorXd::Zero(m);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(m + 1);
    g(0) = beta;
    v.push_back(r / beta);
    int j = 0;
    for (; j < m && total < options.max_iterations; ++j, ++total) {
      z.push_back(precondition(v[j]));
      Eigen::VectorXd w = apply_A(z[j]);
      for (int i = 0; i <= j; ++i) {  // modified Gram-Schmidt
        H(i, j) = w.dot(v[i]);
        w -= H(i, j) * v[i];
      }
      H(j + 1, j) = w.norm();  // (before the rotations)
      for (int i = 0; i < j; ++i) {  // previous Givens rotations
        const double t = cs(i) * H(i, j) + sn(i) * H(i + 1, j);
        H(i + 1, j) = -sn(i) * H(i, j) + cs(i) * H(i + 1, j);
        H(i, j) = t;
      }
      const double d = std::hypot(H(j, j), H(j + 1, j));
      cs(j) = d > 0.0 ? H(j, j) / d : 1.0;
      sn(j) = d > 0.0 ? H(j + 1, j) / d : 0.0;
      H(j, j) = d;
      H(j + 1, j) = 0.0;
      g(j + 1) = -sn(j) * g(j);
      g(j) = cs(j) * g(j);
      const double w_norm = w.norm();
      const bool breakdown = w_norm == 0.0;  // lucky breakdown: the Krylov space is invariant
      if (!breakdown) v.push_back(w / w_norm);
      if (std::abs(g(j + 1)) <= options.relative_tolerance * b_norm || breakdown) {
        ++j;
        ++total;
        break;
      }
    }
    // x += M^-1 V_j y,  H(0:j, 0:j) y = g(0:j)
    const Eigen::VectorXd y =
        H.topLeftCorner(j, j).triangularView<Eigen::Upper>().solve(g.head(j));
    for (int i = 0; i < j; ++i) out.x += y(i) * z[i];
    r = b - apply_A(out.x);
    beta = r.norm();
  }
  out.iterations = total;
  out.relative_residual = beta / b_norm;
  if (!(beta <= options.relative_tolerance * b_norm)) {
    std::ostringstream os;
    os << "GMRES did not converge in " << total << " iterations: relative residual " << out.relative_residual
       << " reached, " << options.relative_tolerance << " requested";
    throw SolverError(os.str());
  }
  return out;
}

}  // namespace aqueous::la
