#pragma once
// Exact time integration of the reduced model, a linear time-invariant system
// with exponentially decaying separable sources:
//   M_r a' + A_r a = sum_k k_k m_k(t) b_k,   m_k(t) = m0_k e^{-k_k t},   a(0) = a0.
//
// Modal path (default). B = M_r^-1 A_r = V Lambda V^-1 (Eigen's EigenSolver,
// complex eigenpairs of the real, non-symmetric B), z = V^-1 a:
//   z_j(t) = e^{-lambda_j t} z_j(0) + sum_k k_k m0_k g_kj E(lambda_j, k_k, t),  g_k = V^-1 M_r^-1 b_k,
//   E(lambda, k, t) = int_0^t e^{-lambda (t - s)} e^{-k s} ds = (e^{-k t} - e^{-lambda t}) / (lambda - k)
//                   = t e^{-k t} phi_1(-(lambda - k) t),  phi_1(x) = (e^x - 1) / x,
// evaluated with the series of phi_1 when |(lambda - k) t| < 1e-3, so a release
// rate equal or close to an eigenvalue (resonance) costs no accuracy. Conjugate
// pairs are carried once, in real coordinates zeta (a = V_R zeta, V_R real r x r),
// so outputs w.a = (V_R^T w).zeta and the estimator's quadratic forms are real. The modes
// are ordered by Re lambda, slowest first (rom/online/modal_truncation.hpp uses it).
//
// Fallback. If V is ill-conditioned (cond > max_condition, a strongly non-normal
// B) the augmented homogeneous system y = [a; m], y' = G y,
//   G = [[-B, [k_k M_r^-1 b_k]], [0, -diag(k)]],
// is propagated with the matrix exponential (Eigen unsupported MatrixFunctions,
// scaling and squaring Pade) between output times, one exponential per distinct
// step; then zeta = a and V_R = I.
//
// Time integrals without quadrature: integrating the ODE from 0 to t gives
//   A_r int_0^t a = sum_k b_k m0_k (1 - e^{-k_k t}) - M_r (a(t) - a0),
// so the cleared mass q_r . int a (and the created mass d_r . int a) are exact
// linear functions of a(t) (integral_functional()).
#include <Eigen/Core>

#include <vector>

namespace aqueous::rom {

/// One reduced release: load k m(t) b with m(t) = m0 e^{-k t}.
struct ReducedRelease {
  double rate_1_s = 0.0;       ///< k > 0
  double initial_mass = 0.0;   ///< m0
  Eigen::VectorXd load;        ///< b (reduced, r)
};

class LtiPropagator {
public:
  /// @param[in] max_condition  modal path only if cond(V) (1-norm estimate) stays below
  /// @throws SolverError if M_r is singular
  LtiPropagator(const Eigen::MatrixXd& mass_r, const Eigen::MatrixXd& stiffness_r, double max_condition = 1e10);

  int rank() const { return static_cast<int>(mass_.rows()); }
  bool modal() const { return modal_; }
  /// Condition number estimate of the eigenvector matrix V.
  double eigenvector_condition() const { return condition_; }
  /// Eigenvalues of B = M_r^-1 A_r [1/s] (rates of the reduced modes).
  const Eigen::VectorXcd& eigenvalues() const { return lambda_; }
  /// V_R: a = V_R zeta (identity on the fallback path).
  const Eigen::MatrixXd& coordinate_map() const { return map_; }
  /// ||V_R e_i||_2 per coordinate.
  const Eigen::VectorXd& coordinate_map_column_norms() const { return map_column_norms_; }
  /// R of V_R = Q R (modal_truncation.hpp triangular_factor): ||a|| = ||R zeta|| at half the flops of a = V_R zeta.
  const Eigen::MatrixXd& coordinate_map_factor() const { return map_factor_; }
  /// M_r^-1 A_r.
  const Eigen::MatrixXd& rate_matrix() const { return B_; }

  /// zeta(t_n) for n = 0..N-1 (r x N); times >= 0, any order of magnitude, not necessarily uniform.
  Eigen::MatrixXd coordinates(const Eigen::VectorXd& a0, const std::vector<ReducedRelease>& releases,
                              const std::vector<double>& times_s) const;
  /// a(t_n) from coordinates.
  Eigen::MatrixXd states(const Eigen::MatrixXd& zeta) const { return map_ * zeta; }

