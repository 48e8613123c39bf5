// POD in the M inner product (see pod.hpp). Spectra stays in this file.
#include "aqueous/rom/offline/pod.hpp"

#include "aqueous/common/error.hpp"

#include <Eigen/Eigenvalues>
#include <Spectra/MatOp/DenseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace aqueous::rom {

int m_orthonormalise(Eigen::MatrixXd& V, const Eigen::SparseMatrix<double>& M, double drop_tolerance) {
  const Eigen::Index n = V.rows();
  Eigen::MatrixXd Q(n, V.cols()), MQ(n, V.cols());
  int kept = 0;
  for (Eigen::Index j = 0; j < V.cols(); ++j) {
    Eigen::VectorXd v = V.col(j);
    const double norm0 = std::sqrt(std::max(0.0, v.dot(M * v)));
    if (!(norm0 > 0.0)) continue;
    for (int pass = 0; pass < 2 && kept > 0; ++pass) {
      const Eigen::VectorXd h = MQ.leftCols(kept).transpose() * v;
      v.noalias() -= Q.leftCols(kept) * h;
    }
    const Eigen::VectorXd Mv = M * v;
    const double norm = std::sqrt(std::max(0.0, v.dot(Mv)));
    if (!(norm > drop_tolerance * norm0)) continue;
    Q.col(kept) = v / norm;
    MQ.col(kept) = Mv / norm;
    ++kept;
  }
  V = Q.leftCols(kept);
  return kept;
}

double orthonormality_error(const Eigen::MatrixXd& Phi, const Eigen::SparseMatrix<double>& M) {
  if (Phi.cols() == 0) return 0.0;
  const Eigen::MatrixXd G = Phi.transpose() * (M * Phi);
  return (G - Eigen::MatrixXd::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff();
}

PodResult pod(const Eigen::MatrixXd& snapshots, const Eigen::SparseMatrix<double>& M, const PodOptions& options,
              const Eigen::MatrixXd& prescribed) {
  const Eigen::Index n = M.rows();
  if (snapshots.rows() != n || snapshots.cols() == 0)
    throw InputError("POD: " + std::to_string(snapshots.rows()) + " x " + std::to_string(snapshots.cols()) +
                     " snapshots for a mass matrix of " + std::to_string(n) + " dofs");
  if (prescribed.size() > 0 && prescribed.rows() != n) throw InputError("POD: prescribed vectors of the wrong size");
  if (!(options.energy_tolerance > 0.0) && options.max_rank <= 0)
    throw InputError("POD: energy tolerance must be positive (or give a rank), got " +
                     std::to_string(options.energy_tolerance));
  PodResult result;
  Eigen::MatrixXd S = snapshots;
  result.total_energy = (S.transpose() * (M * S)).trace();

  Eigen::MatrixXd P = prescribed;
  if (P.cols() > 0) {
    result.n_prescribed = m_orthonormalise(P, M);
    for (int pass = 0; pass < 2; ++pass) S -= P * ((M * P).transpose() * S).eval();
  }
  const Eigen::MatrixXd MS = M * S;
  const Eigen::MatrixXd C = S.transpose() * MS;  // n K^2: the cost of POD
  const double remainder = C.trace();
  result.prescribed_energy = std::max(0.0, result.total_energy - remainder);
  const Eigen::Index K = C.rows();

  const bool use_spectra = options.method == PodOptions::Method::spectra ||
                           (options.method == PodOptions::Method::automatic && K > options.eigen_max_snapshots);
  Eigen::VectorXd lambda;
  Eigen::MatrixXd vectors;
  const double allowed = options.energy_tolerance * result.total_energy;
  if (!use_spectra || K < 3) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
    lambda = es.eigenvalues().reverse();
    vectors = es.eigenvectors().rowwise().reverse();
  } else {
    result.used_spectra = true;
    Spectra::DenseSymMatProd<double> op(C);
    int nev = options.max_rank > 0 ? options.max_rank : 20;
    for (;;) {
      nev = static_cast<int>(std::min<Eigen::Index>(nev, K - 1));
      const int ncv = static_cast<int>(std::min<Eigen::Index>(K, std::max(2 * nev + 1, nev + 20)));
      Spectra::SymEigsSolver<Spectra::DenseSymMatProd<double>> eigs(op, nev, ncv);
      eigs.init();
      eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-12);
      if (eigs.info() != Spectra::CompInfo::Successful)
        throw SolverError("POD: Spectra did not converge for " + std::to_string(nev) + " eigenpairs of a " +
                          std::to_string(K) + " x " + std::to_string(K) + " correlation matrix");
      lambda = eigs.eigenvalues();
      vectors = eigs.eigenvectors();
      const double captured = lambda.cwiseMax(0.0).sum();
      const bool enough = options.max_rank > 0 || remainder - captured <= allowed || nev >= K - 1;
      if (enough) break;
      nev *= 2;
    }
  }
  const double floor = static_cast<double>(K) * std::numeric_limits<double>::epsilon() *
                       std::max(lambda.size() > 0 ? lambda(0) : 0.0, 0.0);
  int rank = 0;
  double kept = 0.0;
  const int limit = options.max_rank > 0 ? options.max_rank : static_cast<int>(lambda.size());
  while (rank < std::min<int>(limit, static_cast<int>(lambda.size())) && lambda(rank) > floor) {
    if (options.max_rank <= 0 && remainder - kept <= allowed) break;
    kept += lambda(rank);
    ++rank;
  }
  Eigen::MatrixXd modes(n, result.n_prescribed + rank);
  if (result.n_prescribed > 0) modes.leftCols(result.n_prescribed) = P.leftCols(result.n_prescribed);
  for (int k = 0; k < rank; ++k) modes.col(result.n_prescribed + k) = S * vectors.col(k) / std::sqrt(lambda(k));
  const int n_kept = m_orthonormalise(modes, M);
  result.rank = n_kept - result.n_prescribed;
  result.basis = std::move(modes);
  result.eigenvalues = lambda.cwiseMax(0.0);
  result.singular_values = result.eigenvalues.cwiseSqrt();
  result.discarded_energy = std::max(0.0, remainder - kept);
  result.orthonormality_error = orthonormality_error(result.basis, M);
  return result;
}

}  // namespace aqueous::rom
