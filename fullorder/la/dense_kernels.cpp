// Baseline dense kernels and the run-time choice of the x86-64-v3 ones (dense_kernels.hpp).
#include "aqueous/la/dense_kernels.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/la/gathered_combination_impl.hpp"

#if AQUEOUS_HAVE_V3_KERNELS
#include "aqueous/la/dense_kernels_abi.hpp"
#endif

#include <limits>
#include <string>

namespace aqueous::la {
namespace {

bool cpu_has_v3() {
#if AQUEOUS_HAVE_V3_KERNELS
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("x86-64-v3") != 0;
  }();
  return has;
#else
  return false;
#endif
}

/// The C interface's int; the reduced models' sizes are far below its range.
int index(Eigen::Index n) {
  if (n > std::numeric_limits<int>::max()) throw InputError("dense product: dimension " + std::to_string(n) + " exceeds int");
  return static_cast<int>(n);
}

void check_product(Eigen::Index a_rows, Eigen::Index a_cols, Eigen::Index b_rows, Eigen::Index b_cols,
                   Eigen::Index c_rows, Eigen::Index c_cols) {
  if (a_cols != b_rows || c_rows != a_rows || c_cols != b_cols)
    throw InputError("dense product: " + std::to_string(a_rows) + " x " + std::to_string(a_cols) + " times " +
                     std::to_string(b_rows) + " x " + std::to_string(b_cols) + " into " + std::to_string(c_rows) +
                     " x " + std::to_string(c_cols));
}

void check_triangular(Eigen::Index r_rows, Eigen::Index r_cols, Eigen::Index b_rows, Eigen::Index b_cols,
                      Eigen::Index c_rows, Eigen::Index c_cols) {
  if (r_rows != r_cols) throw InputError("triangular product: R is " + std::to_string(r_rows) + " x " + std::to_string(r_cols) + ", not square");
  check_product(r_rows, r_cols, b_rows, b_cols, c_rows, c_cols);
}

void check_gathered(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& columns,
                    const Eigen::Ref<const Eigen::VectorXd>& w) {
  if (static_cast<Eigen::Index>(columns.size()) != w.size())
    throw InputError("gathered combination: " + std::to_string(columns.size()) + " columns and " +
                     std::to_string(w.size()) + " weights");
  for (int j : columns)
    if (j < 0 || j >= X.cols())
      throw InputError("gathered combination: column " + std::to_string(j) + " outside the " + std::to_string(X.cols()) +
                       " of the matrix");
  index(X.rows());
  index(w.size());
}

}  // namespace

void gathered_combination_baseline(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& columns,
                                   const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::VectorXd& y) {
  check_gathered(X, columns, w);
  y = Eigen::VectorXd::Zero(X.rows());
  detail::gathered_combination_loop(static_cast<int>(X.rows()), static_cast<int>(columns.size()), X.data(),
                                    X.outerStride(), columns.data(), w.data(), y.data());
}

void gathered_combination(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& columns,
                          const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::VectorXd& y) {
#if AQUEOUS_HAVE_V3_KERNELS
  if (cpu_has_v3()) {
    check_gathered(X, columns, w);
    y = Eigen::VectorXd::Zero(X.rows());
    aqueous_gathered_combination_v3(static_cast<int>(X.rows()), static_cast<int>(columns.size()), X.data(),
                                    X.outerStride(), columns.data(), w.data(), y.data());
    return;
  }
#endif
  gathered_combination_baseline(X, columns, w, y);
}

void dense_product_baseline(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                            Eigen::Ref<Eigen::MatrixXd> C) {
  check_product(A.rows(), A.cols(), B.rows(), B.cols(), C.rows(), C.cols());
  C.noalias() = A * B;
}

void upper_triangular_product_baseline(const Eigen::Ref<const Eigen::MatrixXd>& R,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B, Eigen::Ref<Eigen::MatrixXd> C) {
  check_triangular(R.rows(), R.cols(), B.rows(), B.cols(), C.rows(), C.cols());
  C.noalias() = R.triangularView<Eigen::Upper>() * B;
}

void dense_product(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                   Eigen::Ref<Eigen::MatrixXd> C) {
#if AQUEOUS_HAVE_V3_KERNELS
  if (cpu_has_v3()) {
    check_product(A.rows(), A.cols(), B.rows(), B.cols(), C.rows(), C.cols());
    if (C.size() == 0) return;
    if (A.cols() == 0) {
      C.setZero();
      return;
    }
    aqueous_dense_product_v3(index(A.rows()), index(B.cols()), index(A.cols()), A.data(), index(A.outerStride()),
                             B.data(), index(B.outerStride()), C.data(), index(C.outerStride()));
    return;
  }
#endif
  dense_product_baseline(A, B, C);
}

void upper_triangular_product(const Eigen::Ref<const Eigen::MatrixXd>& R, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              Eigen::Ref<Eigen::MatrixXd> C) {
#if AQUEOUS_HAVE_V3_KERNELS
  if (cpu_has_v3()) {
    check_triangular(R.rows(), R.cols(), B.rows(), B.cols(), C.rows(), C.cols());
    if (C.size() == 0) return;
    aqueous_upper_triangular_product_v3(index(R.rows()), index(B.cols()), R.data(), index(R.outerStride()), B.data(),
                                        index(B.outerStride()), C.data(), index(C.outerStride()));
    return;
  }
#endif
  upper_triangular_product_baseline(R, B, C);
}

const char* dense_kernel_isa() { return cpu_has_v3() ? "x86-64-v3" : "baseline"; }

bool dense_kernels_v3_built() { return AQUEOUS_HAVE_V3_KERNELS != 0; }

}  // namespace aqueous::la
