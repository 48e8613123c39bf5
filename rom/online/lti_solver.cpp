// Exact reduced time integration (see lti_solver.hpp).
#include "aqueous/rom/online/lti_solver.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/rom/online/modal_truncation.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <numeric>
#include <string>

namespace aqueous::rom {
namespace {

using cd = std::complex<double>;
}  // namespace

LtiPropagator::LtiPropagator(const Eigen::MatrixXd& mass_r, const Eigen::MatrixXd& stiffness_r, double max_condition)
    : mass_(mass_r), stiffness_(stiffness_r) {
  const Eigen::Index r = mass_.rows();
  if (r == 0 || mass_.cols() != r || stiffness_.rows() != r || stiffness_.cols() != r)
    throw InputError("reduced system: mass and stiffness must be square of one size");
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(mass_);
  if (!(lu.rcond() > 1e-14)) throw SolverError("reduced mass matrix is singular (rcond " + std::to_string(lu.rcond()) + ")");
  mass_inverse_ = lu.inverse();
  B_ = mass_inverse_ * stiffness_;
  map_ = Eigen::MatrixXd::Identity(r, r);
  map_column_norms_ = Eigen::VectorXd::Ones(r);
  map_factor_ = map_;

  Eigen::EigenSolver<Eigen::MatrixXd> es(B_, true);
  if (es.info() != Eigen::Success) return;  // fallback path
  lambda_ = es.eigenvalues();
  const Eigen::MatrixXcd V = es.eigenvectors();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> vlu(V);
  const double rc = vlu.rcond();
  condition_ = rc > 0.0 ? 1.0 / rc : std::numeric_limits<double>::infinity();
  if (!(condition_ < max_condition)) return;
  // representatives: real eigenvalues, and the member with Im > 0 of each pair
  int col = 0, n_pos = 0, n_neg = 0;
  Eigen::MatrixXd VR(r, r);
  // slowest mode first: a decaying trajectory then lives in a leading block of zeta (modal_truncation.hpp)
  std::vector<Eigen::Index> order(static_cast<std::size_t>(r));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return lambda_(a).real() < lambda_(b).real(); });
  for (Eigen::Index j : order) {
    const double im = lambda_(j).imag();
    if (im < 0.0) {
      ++n_neg;
      continue;
    }
    rep_.push_back(static_cast<int>(j));
    rep_column_.push_back(col);
    if (im == 0.0) {
      rep_complex_.push_back(false);
      VR.col(col++) = V.col(j).real();
    } else {
      ++n_pos;
      rep_complex_.push_back(true);
      VR.col(col++) = 2.0 * V.col(j).real();
      VR.col(col++) = -2.0 * V.col(j).imag();
    }
  }
  if (n_pos != n_neg || col != r) {  // unpaired complex eigenvalues: leave the modal path
    rep_.clear();
    rep_column_.clear();
    rep_complex_.clear();
    return;
  }
  // the rows of V^-1 of the representatives, the real part of a real mode's, the real and
  // imaginary parts of a pair's in the pair's two columns: z = V^-1 a of a real a is one real
  // r x r product
  const Eigen::MatrixXcd V_inverse = vlu.inverse();
  to_modal_.resize(r, r);
  for (std::size_t m = 0; m < rep_.size(); ++m) {
    to_modal_.row(rep_column_[m]) = V_inverse.row(rep_[m]).real();
    if (rep_complex_[m]) to_modal_.row(rep_column_[m] + 1) = V_inverse.row(rep_[m]).imag();
  }
  map_ = VR;
  map_column_norms_ = map_.colwise().norm().transpose();
  map_factor_ = triangular_factor(map_);
  modal_ = true;
}

Eigen::MatrixXd LtiPropagator::coordinates(const Eigen::VectorXd& a0, const std::vector<ReducedRelease>& releases,
                                           const std::vector<double>& times) const {
  if (a0.size() != rank()) throw InputError("reduced initial condition has the wrong size");
  for (const ReducedRelease& rel : releases)
    if (rel.load.size() != rank() || !(rel.rate_1_s > 0.0))
      throw InputError("reduced release: wrong load size or non-positive rate");
  for (double t : times)
    if (!(t >= 0.0) || !std::isfinite(t)) throw InputError("output times must be finite and >= 0");
  return modal_ ? coordinates_modal(a0, releases, times) : coordinates_expm(a0, releases, times);
}