  /// Sum_{j < steps} (T^j)^T G T^j, T the free decay's step zeta(t + h) = T zeta(t) (modal
  /// path: block diagonal, 1 x 1 and 2 x 2 rotation-scaling blocks). A quadratic form of a free
  /// decay summed over `steps` times h apart is then one form in its first coordinates:
  ///   sum_{j < steps} zeta_j^T G zeta_j = zeta_0^T S zeta_0.
  /// By doubling: about 2 log2(steps) passes over G, each O(r^2).
  /// @throws InputError on the fallback path (no modal coordinates) or a G of the wrong size
  Eigen::MatrixXd free_decay_sum(const Eigen::MatrixXd& G, double h, int steps) const;

  /// The free decay from a0 on `steps` times h apart, each column on the leading coordinates
  /// that a truncation with these weights and tolerance keeps (modal_truncation.hpp), the rest
  /// left zero: most of a decayed trajectory is not computed. Per column n the prefix k_n and a
  /// bound of what is dropped, sum_{i >= k_n} |zeta_in| weights_i <= tail_n <= tolerance * sum_{i < k_n} ...:
  /// the modes run slowest first, so from mode m on everything decays at least as fast as m,
  /// and tail_n <= |e^{-lambda_m h}|^n sum_{m' >= m} |z_m'(0)| (weights of m'), from one suffix sum.
  struct TruncatedDecay {
    Eigen::MatrixXd zeta;    ///< r x steps, zero from prefix(n) on; the first column in full
    Eigen::VectorXi prefix;  ///< k_n (coordinates)
    Eigen::VectorXd tail;    ///< bound of the dropped part's weighted 1-norm
    Eigen::VectorXd last;    ///< the last column in full
  };
  /// @throws InputError on the fallback path, or weights of the wrong size
  TruncatedDecay free_decay_truncated(const Eigen::VectorXd& a0, double h, int steps, const Eigen::VectorXd& weights,
                                      double tolerance) const;
  /// The same from the modal coordinates z0 = to_modal() a0 (a caller that has folded the
  /// transform into its own data).
  TruncatedDecay free_decay_truncated_modal(const Eigen::VectorXd& z0, double h, int steps,
                                            const Eigen::VectorXd& weights, double tolerance) const;
  /// Modal path: z = V^-1 a in the layout of zeta at t = 0 (Re z of each real mode and of one
  /// of each conjugate pair, Im z of the pair in the next row); r x r. Empty on the fallback.
  const Eigen::MatrixXd& to_modal() const { return to_modal_; }

  /// int_0^t w . a dt at each time, from zeta(t): (see file comment)
  ///   = (A_r^-T w) . (sum_k b_k m0_k (1 - e^{-k_k t}) - M_r (a(t) - a0)).
  /// @throws SolverError if A_r is singular and w != 0
  Eigen::VectorXd integral_functional(const Eigen::VectorXd& w, const Eigen::MatrixXd& zeta,
                                      const Eigen::VectorXd& a0, const std::vector<ReducedRelease>& releases,
                                      const std::vector<double>& times_s) const;

private:
  Eigen::MatrixXd coordinates_modal(const Eigen::VectorXd& a0, const std::vector<ReducedRelease>& releases,
                                    const std::vector<double>& times_s) const;
  Eigen::MatrixXd coordinates_expm(const Eigen::VectorXd& a0, const std::vector<ReducedRelease>& releases,
                                   const std::vector<double>& times_s) const;

  Eigen::MatrixXd mass_, stiffness_, B_;
  Eigen::MatrixXd mass_inverse_;
  bool modal_ = false;
  double condition_ = 0.0;
  Eigen::VectorXcd lambda_;
  // modal data: representative modes (real ones and one of each conjugate pair)
  std::vector<int> rep_;            ///< index into lambda_
  std::vector<int> rep_column_;     ///< first column of the mode in zeta
  std::vector<bool> rep_complex_;
  Eigen::MatrixXd to_modal_;        ///< z = V^-1 a in zeta's layout (to_modal())
  Eigen::MatrixXd map_;
  Eigen::VectorXd map_column_norms_;
  Eigen::MatrixXd map_factor_;
};

}  // namespace aqueous::rom
