#pragma once
// Anderson mixing for a fixed-point iteration x = G(x) (Walker & Ni, SIAM J.
// Numer. Anal. 49:1715, 2011, "Anderson acceleration for fixed-point
// iterations", type II with depth m):
//
//   f_k = G(x_k) - x_k,   gamma = argmin || f_k - dF_k gamma ||_2,
//   x_(k+1) = G(x_k) - dG_k gamma,
//
// dF_k, dG_k the columns f_j - f_(j-1), G(x_j) - G(x_(j-1)) of the last m steps.
// Depth 0 is the plain iteration x_(k+1) = G(x_k). The least-squares problem is
// solved by column-pivoted QR (m is small).
#include <Eigen/Dense>

#include <deque>

namespace aqueous::la {

class AndersonMixer {
public:
  /// @param[in] depth  m >= 0, number of previous differences kept
  explicit AndersonMixer(int depth) : depth_(depth < 0 ? 0 : depth) {}

  /// The next iterate from the current one x_k and its image G(x_k).
  Eigen::VectorXd next(const Eigen::VectorXd& x, const Eigen::VectorXd& g) {
    const Eigen::VectorXd f = g - x;
    if (depth_ > 0 && f_prev_.size() == f.size()) {
      dF_.push_back(f - f_prev_);
      dG_.push_back(g - g_prev_);
      if (static_cast<int>(dF_.size()) > depth_) {
        dF_.pop_front();
        dG_.pop_front();
      }
    }
    f_prev_ = f;
    g_prev_ = g;
    Eigen::VectorXd out = g;
    if (dF_.empty()) return out;
    Eigen::MatrixXd F(f.size(), static_cast<Eigen::Index>(dF_.size()));
    for (std::size_t j = 0; j < dF_.size(); ++j) F.col(static_cast<Eigen::Index>(j)) = dF_[j];
    const Eigen::VectorXd gamma = F.colPivHouseholderQr().solve(f);
    for (std::size_t j = 0; j < dG_.size(); ++j) out -= gamma(static_cast<Eigen::Index>(j)) * dG_[j];
    return out;
  }

private:
  int depth_;
  std::deque<Eigen::VectorXd> dF_, dG_;
  Eigen::VectorXd f_prev_, g_prev_;
};

}  // namespace aqueous::la