Eigen::MatrixXd LtiPropagator::coordinates_modal(const Eigen::VectorXd& a0, const std::vector<ReducedRelease>& releases,
                                                 const std::vector<double>& times) const {
  const Eigen::Index r = rank();
  // modal coordinates of the representatives (index m, not the eigenvalue index)
  auto modal = [&](const Eigen::VectorXd& v) {
    const Eigen::VectorXd zs = to_modal_ * v;
    Eigen::VectorXcd z(static_cast<Eigen::Index>(rep_.size()));
    for (std::size_t m = 0; m < rep_.size(); ++m)
      z(static_cast<Eigen::Index>(m)) = cd(zs(rep_column_[m]), rep_complex_[m] ? zs(rep_column_[m] + 1) : 0.0);
    return z;
  };
  const Eigen::VectorXcd z0 = modal(a0);
  std::vector<Eigen::VectorXcd> g;
  for (const ReducedRelease& rel : releases)
    g.push_back(modal(rel.rate_1_s * rel.initial_mass * (mass_inverse_ * rel.load)));
  const std::size_t N = times.size();
  Eigen::MatrixXd zeta(r, static_cast<Eigen::Index>(N));
  // uniform steps (the usual output grid): e^{-lambda t_n} by recurrence, one exponential per mode
  bool uniform = N > 2;
  const double h = N > 1 ? times[1] - times[0] : 0.0;
  for (std::size_t n = 1; n < N && uniform; ++n)
    uniform = std::abs((times[n] - times[n - 1]) - h) <= 1e-12 * std::max(h, std::abs(times[n]));
  std::vector<std::vector<double>> ekt(releases.size(), std::vector<double>(N));
  for (std::size_t k = 0; k < releases.size(); ++k)
    for (std::size_t n = 0; n < N; ++n) ekt[k][n] = std::exp(-releases[k].rate_1_s * times[n]);
  // time outermost, so each output time's column of zeta is written in order; every mode sees
  // the same operations in the same order as mode by mode
  const std::size_t M = rep_.size(), K = releases.size();
  std::vector<cd> lam(M), step(M), decay(M), inv_hk(M * K);
  for (std::size_t m = 0; m < M; ++m) {
    lam[m] = lambda_(rep_[m]);
    for (std::size_t k = 0; k < K; ++k)
      inv_hk[m * K + k] = lam[m] == releases[k].rate_1_s ? cd(0.0) : 1.0 / (lam[m] - releases[k].rate_1_s);
    step[m] = std::exp(-lam[m] * h);
    decay[m] = std::exp(-lam[m] * times.front());
  }
  if (K == 0 && uniform) {
    // free decay on a uniform grid (an injection's trajectory): the same complex products as
    // below, written on separate real and imaginary parts so the loops over the modes vectorise
    // (the complex operator's NaN check keeps them scalar); (a + ib)(c + id) = (ac - bd) + i(ad + bc)
    // as the operator computes it, so the coordinates are the same to the bit
    std::vector<double> dr(M), di(M), sr(M), si(M), zr(M), zi(M), outr(M), outi(M);
    for (std::size_t m = 0; m < M; ++m) {
      dr[m] = decay[m].real(), di[m] = decay[m].imag();
      sr[m] = step[m].real(), si[m] = step[m].imag();
      zr[m] = z0(static_cast<Eigen::Index>(m)).real(), zi[m] = z0(static_cast<Eigen::Index>(m)).imag();
    }
    for (std::size_t n = 0; n < N; ++n) {
      if (n > 0)
        for (std::size_t m = 0; m < M; ++m) {
          const double re = dr[m] * sr[m] - di[m] * si[m], im = dr[m] * si[m] + di[m] * sr[m];
          dr[m] = re, di[m] = im;
        }
      for (std::size_t m = 0; m < M; ++m) {
        outr[m] = dr[m] * zr[m] - di[m] * zi[m];
        outi[m] = dr[m] * zi[m] + di[m] * zr[m];
      }
      double* column = zeta.col(static_cast<Eigen::Index>(n)).data();
      for (std::size_t m = 0; m < M; ++m) {
        const int c = rep_column_[m];
        column[c] = outr[m];
        if (rep_complex_[m]) column[c + 1] = outi[m];
      }
    }
    return zeta;
  }
  for (std::size_t n = 0; n < N; ++n) {
    const double t = times[n];
    double* column = zeta.col(static_cast<Eigen::Index>(n)).data();
    for (std::size_t m = 0; m < M; ++m) {
      if (n > 0) decay[m] = uniform ? decay[m] * step[m] : std::exp(-lam[m] * t);
      cd z = decay[m] * z0(static_cast<Eigen::Index>(m));
      for (std::size_t k = 0; k < K; ++k) {
        const double kr = releases[k].rate_1_s;
        const cd hk = lam[m] - kr;
        const cd x = hk * t;
        // E(lambda, k, t) = (e^{-kt} - e^{-lambda t}) / (lambda - k), series near resonance
        const double e = ekt[k][n];
        const cd E = std::norm(x) < 1e-6 ?  // |x| < 1e-3 without hypot
                                         t * e * (1.0 + x * (-0.5 + x * (1.0 / 6.0 + x * (-1.0 / 24.0 + x / 120.0))))
                                        : (e - decay[m]) * inv_hk[m * K + k];
        z += g[k](static_cast<Eigen::Index>(m)) * E;
      }
      const int c = rep_column_[m];
      column[c] = z.real();
      if (rep_complex_[m]) column[c + 1] = z.imag();
    }
  }
  return zeta;
}

