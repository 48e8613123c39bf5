// The dense kernels of dense_kernels.hpp built for x86-64-v3 (AVX2 + FMA) in a shared library
// of their own: only these functions are exported, and every Eigen instantiation stays
// inside (hidden visibility, -Bsymbolic).
#include "aqueous/la/dense_kernels_abi.hpp"
#include "aqueous/la/gathered_combination_impl.hpp"

#include <Eigen/Core>

namespace {
using Map = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using ConstMap = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
}  // namespace

extern "C" __attribute__((visibility("default"))) void aqueous_dense_product_v3(int m, int n, int k, const double* A,
                                                                                 int lda, const double* B, int ldb,
                                                                                 double* C, int ldc) {
  Map c(C, m, n, Eigen::OuterStride<>(ldc));
  c.noalias() = ConstMap(A, m, k, Eigen::OuterStride<>(lda)) * ConstMap(B, k, n, Eigen::OuterStride<>(ldb));
}

extern "C" __attribute__((visibility("default"))) void aqueous_upper_triangular_product_v3(
    int k, int n, const double* R, int ldr, const double* B, int ldb, double* C, int ldc) {
  Map c(C, k, n, Eigen::OuterStride<>(ldc));
  c.noalias() = ConstMap(R, k, k, Eigen::OuterStride<>(ldr)).triangularView<Eigen::Upper>() *
                ConstMap(B, k, n, Eigen::OuterStride<>(ldb));
}

extern "C" __attribute__((visibility("default"))) void aqueous_gathered_combination_v3(int rows, int n_columns,
                                                                                        const double* X, std::int64_t ldx,
                                                                                        const int* columns, const double* w,
                                                                                        double* y) {
  aqueous::la::detail::gathered_combination_loop(rows, n_columns, X, ldx, columns, w, y);
}
