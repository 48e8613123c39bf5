// Products with a reduced trajectory that skip decayed modes (see modal_truncation.hpp).
#include "aqueous/rom/online/modal_truncation.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/la/dense_kernels.hpp"

#include <Eigen/QR>

#include <algorithm>
#include <vector>

namespace aqueous::rom {
namespace {

/// Columns [n0, n1) that share one product with the leading k coordinates.
struct Chunk {
  Eigen::Index n0, n1, k;
};

std::vector<Chunk> chunks_of(const Eigen::VectorXi& prefix);
/// ||R_{:,<k} zeta_{<k,n}||^2 per column, k its chunk's prefix.
Eigen::VectorXd chunk_norms(const Eigen::MatrixXd& R, const Eigen::MatrixXd& zeta, const std::vector<Chunk>& chunks);

/// The prefix and tail of every column and the chunks of consecutive columns that share a
/// product (see truncated_product).
std::vector<Chunk> chunk_columns(const Eigen::VectorXd& column_norms, const Eigen::MatrixXd& zeta, double tolerance,
                                 Eigen::VectorXi& prefix, Eigen::VectorXd& tail) {
  const Eigen::Index r = zeta.rows(), N = zeta.cols();
  if (column_norms.size() != r) throw InputError("truncated product: P, its column norms and zeta differ in size");
  if (!(tolerance >= 0.0)) throw InputError("truncated product: tolerance must be >= 0");
  tail.resize(N);
  prefix = Eigen::VectorXi::Constant(N, static_cast<int>(r));
  if (tolerance > 0.0) {
    for (Eigen::Index n = 0; n < N; ++n) {
      const auto c = zeta.col(n).cwiseAbs().cwiseProduct(column_norms);  // |zeta_in| ||P e_i||, not stored
      const double total = c.sum(), allowed = tolerance * total;
      // the shortest prefix whose tail total - head is within the allowance, searched from the
      // previous column's: neighbouring columns' prefixes are close, and a scan from either end
      // would cost hundreds of dependent additions where the prefix lies near the other one
      Eigen::Index k = n > 0 ? prefix(n - 1) : r;
      double head = k == r ? total : k > r / 2 ? total - c.tail(r - k).sum() : c.head(k).sum();
      if (total - head > allowed) {
        while (k < r && total - head > allowed) head += c(k++);
      } else {
        while (k > 0 && total - (head - c(k - 1)) <= allowed) head -= c(--k);
      }
      prefix(n) = static_cast<int>(k);  // the tail is set per chunk below
    }
  }
  std::vector<Chunk> chunks = chunks_of(prefix);
  for (const Chunk& ch : chunks)
    for (Eigen::Index n = ch.n0; n < ch.n1; ++n) {  // the tail beyond the chunk's prefix (<= the column's own)
      prefix(n) = static_cast<int>(ch.k);
      tail(n) = zeta.col(n).tail(r - ch.k).cwiseAbs().dot(column_norms.tail(r - ch.k));
    }
  return chunks;
}

/// Chunks of consecutive columns under a non-increasing envelope of the prefixes (a decaying
/// trajectory's are nearly so), cut where it falls below 70 % of the chunk's first: few
/// chunks, so packing P.leftCols(k) for each costs little against the products.
std::vector<Chunk> chunks_of(const Eigen::VectorXi& prefix) {
  const Eigen::Index N = prefix.size();
  Eigen::VectorXi envelope = prefix;
  for (Eigen::Index n = N - 2; n >= 0; --n) envelope(n) = std::max(envelope(n), envelope(n + 1));
  std::vector<Chunk> chunks;
  for (Eigen::Index n0 = 0; n0 < N;) {
    const int k = envelope(n0);
    Eigen::Index n1 = n0 + 1;
    while (n1 < N && envelope(n1) >= 0.7 * k) ++n1;
    chunks.push_back({n0, n1, k});
    n0 = n1;
  }
  return chunks;
}

}  // namespace

TruncatedProduct truncated_product(const Eigen::MatrixXd& P, const Eigen::VectorXd& column_norms,
                                   const Eigen::MatrixXd& zeta, double tolerance) {
  if (P.cols() != zeta.rows()) throw InputError("truncated product: P, its column norms and zeta differ in size");
  TruncatedProduct out;
  out.value.resize(P.rows(), zeta.cols());
  for (const Chunk& c : chunk_columns(column_norms, zeta, tolerance, out.prefix, out.tail)) {
    auto block = out.value.middleCols(c.n0, c.n1 - c.n0);
    if (c.k > 0)
      la::dense_product(P.leftCols(c.k), zeta.block(0, c.n0, c.k, c.n1 - c.n0), block);
    else
      block.setZero();
  }
  return out;
}

Eigen::MatrixXd triangular_factor(const Eigen::MatrixXd& P) {
  const Eigen::Index rows = std::min(P.rows(), P.cols());
  if (rows == 0) return Eigen::MatrixXd(0, P.cols());
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(P);
  return qr.matrixQR().topRows(rows).triangularView<Eigen::Upper>();
}

TruncatedNorms truncated_norms(const Eigen::MatrixXd& R, const Eigen::VectorXd& column_norms,
                               const Eigen::MatrixXd& zeta, double tolerance) {
  if (R.cols() != zeta.rows() || R.rows() > R.cols())
    throw InputError("truncated norms: R must be the upper-trapezoidal factor of P, with zeta's rows as columns");
  TruncatedNorms out;
  const std::vector<Chunk> chunks = chunk_columns(column_norms, zeta, tolerance, out.prefix, out.tail);
  out.squared_norm = chunk_norms(R, zeta, chunks);
  return out;
}

TruncatedNorms truncated_norms_given(const Eigen::MatrixXd& R, const Eigen::MatrixXd& zeta,
                                     const Eigen::VectorXi& prefix, const Eigen::VectorXd& tail) {
  if (R.cols() != zeta.rows() || R.rows() > R.cols() || prefix.size() != zeta.cols() || tail.size() != zeta.cols())
    throw InputError("truncated norms: R, zeta, the prefixes and tails differ in size");
  if (prefix.size() > 0 && (prefix.minCoeff() < 0 || prefix.maxCoeff() > zeta.rows()))
    throw InputError("truncated norms: a prefix outside the coordinates");
  TruncatedNorms out;
  out.squared_norm = chunk_norms(R, zeta, chunks_of(prefix));
  out.prefix = prefix;  // a chunk's larger prefix reads zeros beyond the column's own: its tail stays
  out.tail = tail;
  return out;
}

namespace {
Eigen::VectorXd chunk_norms(const Eigen::MatrixXd& R, const Eigen::MatrixXd& zeta, const std::vector<Chunk>& chunks) {
  Eigen::VectorXd squared_norm(zeta.cols());
  const Eigen::Index m = R.rows();
  Eigen::MatrixXd v;
  for (const Chunk& c : chunks) {
    const Eigen::Index w = c.n1 - c.n0;
    if (c.k == 0 || m == 0) {
      squared_norm.segment(c.n0, w).setZero();
      continue;
    }
    // R_{:,<k} has nonzero rows < min(k, m): a triangular block, and a full one beside it if k > m
    const Eigen::Index t = std::min(c.k, m);
    v.resize(t, w);
    la::upper_triangular_product(R.topLeftCorner(t, t), zeta.block(0, c.n0, t, w), v);
    if (c.k > m) {
      Eigen::MatrixXd beside(m, w);
      la::dense_product(R.block(0, m, m, c.k - m), zeta.block(m, c.n0, c.k - m, w), beside);
      v += beside;
    }
    for (Eigen::Index j = 0; j < w; ++j) squared_norm(c.n0 + j) = v.col(j).squaredNorm();
  }
  return squared_norm;
}
}  // namespace

}  // namespace aqueous::rom