namespace {
/// X <- D^T X D for a block-diagonal D given by one complex number d_m per block (a 1 x 1 block
/// d_m real, or the 2 x 2 block [[Re d, -Im d], [Im d, Re d]] acting on (Re z, Im z)).
void congruence_by_blocks(Eigen::MatrixXd& X, const std::vector<std::complex<double>>& d,
                          const std::vector<int>& column, const std::vector<bool>& complex_block) {
  const Eigen::Index r = X.rows();
  for (std::size_t m = 0; m < d.size(); ++m) {  // X <- X D, column blocks
    const Eigen::Index c = column[m];
    const double dr = d[m].real(), di = d[m].imag();
    if (!complex_block[m]) {
      X.col(c) *= dr;
      continue;
    }
    for (Eigen::Index i = 0; i < r; ++i) {
      const double x0 = X(i, c), x1 = X(i, c + 1);
      X(i, c) = x0 * dr + x1 * di;
      X(i, c + 1) = x1 * dr - x0 * di;
    }
  }
  for (std::size_t m = 0; m < d.size(); ++m) {  // X <- D^T X, row blocks
    const Eigen::Index c = column[m];
    const double dr = d[m].real(), di = d[m].imag();
    if (!complex_block[m]) {
      X.row(c) *= dr;
      continue;
    }
    for (Eigen::Index j = 0; j < r; ++j) {
      const double x0 = X(c, j), x1 = X(c + 1, j);
      X(c, j) = dr * x0 + di * x1;
      X(c + 1, j) = dr * x1 - di * x0;
    }
  }
}
}  // namespace

Eigen::MatrixXd LtiPropagator::free_decay_sum(const Eigen::MatrixXd& G, double h, int steps) const {
  if (!modal_) throw InputError("free decay sum: the reduced model has no modal coordinates");
  if (G.rows() != rank() || G.cols() != rank()) throw InputError("free decay sum: G must be r x r");
  if (steps < 1 || !(h >= 0.0)) throw InputError("free decay sum: steps >= 1 and h >= 0");
  const std::size_t M = rep_.size();
  std::vector<std::complex<double>> step(M), power(M);
  for (std::size_t m = 0; m < M; ++m) step[m] = std::exp(-lambda_(rep_[m]) * h);
  // S(L) = sum_{j < L} (T^j)^T G T^j: S(2L) = S(L) + (T^L)^T S(L) T^L, S(L + 1) = G + T^T S(L) T
  Eigen::MatrixXd S = G;
  power = step;  // T^L, L = 1
  int top = 0;
  while ((steps >> (top + 1)) > 0) ++top;
  for (int bit = top - 1; bit >= 0; --bit) {
    Eigen::MatrixXd shifted = S;
    congruence_by_blocks(shifted, power, rep_column_, rep_complex_);
    S += shifted;
    for (std::size_t m = 0; m < M; ++m) power[m] *= power[m];
    if ((steps >> bit) & 1) {
      congruence_by_blocks(S, step, rep_column_, rep_complex_);
      S += G;
      for (std::size_t m = 0; m < M; ++m) power[m] *= step[m];
    }
  }
  return S;
}

LtiPropagator::TruncatedDecay LtiPropagator::free_decay_truncated(const Eigen::VectorXd& a0, double h, int steps,
                                                                  const Eigen::VectorXd& weights, double tolerance) const {
  if (!modal_) throw InputError("free decay: the reduced model has no modal coordinates");
  if (a0.size() != rank()) throw InputError("free decay: a0 of size r");
  return free_decay_truncated_modal(to_modal_ * a0, h, steps, weights, tolerance);
}

LtiPropagator::TruncatedDecay LtiPropagator::free_decay_truncated_modal(const Eigen::VectorXd& z0, double h, int steps,
                                                                        const Eigen::VectorXd& weights,
                                                                        double tolerance) const {
  if (!modal_) throw InputError("free decay: the reduced model has no modal coordinates");
  const Eigen::Index r = rank();
  if (z0.size() != r || weights.size() != r || steps < 1 || !(h >= 0.0) || !(tolerance >= 0.0))
    throw InputError("free decay: z0 and weights of size r, steps >= 1, h >= 0, tolerance >= 0");
  const std::size_t M = rep_.size();
  std::vector<double> sr(M), si(M), zr(M), zi(M), dr(M), di(M), log_rate(M), weight(M), suffix(M + 1, 0.0);
  for (std::size_t m = 0; m < M; ++m) {
    const cd step = std::exp(-lambda_(rep_[m]) * h);
    sr[m] = step.real(), si[m] = step.imag();
    zr[m] = z0(rep_column_[m]), zi[m] = rep_complex_[m] ? z0(rep_column_[m] + 1) : 0.0;
    dr[m] = 1.0, di[m] = 0.0;  // step^n, by recurrence while the mode is kept
    log_rate[m] = -lambda_(rep_[m]).real() * h;  // log |step|
    const int c = rep_column_[m];
    weight[m] = rep_complex_[m] ? weights(c) + weights(c + 1) : weights(c);  // |Re z|, |Im z| <= |z|
  }
  for (std::size_t m = M; m-- > 0;) suffix[m] = suffix[m + 1] + std::hypot(zr[m], zi[m]) * weight[m];
  TruncatedDecay out;
  out.zeta = Eigen::MatrixXd::Zero(r, steps);
  out.prefix.resize(steps);
  out.tail.resize(steps);
  std::vector<double> head(M + 1, 0.0);  // head[m]: sum over the coordinates of modes < m, this column
  std::size_t kept = M;                  // modes whose step^n is current
  for (int n = 0; n < steps; ++n) {
    double* column = out.zeta.col(n).data();
    if (n > 0)  // step^n = step^(n-1) step, as coordinates_modal
      for (std::size_t m = 0; m < kept; ++m) {
        const double re = dr[m] * sr[m] - di[m] * si[m], im = dr[m] * si[m] + di[m] * sr[m];
        dr[m] = re, di[m] = im;
      }
    for (std::size_t m = 0; m < kept; ++m) {
      const int c = rep_column_[m];
      column[c] = dr[m] * zr[m] - di[m] * zi[m];
      head[m + 1] = head[m] + std::abs(column[c]) * weights(c);
      if (rep_complex_[m]) {
        column[c + 1] = dr[m] * zi[m] + di[m] * zr[m];
        head[m + 1] += std::abs(column[c + 1]) * weights(c + 1);
      }
    }
    // the fewest leading modes k whose drop bound is within the tolerance of what they hold.
    // A mode dropped stays dropped: its bound keeps bounding it (the tail is always a bound),
    // and since the modes kept decay no faster than those dropped, it stays within the tolerance
    const auto bound = [&](std::size_t k) { return k < M ? std::exp(n * log_rate[k]) * suffix[k] : 0.0; };
    std::size_t k = kept;
    while (n > 0 && k > 0 && bound(k - 1) <= tolerance * head[k - 1]) --k;  // the first column in full
    for (std::size_t m = k; m < kept; ++m) {  // dropped now: clear what was written
      const int c = rep_column_[m];
      column[c] = 0.0;
      if (rep_complex_[m]) column[c + 1] = 0.0;
    }
    kept = k;
    out.prefix(n) = k < M ? rep_column_[k] : static_cast<int>(r);
    out.tail(n) = bound(k);
  }
  // the last column in full (the field norm's end weight): step^(steps-1) for every mode
  out.last.resize(r);
  for (std::size_t m = 0; m < M; ++m) {
    const cd z = std::pow(cd(sr[m], si[m]), steps - 1) * cd(zr[m], zi[m]);
    const int c = rep_column_[m];
    out.last(c) = z.real();
    if (rep_complex_[m]) out.last(c + 1) = z.imag();
  }
  return out;
}

Eigen::MatrixXd LtiPropagator::coordinates_expm(const Eigen::VectorXd& a0, const std::vector<ReducedRelease>& releases,
                                                const std::vector<double>& times) const {
  const Eigen::Index r = rank(), K = static_cast<Eigen::Index>(releases.size());
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(r + K, r + K);
  G.topLeftCorner(r, r) = -B_;
  Eigen::VectorXd y(r + K);
  y.head(r) = a0;
  for (Eigen::Index k = 0; k < K; ++k) {
    G.block(0, r + k, r, 1) = releases[k].rate_1_s * (mass_inverse_ * releases[k].load);
    G(r + k, r + k) = -releases[k].rate_1_s;
    y(r + k) = releases[k].initial_mass;
  }
  std::vector<std::pair<double, Eigen::MatrixXd>> cache;  // one exponential per distinct step
  auto propagator = [&](double h) -> const Eigen::MatrixXd& {
    for (const auto& [step, P] : cache)
      if (std::abs(step - h) <= 1e-12 * std::max(step, h)) return P;
    cache.emplace_back(h, (G * h).exp());
    return cache.back().second;
  };
  Eigen::MatrixXd zeta(r, static_cast<Eigen::Index>(times.size()));
  double t_prev = 0.0;
  for (std::size_t n = 0; n < times.size(); ++n) {
    const double h = times[n] - t_prev;
    if (h != 0.0) {
      // out-of-order times restart from t = 0
      if (h < 0.0) {
        y.head(r) = a0;
        for (Eigen::Index k = 0; k < K; ++k) y(r + k) = releases[k].initial_mass;
        y = propagator(times[n]) * y;
      } else {
        y = propagator(h) * y;
      }
    }
    t_prev = times[n];
    zeta.col(static_cast<Eigen::Index>(n)) = y.head(r);
  }
  return zeta;
}

Eigen::VectorXd LtiPropagator::integral_functional(const Eigen::VectorXd& w, const Eigen::MatrixXd& zeta,
                                                   const Eigen::VectorXd& a0,
                                                   const std::vector<ReducedRelease>& releases,
                                                   const std::vector<double>& times) const {
  const Eigen::Index N = static_cast<Eigen::Index>(times.size());
  if (w.norm() == 0.0) return Eigen::VectorXd::Zero(N);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(stiffness_.transpose());
  if (!(lu.rcond() > 1e-15))
    throw SolverError("reduced stiffness matrix is singular: time integrals of outputs need an outlet");
  const Eigen::VectorXd p = lu.solve(w);                     // A_r^-T w
  const Eigen::VectorXd pm = map_.transpose() * (mass_.transpose() * p);  // acts on zeta
  const double p_a0 = (mass_.transpose() * p).dot(a0);
  Eigen::VectorXd out(N);
  for (Eigen::Index n = 0; n < N; ++n) {
    double released = 0.0;
    for (const ReducedRelease& rel : releases)
      released += p.dot(rel.load) * rel.initial_mass * -std::expm1(-rel.rate_1_s * times[n]);
    out(n) = released - (pm.dot(zeta.col(n)) - p_a0);
  }
  return out;
}

}  // namespace aqueous::rom
